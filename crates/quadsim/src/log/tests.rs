use super::writer::subsample;
use super::*;
use crate::SimError;
use approx::assert_relative_eq;
use foxglove::Decode;
use foxglove::messages::{FrameTransform, PosesInFrame, SceneUpdate, line_primitive};
use nalgebra::{Point3, UnitQuaternion};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Tells apart the directories of the tests that run at once.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A fresh directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "dastar-quadsim-log-{tag}-{}-{n}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn entries(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

/// A 2 s flight sampled at 1 kHz along x at 1 m/s, yawing slowly.
fn flight() -> (Vec<f64>, Vec<Point3<f64>>, Vec<[f64; 3]>) {
    let t: Vec<f64> = (0..=2000).map(|i| f64::from(i) * 0.001).collect();
    let pos = t.iter().map(|&t| p(t, 0.5 * t, 1.0)).collect();
    let att = t.iter().map(|&t| [0.1 * t, 0.02, -0.03]).collect();
    (t, pos, att)
}

fn write_full(path: &Path) -> PathBuf {
    let mut log = McapLog::create(path).unwrap();
    log.write_obstacles(&[
        Box3::new(p(1.0, 1.0, 0.0), p(2.0, 3.0, 4.0)).unwrap(),
        Box3::new(p(-1.0, 0.0, 0.0), p(0.0, 1.0, 2.0)).unwrap(),
    ])
    .unwrap();
    let raw = [p(0.0, 0.0, 1.0), p(1.0, 0.0, 1.0), p(2.0, 1.0, 1.0)];
    for topic in [PathTopic::Raw, PathTopic::Waypoints, PathTopic::Smoothed] {
        log.write_path(topic, &raw, &LineStyle::for_topic(topic))
            .unwrap();
    }
    let (t, pos, att) = flight();
    log.write_flight(&t, &pos, &att).unwrap();
    log.write_metrics(&serde_json::json!({"distance_m": 2.236, "reach_time_s": 2.0}))
        .unwrap();
    log.finish().unwrap()
}

