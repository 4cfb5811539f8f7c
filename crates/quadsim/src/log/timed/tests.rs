#![expect(
    clippy::float_cmp,
    reason = "sizes are whole metres, exact in f64 and f32"
)]

use std::collections::HashMap;

use foxglove::Decode;
use foxglove::messages::{PointCloud, SceneUpdate};
use nalgebra::Point3;

use crate::{
    Box3, MOVER_COLOR, McapLog, McapLogOptions, SimError, TOPIC_MOVERS, TOPIC_OBSTACLES,
    TOPIC_OCCUPIED_CELLS,
};

/// A log path unique to this test, removed on drop.
struct TempFile(std::path::PathBuf);

impl TempFile {
    fn new(tag: &str) -> Self {
        Self(std::env::temp_dir().join(format!(
            "dastar-quadsim-timed-{tag}-{}.mcap",
            std::process::id()
        )))
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// `(topic, schema name, log time, data)` of one message.
type Message = (String, String, u64, Vec<u8>);

/// Every message of the file, through the `mcap` crate's reader.
fn read(path: &std::path::Path) -> Vec<Message> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let schema = m
                .channel
                .schema
                .as_ref()
                .map_or(String::new(), |s| s.name.clone());
            (m.channel.topic.clone(), schema, m.log_time, m.data.to_vec())
        })
        .collect()
}

fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

#[test]
fn moving_boxes_point_clouds_and_cells_read_back() {
    let file = TempFile::new("read-back");
    let options = McapLogOptions {
        base_time_ns: 1_000_000_000,
        ..McapLogOptions::default()
    };
    let mut log = McapLog::create_with_options(&file.0, &options).unwrap();
    // A 1 × 2 × 3 m box moving along x at 2 m/s, logged at 2 Hz.
    for k in 0..5 {
        let t = 0.5 * f64::from(k);
        let c = p(2.0 * t, 0.0, 5.0);
        let b = Box3::new(
            c - nalgebra::Vector3::new(0.5, 1.0, 1.5),
            c + nalgebra::Vector3::new(0.5, 1.0, 1.5),
        )
        .unwrap();
        log.write_boxes_at(TOPIC_MOVERS, t, &[b], MOVER_COLOR)
            .unwrap();
    }
    let scan = [
        p(1.0, 2.0, 3.0),
        p(-4.25, 0.5, 10.0),
        p(100.0, 200.0, 0.125),
    ];
    log.write_point_cloud("/lidar/points", 0.75, &scan).unwrap();
    log.write_point_cloud("/lidar/points", 1.75, &[]).unwrap();
    let cells = [p(0.5, 0.5, 0.5), p(1.5, 0.5, 0.5)];
    log.write_occupied_cells(TOPIC_OCCUPIED_CELLS, 1.0, &cells, 1.0)
        .unwrap();
    let written = log.finish().unwrap();

    let messages = read(&written);
    let mut by_topic: HashMap<&str, Vec<&Message>> = HashMap::new();
    for m in &messages {
        by_topic.entry(m.0.as_str()).or_default().push(m);
    }
    let movers = &by_topic[TOPIC_MOVERS];
    assert_eq!(movers.len(), 5);
    for (k, m) in movers.iter().enumerate() {
        assert_eq!(m.1, "foxglove.SceneUpdate");
        assert_eq!(m.2, 1_000_000_000 + 500_000_000 * k as u64);
        let update = SceneUpdate::decode(&m.3[..]).unwrap();
        let entity = &update.entities[0];
        assert_eq!(entity.id, TOPIC_MOVERS, "one entity, replaced at each time");
        let cube = &entity.cubes[0];
        let position = cube.pose.as_ref().unwrap().position.as_ref().unwrap();
        assert!(
            (position.x - 1.0 * k as f64).abs() < 1e-12,
            "{}",
            position.x
        );
        assert!((position.z - 5.0).abs() < 1e-12);
        let size = cube.size.as_ref().unwrap();
        assert_eq!((size.x, size.y, size.z), (1.0, 2.0, 3.0));
    }

    let clouds = &by_topic["/lidar/points"];
    assert_eq!(clouds.len(), 2);
    assert_eq!(clouds[0].1, "foxglove.PointCloud");
    let cloud = PointCloud::decode(&clouds[0].3[..]).unwrap();
    assert_eq!(cloud.point_stride, 12);
    let names: Vec<&str> = cloud.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["x", "y", "z"]);
    let decoded: Vec<f32> = cloud
        .data
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let expected: Vec<f32> = scan
        .iter()
        .flat_map(|q| [q.x as f32, q.y as f32, q.z as f32])
        .collect();
    assert_eq!(decoded, expected);
    assert!(
        PointCloud::decode(&clouds[1].3[..])
            .unwrap()
            .data
            .is_empty()
    );

    let snapshot = SceneUpdate::decode(&by_topic[TOPIC_OCCUPIED_CELLS][0].3[..]).unwrap();
    let cubes = &snapshot.entities[0].cubes;
    assert_eq!(cubes.len(), 2);
    let x = cubes[1].pose.as_ref().unwrap().position.as_ref().unwrap().x;
    assert!((x - 1.5).abs() < 1e-12);
    assert_eq!(cubes[0].size.as_ref().unwrap().x, 1.0);
    assert!(
        !by_topic.contains_key(TOPIC_OBSTACLES),
        "nothing on the fixed channels"
    );
}