#[test]
fn read_back_topics_schemas_counts_and_times() {
    let dir = TempDir::new("readback");
    let path = write_full(&dir.join("run.mcap"));
    assert_eq!(path, dir.join("run.mcap"));
    assert_eq!(dir.entries(), vec!["run.mcap".to_owned()]);
    let bytes = std::fs::read(&path).unwrap();

    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    let mut channels: Vec<_> = summary.channels.values().collect();
    channels.sort_by_key(|c| c.id);
    let listed: Vec<(&str, &str, &str)> = channels
        .iter()
        .map(|c| {
            (
                c.topic.as_str(),
                c.schema.as_ref().unwrap().name.as_str(),
                c.message_encoding.as_str(),
            )
        })
        .collect();
    assert_eq!(
        listed,
        vec![
            ("/obstacles", "foxglove.SceneUpdate", "protobuf"),
            ("/path/raw", "foxglove.SceneUpdate", "protobuf"),
            ("/path/waypoints", "foxglove.SceneUpdate", "protobuf"),
            ("/path/smoothed", "foxglove.SceneUpdate", "protobuf"),
            ("/uav/pose", "foxglove.FrameTransform", "protobuf"),
            ("/uav/trajectory", "foxglove.PosesInFrame", "protobuf"),
            ("/metrics", "dastar.Metrics", "json"),
        ]
    );
    assert_eq!(summary.schemas.len(), 4);
    for c in &channels {
        let schema = c.schema.as_ref().unwrap();
        let expected = if c.topic == TOPIC_METRICS {
            "jsonschema"
        } else {
            "protobuf"
        };
        assert_eq!(schema.encoding, expected);
        assert!(!schema.data.is_empty());
    }

    let stats = summary.stats.as_ref().unwrap();
    let count = |topic: &str| {
        let id = channels.iter().find(|c| c.topic == topic).unwrap().id;
        stats.channel_message_counts.get(&id).copied().unwrap_or(0)
    };
    // 2 s at 50 Hz: t = 0, 0.02, …, 2.0 → 101 poses; 0.1 s overview in one message.
    assert_eq!(count(TOPIC_UAV_POSE), 101);
    assert_eq!(count(TOPIC_UAV_TRAJECTORY), 1);
    assert_eq!(count(TOPIC_OBSTACLES), 1);
    assert_eq!(count(TOPIC_METRICS), 1);
    assert_eq!(stats.message_count, 107);
    assert_eq!(stats.message_start_time, 0);
    assert_eq!(stats.message_end_time, 2_000_000_000);

    let mut previous = 0;
    let mut by_topic: HashMap<String, Vec<mcap::Message>> = HashMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert!(m.log_time >= previous, "log times decrease in file order");
        previous = m.log_time;
        by_topic.entry(m.channel.topic.clone()).or_default().push(m);
    }

    let obstacles = SceneUpdate::decode(&by_topic[TOPIC_OBSTACLES][0].data[..]).unwrap();
    let cubes = &obstacles.entities[0].cubes;
    assert_eq!(cubes.len(), 2);
    let centre = cubes[0].pose.unwrap().position.unwrap();
    let size = cubes[0].size.unwrap();
    assert_relative_eq!(centre.y, 2.0);
    assert_relative_eq!(size.z, 4.0);
    assert_eq!(obstacles.entities[0].frame_id, WORLD_FRAME);

    let waypoints = SceneUpdate::decode(&by_topic[TOPIC_PATH_WAYPOINTS][0].data[..]).unwrap();
    assert_eq!(waypoints.entities[0].lines[0].points.len(), 3);
    assert_eq!(waypoints.entities[0].spheres.len(), 3);
    let smoothed = SceneUpdate::decode(&by_topic[TOPIC_PATH_SMOOTHED][0].data[..]).unwrap();
    assert!(smoothed.entities[0].spheres.is_empty());
    assert_eq!(
        smoothed.entities[0].lines[0].r#type,
        line_primitive::Type::LineStrip as i32
    );

    let overview = PosesInFrame::decode(&by_topic[TOPIC_UAV_TRAJECTORY][0].data[..]).unwrap();
    assert_eq!(overview.poses.len(), 21);

    // The last pose: t = 2 s, x = 2, yaw 0.2, pitch 0.02, roll -0.03.
    let last = by_topic[TOPIC_UAV_POSE].last().unwrap();
    assert_eq!(last.log_time, 2_000_000_000);
    assert_eq!(last.sequence, 100);
    let tf = FrameTransform::decode(&last.data[..]).unwrap();
    assert_eq!(
        (tf.parent_frame_id.as_str(), tf.child_frame_id.as_str()),
        ("world", "uav")
    );
    assert_relative_eq!(tf.translation.unwrap().x, 2.0, epsilon = 1e-12);
    let r = tf.rotation.unwrap();
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z));
    let (roll, pitch, yaw) = q.euler_angles();
    assert_relative_eq!(yaw, 0.2, epsilon = 1e-12);
    assert_relative_eq!(pitch, 0.02, epsilon = 1e-12);
    assert_relative_eq!(roll, -0.03, epsilon = 1e-12);
    assert_eq!(tf.timestamp.unwrap().sec(), 2);

    let metrics: serde_json::Value =
        serde_json::from_slice(&by_topic[TOPIC_METRICS][0].data).unwrap();
    assert_relative_eq!(metrics["distance_m"].as_f64().unwrap(), 2.236);
    assert_eq!(by_topic[TOPIC_METRICS][0].log_time, 2_000_000_000);
}

#[test]
fn same_inputs_give_same_bytes() {
    let dir = TempDir::new("determinism");
    let a = std::fs::read(write_full(&dir.join("a.mcap"))).unwrap();
    let b = std::fs::read(write_full(&dir.join("b.mcap"))).unwrap();
    assert!(a.len() > 1000);
    assert!(a == b, "two writes of the same inputs differ");
}