#[test]
fn bad_topics_times_and_values_are_refused_before_writing() {
    let file = TempFile::new("refused");
    let mut log = McapLog::create(&file.0).unwrap();
    let b = Box3::new(p(0.0, 0.0, 0.0), p(1.0, 1.0, 1.0)).unwrap();
    let name = |e: SimError| match e {
        SimError::InvalidInput { name, .. } | SimError::NonFinite { name, .. } => name,
        other => panic!("unexpected {other}"),
    };
    assert_eq!(
        name(log.write_boxes_at("", 0.0, &[b], MOVER_COLOR).unwrap_err()),
        "topic"
    );
    assert_eq!(
        name(
            log.write_boxes_at(TOPIC_OBSTACLES, 0.0, &[b], MOVER_COLOR)
                .unwrap_err()
        ),
        "topic"
    );
    assert_eq!(
        name(
            log.write_boxes_at(TOPIC_MOVERS, -1.0, &[b], MOVER_COLOR)
                .unwrap_err()
        ),
        "t_s"
    );
    assert_eq!(
        name(log.write_point_cloud("/scan", f64::NAN, &[]).unwrap_err()),
        "t_s"
    );
    assert_eq!(
        name(
            log.write_point_cloud("/scan", 0.0, &[p(0.0, f64::INFINITY, 0.0)])
                .unwrap_err()
        ),
        "points"
    );
    assert_eq!(
        name(
            log.write_occupied_cells(TOPIC_OCCUPIED_CELLS, 0.0, &[], 0.0)
                .unwrap_err()
        ),
        "cell_size_m"
    );
    log.write_point_cloud("/scan", 0.0, &[]).unwrap();
    let err = log
        .write_boxes_at("/scan", 0.0, &[b], MOVER_COLOR)
        .unwrap_err();
    assert!(err.to_string().contains("foxglove.PointCloud"), "{err}");
    let written = log.finish().unwrap();
    let topics: Vec<String> = read(&written).into_iter().map(|m| m.0).collect();
    assert_eq!(topics, ["/scan"], "only the one valid message was written");
}

#[test]
fn timed_line_strips_read_back_and_bad_ones_are_refused() {
    let file = TempFile::new("lines");
    let mut log = McapLog::create(&file.0).unwrap();
    let style = crate::LineStyle {
        color: MOVER_COLOR,
        thickness_m: 0.2,
    };
    let plan = [p(0.0, 0.0, 1.0), p(3.0, 4.0, 1.0), p(6.0, 4.0, 2.5)];
    log.write_line_at("/plan", 0.5, &plan, &style).unwrap();
    log.write_line_at("/plan", 1.5, &[], &style).unwrap();
    let nan = [p(0.0, f64::NAN, 0.0)];
    assert!(matches!(
        log.write_line_at("/plan", 2.0, &nan, &style),
        Err(SimError::NonFinite { index: 0, .. })
    ));
    let thin = crate::LineStyle {
        thickness_m: -1.0,
        ..style
    };
    assert!(log.write_line_at("/plan", 2.0, &plan, &thin).is_err());
    assert!(
        log.write_line_at(TOPIC_OBSTACLES, 2.0, &plan, &style)
            .is_err()
    );
    let written = log.finish().unwrap();
    let messages = read(&written);
    assert_eq!(messages.len(), 2, "the refused lines wrote nothing");
    assert_eq!(messages[0].2, 500_000_000);
    let update = SceneUpdate::decode(&messages[0].3[..]).unwrap();
    let line = &update.entities[0].lines[0];
    let xs: Vec<f64> = line.points.iter().map(|q| q.x).collect();
    assert_eq!(xs, [0.0, 3.0, 6.0]);
    assert_eq!(line.thickness, 0.2);
    let cleared = SceneUpdate::decode(&messages[1].3[..]).unwrap();
    assert!(cleared.entities[0].lines.is_empty());
}