#[test]
fn base_time_shifts_log_times() {
    let dir = TempDir::new("base");
    let options = McapLogOptions {
        base_time_ns: 1_700_000_000_000_000_000,
        pose_period_s: 0.0,
        compress: false,
        ..McapLogOptions::default()
    };
    let mut log = McapLog::create_with_options(dir.join("b.mcap"), &options).unwrap();
    log.write_flight(
        &[0.0, 0.25],
        &[p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0)],
        &[[0.0; 3]; 2],
    )
    .unwrap();
    let bytes = std::fs::read(log.finish().unwrap()).unwrap();
    let times: Vec<u64> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap().log_time)
        .collect();
    let base = options.base_time_ns;
    assert_eq!(times, vec![base, base, base + 250_000_000]);
}

#[test]
fn pose_period_zero_keeps_every_sample() {
    let kept: Vec<usize> = subsample(&[0.0, 0.001, 0.002, 0.003], 0.0).collect();
    assert_eq!(kept, vec![0, 1, 2, 3]);
    let kept: Vec<usize> = subsample(&[0.0, 0.01, 0.02, 0.03, 0.035], 0.02).collect();
    assert_eq!(kept, vec![0, 2, 4]);
    let kept: Vec<usize> = subsample(&[0.5], 0.02).collect();
    assert_eq!(kept, vec![0]);
}

#[test]
fn drop_without_finish_leaves_no_file() {
    let dir = TempDir::new("drop");
    let target = dir.join("run.mcap");
    {
        let mut log = McapLog::create(&target).unwrap();
        log.write_obstacles(&[]).unwrap();
        assert_eq!(
            dir.entries().len(),
            1,
            "the temporary file exists while writing"
        );
        assert!(!target.exists());
    }
    assert!(dir.entries().is_empty());
}

#[test]
fn error_mid_way_leaves_no_file() {
    let dir = TempDir::new("midway");
    let target = dir.join("run.mcap");
    let mut log = McapLog::create(&target).unwrap();
    log.write_obstacles(&[]).unwrap();
    let err = log
        .write_path(
            PathTopic::Raw,
            &[p(0.0, 0.0, 0.0), p(f64::NAN, 0.0, 0.0)],
            &LineStyle::for_topic(PathTopic::Raw),
        )
        .unwrap_err();
    assert!(
        matches!(
            err,
            SimError::NonFinite {
                name: "points",
                index: 1
            }
        ),
        "{err}"
    );
    drop(log);
    assert!(!target.exists());
    assert!(dir.entries().is_empty());
}

#[test]
fn finish_keeps_an_existing_target_until_the_rename() {
    let dir = TempDir::new("replace");
    let target = dir.join("run.mcap");
    std::fs::write(&target, b"old").unwrap();
    let log = McapLog::create(&target).unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"old");
    log.finish().unwrap();
    let bytes = std::fs::read(&target).unwrap();
    assert!(bytes.starts_with(mcap::MAGIC));
    assert_eq!(dir.entries(), vec!["run.mcap".to_owned()]);
}

#[test]
fn rename_failure_is_io_error_naming_target_and_cleans_up() {
    let dir = TempDir::new("renamefail");
    // A non-empty directory in the way: renaming a file onto it fails.
    let target = dir.join("taken");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("inside"), b"x").unwrap();
    let log = McapLog::create(&target).unwrap();
    let err = log.finish().unwrap_err();
    match &err {
        SimError::Io { path, .. } => assert_eq!(path, &target),
        other => panic!("expected Io, got {other}"),
    }
    assert!(err.to_string().contains("taken"), "{err}");
    assert_eq!(dir.entries(), vec!["taken".to_owned()]);
}

#[test]
fn missing_directory_is_io_error_naming_path() {
    let dir = TempDir::new("nodir");
    let target = dir.join("missing").join("run.mcap");
    let err = McapLog::create(&target).unwrap_err();
    match &err {
        SimError::Io { path, source } => {
            assert!(path.starts_with(dir.join("missing")));
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("expected Io, got {other}"),
    }
    assert!(err.to_string().contains("missing"), "{err}");
}

#[test]
fn path_without_file_name_is_rejected() {
    let err = McapLog::create("/").unwrap_err();
    assert!(
        matches!(err, SimError::InvalidInput { name: "path", .. }),
        "{err}"
    );
}

#[test]
fn bad_options_are_rejected() {
    for (options, field) in [
        (
            McapLogOptions {
                pose_period_s: -1.0,
                ..McapLogOptions::default()
            },
            "pose_period_s",
        ),
        (
            McapLogOptions {
                trajectory_period_s: f64::NAN,
                ..McapLogOptions::default()
            },
            "trajectory_period_s",
        ),
        (
            McapLogOptions {
                base_time_ns: u64::MAX,
                ..McapLogOptions::default()
            },
            "base_time_ns",
        ),
    ] {
        match options.validate() {
            Err(SimError::InvalidInput { name, .. }) => assert_eq!(name, field),
            other => panic!("expected InvalidInput for {field}, got {other:?}"),
        }
    }
    assert!(McapLogOptions::default().validate().is_ok());
}

#[test]
fn invalid_box_is_rejected() {
    let err = Box3::new(p(0.0, 2.0, 0.0), p(1.0, 1.0, 1.0)).unwrap_err();
    assert!(err.to_string().contains("min"), "{err}");
    assert!(matches!(err, SimError::InvalidInput { name: "boxes", .. }));
    let err = Box3::new(p(0.0, 0.0, f64::INFINITY), p(1.0, 1.0, 1.0)).unwrap_err();
    assert!(matches!(
        err,
        SimError::NonFinite {
            name: "boxes",
            index: 0
        }
    ));
}

#[test]
fn invalid_box_in_slice_names_its_index() {
    let dir = TempDir::new("boxes");
    let mut log = McapLog::create(dir.join("b.mcap")).unwrap();
    let good = Box3::new(p(0.0, 0.0, 0.0), p(1.0, 1.0, 1.0)).unwrap();
    let bad = Box3 {
        min: p(0.0, 0.0, f64::NAN),
        max: p(1.0, 1.0, 1.0),
    };
    let err = log.write_obstacles(&[good, bad]).unwrap_err();
    assert!(
        matches!(
            err,
            SimError::NonFinite {
                name: "boxes",
                index: 1
            }
        ),
        "{err}"
    );
    let flipped = Box3 {
        min: p(0.0, 0.0, 2.0),
        max: p(1.0, 1.0, 1.0),
    };
    let err = log.write_obstacles(&[good, good, flipped]).unwrap_err();
    assert!(err.to_string().contains("box 2"), "{err}");
}

#[test]
fn invalid_color_is_rejected() {
    let dir = TempDir::new("color");
    let mut log = McapLog::create(dir.join("c.mcap")).unwrap();
    let err = log
        .write_obstacles_with_color(&[], Rgba::new(1.5, 0.0, 0.0, 1.0))
        .unwrap_err();
    assert!(err.to_string().contains("1.5"), "{err}");
}

#[test]
fn invalid_thickness_is_rejected() {
    let dir = TempDir::new("thick");
    let mut log = McapLog::create(dir.join("t.mcap")).unwrap();
    let style = LineStyle {
        thickness_m: 0.0,
        ..LineStyle::for_topic(PathTopic::Raw)
    };
    let err = log
        .write_path(PathTopic::Raw, &[p(0.0, 0.0, 0.0)], &style)
        .unwrap_err();
    assert!(matches!(
        err,
        SimError::InvalidInput {
            name: "style.thickness_m",
            ..
        }
    ));
}

#[test]
fn empty_path_is_rejected() {
    let dir = TempDir::new("emptypath");
    let mut log = McapLog::create(dir.join("e.mcap")).unwrap();
    let err = log
        .write_path(
            PathTopic::Smoothed,
            &[],
            &LineStyle::for_topic(PathTopic::Smoothed),
        )
        .unwrap_err();
    assert!(matches!(err, SimError::EmptyInput { name: "points" }));
}

#[test]
fn flight_length_mismatch_is_rejected() {
    let dir = TempDir::new("mismatch");
    let mut log = McapLog::create(dir.join("m.mcap")).unwrap();
    let err = log
        .write_flight(&[0.0, 1.0], &[p(0.0, 0.0, 0.0)], &[[0.0; 3]; 2])
        .unwrap_err();
    assert!(
        matches!(
            err,
            SimError::LengthMismatch {
                name: "positions",
                expected: 2,
                found: 1
            }
        ),
        "{err}"
    );
    let err = log
        .write_flight(&[0.0, 1.0], &[p(0.0, 0.0, 0.0); 2], &[[0.0; 3]; 3])
        .unwrap_err();
    assert!(matches!(
        err,
        SimError::LengthMismatch {
            name: "yaw_pitch_roll_rad",
            expected: 2,
            found: 3
        }
    ));
}

#[test]
fn empty_flight_is_rejected() {
    let dir = TempDir::new("emptyflight");
    let mut log = McapLog::create(dir.join("e.mcap")).unwrap();
    let err = log.write_flight(&[], &[], &[]).unwrap_err();
    assert!(matches!(err, SimError::EmptyInput { name: "t_s" }));
}

#[test]
fn bad_flight_times_are_rejected() {
    let dir = TempDir::new("times");
    let mut log = McapLog::create(dir.join("t.mcap")).unwrap();
    let pos = [p(0.0, 0.0, 0.0); 2];
    let att = [[0.0; 3]; 2];
    let err = log.write_flight(&[0.0, f64::NAN], &pos, &att).unwrap_err();
    assert!(
        matches!(
            err,
            SimError::NonFinite {
                name: "t_s",
                index: 1
            }
        ),
        "{err}"
    );
    for t in [[-1.0, 0.0], [1.0, 0.5], [0.0, 1e10]] {
        let err = log.write_flight(&t, &pos, &att).unwrap_err();
        assert!(
            matches!(err, SimError::InvalidInput { name: "t_s", .. }),
            "{t:?}: {err}"
        );
    }
}

#[test]
fn non_finite_position_is_rejected() {
    let dir = TempDir::new("pos");
    let mut log = McapLog::create(dir.join("p.mcap")).unwrap();
    let err = log
        .write_flight(
            &[0.0, 1.0],
            &[p(0.0, 0.0, 0.0), p(0.0, f64::NAN, 0.0)],
            &[[0.0; 3]; 2],
        )
        .unwrap_err();
    assert!(
        matches!(
            err,
            SimError::NonFinite {
                name: "positions",
                index: 1
            }
        ),
        "{err}"
    );
}

#[test]
fn non_finite_attitude_is_rejected() {
    let dir = TempDir::new("att");
    let mut log = McapLog::create(dir.join("a.mcap")).unwrap();
    let err = log
        .write_flight(&[0.0], &[p(0.0, 0.0, 0.0)], &[[0.0, f64::INFINITY, 0.0]])
        .unwrap_err();
    assert!(matches!(
        err,
        SimError::NonFinite {
            name: "yaw_pitch_roll_rad",
            index: 0
        }
    ));
}

#[test]
fn metrics_must_be_an_object() {
    let dir = TempDir::new("metrics");
    let mut log = McapLog::create(dir.join("m.mcap")).unwrap();
    let err = log.write_metrics(&serde_json::json!([1, 2])).unwrap_err();
    assert!(matches!(
        err,
        SimError::InvalidInput {
            name: "metrics",
            ..
        }
    ));
}

#[test]
fn path_topic_names() {
    assert_eq!(PathTopic::Raw.topic(), "/path/raw");
    assert_eq!(PathTopic::Waypoints.topic(), "/path/waypoints");
    assert_eq!(PathTopic::Smoothed.topic(), "/path/smoothed");
}
