//! Tests of the footprint reader.

use super::*;
use std::io::Write;

fn write(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("dastar-footprints-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::File::create(&path)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    path
}

fn opts(resolution: f64) -> MapOptions {
    MapOptions {
        resolution: Some(resolution),
        ..MapOptions::default()
    }
}

fn strict(resolution: f64) -> MapOptions {
    MapOptions {
        strict: true,
        ..opts(resolution)
    }
}

fn grid_of(path: &std::path::Path, opts: &MapOptions) -> crate::Result<VoxelGrid> {
    read_footprints(path, opts).map(|(grid, _)| grid)
}

const SQUARE: &str = r#"{"type":"Polygon","coordinates":[[[0,0],[4,0],[4,4],[0,4],[0,0]]]}"#;

fn collection(features: &[(&str, &str)]) -> String {
    let f: Vec<String> = features
        .iter()
        .map(|(g, p)| format!(r#"{{"type":"Feature","geometry":{g},"properties":{p}}}"#))
        .collect();
    format!(
        r#"{{"type":"FeatureCollection","features":[{}]}}"#,
        f.join(",")
    )
}

#[test]
fn heights_from_height_levels_or_default() {
    let text = collection(&[
        (SQUARE, r#"{"height": 6}"#),
        (
            r#"{"type":"Polygon","coordinates":[[[10,0],[12,0],[12,2],[10,2],[10,0]]]}"#,
            r#"{"building:levels": "4"}"#,
        ),
    ]);
    let grid = grid_of(&write("h.geojson", &text), &opts(1.0)).unwrap();
    assert_eq!(grid.dims(), [12, 4, 12]);
    assert_eq!(grid.occupied_count(), 16 * 6 + 4 * 12);
    let text = collection(&[(SQUARE, r#"{"name": "x"}"#)]);
    let path = write("d.geojson", &text);
    let err = grid_of(&path, &strict(1.0)).unwrap_err();
    assert!(
        matches!(
            err,
            GridError::Footprint(FootprintError::MissingHeight { feature: 0, .. })
        ),
        "{err}"
    );
    let with_default = MapOptions {
        default_height_m: Some(2.5),
        ..opts(0.5)
    };
    let grid = grid_of(&path, &with_default).unwrap();
    assert_eq!(grid.occupied_count(), 8 * 8 * 5);
}

#[test]
fn bad_features_are_typed_errors() {
    let cases = [
        (
            collection(&[(r#"{"type":"Point","coordinates":[1,2]}"#, r#"{"height":3}"#)]),
            "NotPolygon",
        ),
        (collection(&[("null", r#"{"height":3}"#)]), "NotPolygon"),
        (
            collection(&[(
                r#"{"type":"Polygon","coordinates":[[[0,0],[2,2],[2,0],[0,2],[0,0]]]}"#,
                r#"{"height":3}"#,
            )]),
            "SelfIntersecting",
        ),
        (collection(&[(SQUARE, r#"{"height":-3}"#)]), "BadHeight"),
        (collection(&[(SQUARE, r#"{"height":"tall"}"#)]), "BadHeight"),
        (
            collection(&[(
                r#"{"type":"Polygon","coordinates":[[[0,0],[2,2],[0,0]]]}"#,
                r#"{"height":3}"#,
            )]),
            "BadRing",
        ),
        (
            r#"{"type":"FeatureCollection","features":[{"type":"Feat"#.to_owned(),
            "Json",
        ),
        ("not json at all".to_owned(), "Json"),
    ];
    for (n, (text, want)) in cases.iter().enumerate() {
        let err = grid_of(&write(&format!("bad{n}.geojson"), text), &strict(1.0)).unwrap_err();
        assert!(format!("{err:?}").contains(want), "case {n}: {err:?}");
    }
    let lonlat = MapOptions {
        origin_lonlat: Some((13.4, 52.5)),
        ..opts(1.0)
    };
    let far = collection(&[(
        r#"{"type":"Polygon","coordinates":[[[13.4,52.5],[13.5,52.5],[13.5,95.0],[13.4,52.5]]]}"#,
        r#"{"height":3}"#,
    )]);
    let err = grid_of(&write("far.geojson", &far), &lonlat).unwrap_err();
    assert!(
        matches!(
            err,
            GridError::Footprint(FootprintError::LonLatOutOfRange { .. })
        ),
        "{err}"
    );
    let bad_origin = MapOptions {
        origin_lonlat: Some((200.0, 0.0)),
        ..opts(1.0)
    };
    let err = grid_of(
        &write("ok.geojson", &collection(&[(SQUARE, r#"{"height":3}"#)])),
        &bad_origin,
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            GridError::Footprint(FootprintError::LonLatOutOfRange { .. })
        ),
        "{err}"
    );
    // Bounds count cells, so they need a cell size.
    let counted = MapOptions {
        origin: Some(nalgebra::Point3::origin()),
        shape: Some([4, 4, 4]),
        ..MapOptions::default()
    };
    let err = grid_of(&write("ok2.geojson", SQUARE), &counted).unwrap_err();
    assert!(
        matches!(
            err,
            GridError::Footprint(FootprintError::NoResolution { .. })
        ),
        "{err}"
    );
}

#[test]
#[expect(
    clippy::float_cmp,
    reason = "cell sizes on the 1-2-5 series are exact, and the grid keeps the one it is given"
)]
fn without_a_resolution_footprints_get_metre_cells_coarsened_under_the_cap() {
    let path = write("hut3.geojson", &collection(&[(SQUARE, r#"{"height": 3}"#)]));
    let (grid, _, chosen) = read_footprints_sized(&path, &MapOptions::default()).unwrap();
    assert_eq!(grid.resolution_m(), 1.0);
    assert_eq!(grid.dims(), [4, 4, 3]);
    let chosen = chosen.expect("a chosen size");
    assert_eq!(chosen.coarsened_from_m, None);
    // Two huts 12 km apart, 30 m tall: 4.3·10⁹ cells at 1 m and 5.4·10⁸ at 2 m, over the cap;
    // 5 m fits.
    let far = r#"{"type":"Polygon","coordinates":[[[12000,12000],[12004,12000],[12004,12004],[12000,12004],[12000,12000]]]}"#;
    let path = write(
        "far.geojson",
        &collection(&[(SQUARE, r#"{"height": 30}"#), (far, r#"{"height": 30}"#)]),
    );
    let (grid, _, chosen) = read_footprints_sized(&path, &MapOptions::default()).unwrap();
    let chosen = chosen.expect("a chosen size");
    assert!(grid.cell_count() as u64 <= crate::formats::DEFAULT_CELL_CAP);
    assert_eq!(chosen.coarsened_from_m, Some(1.0));
    assert_eq!(grid.resolution_m(), chosen.resolution_m);
    assert_eq!(chosen.resolution_m, 5.0);
    // The size before it would not have fitted.
    let finer = [1.0, 2.0, 5.0, 10.0, 20.0]
        .into_iter()
        .take_while(|&r| r < chosen.resolution_m)
        .last()
        .expect("a finer size");
    let cells = (12004.0 / finer).ceil().powi(2) * (30.0 / finer).ceil();
    assert!(cells > crate::formats::DEFAULT_CELL_CAP as f64, "{cells}");
}

#[test]
fn single_feature_and_multipolygon_with_hole() {
    let text = r#"{"type":"Feature","properties":{"height":2},"geometry":{"type":"MultiPolygon",
        "coordinates":[[[[0,0],[6,0],[6,6],[0,6],[0,0]],[[2,2],[2,4],[4,4],[4,2],[2,2]]],
                       [[[8,0],[9,0],[9,1],[8,1],[8,0]]]]}}"#;
    let grid = grid_of(&write("one.geojson", text), &opts(1.0)).unwrap();
    assert_eq!(grid.dims(), [9, 6, 2]);
    assert_eq!(grid.occupied_count(), (36 - 4 + 1) * 2);
    assert!(!grid.is_occupied(crate::GridIndex::new(2, 2, 0)));
    assert!(!grid.is_occupied(crate::GridIndex::new(3, 3, 1)));
}

#[test]
fn unusable_features_are_skipped_and_counted_by_reason() {
    let levels_zero = r#"{"building:levels": 0}"#;
    let text = format!(
        r#"{{"type":"FeatureCollection","features":[
            {{"type":"Feature","id":"way/7","geometry":{SQUARE},"properties":{levels_zero}}},
            {{"type":"Feature","geometry":{SQUARE},"properties":{{"@id":"way/8","building:levels":"0"}}}},
            {{"type":"Feature","geometry":{{"type":"Polygon","coordinates":[[[0,0],[2,2],[0,0]]]}},"properties":{{"height":3}}}},
            {{"type":"Feature","geometry":{{"type":"Point","coordinates":[1,2]}},"properties":{{"height":3}}}},
            {{"type":"Feature","geometry":{SQUARE},"properties":{{"name":"no height"}}}},
            {{"type":"Feature","geometry":{{"type":"Polygon","coordinates":[[[10,0],[12,0],[12,2],[10,2],[10,0]]]}},"properties":{{"building:levels":2}}}}
        ]}}"#
    );
    let path = write("skip.geojson", &text);
    let (grid, report) = read_footprints(&path, &opts(1.0)).unwrap();
    // Only the last feature is used: 2 × 2 m, two storeys of 3 m.
    assert_eq!(grid.occupied_count(), 4 * 6);
    assert_eq!((report.features, report.used), (6, 1));
    let reasons: Vec<_> = report
        .skipped
        .iter()
        .map(|s| (s.reason, s.count, s.first_feature.as_str()))
        .collect();
    assert_eq!(
        reasons,
        vec![
            (SkipReason::NotPolygon, 1, "feature 3"),
            (SkipReason::DegenerateRing, 1, "feature 2"),
            (SkipReason::MissingHeight, 1, "feature 4"),
            (SkipReason::BadHeight, 2, "feature 0 (id way/7)"),
        ]
    );
    let warnings = report.warnings("skip.geojson");
    assert_eq!(warnings.len(), 4);
    assert!(
        warnings[3].contains("skipped 2 of 6") && warnings[3].contains("way/7"),
        "{}",
        warnings[3]
    );
    // The storey height is the caller's, and strict refuses the first unusable feature.
    let tall = MapOptions {
        levels_height_m: 4.0,
        ..opts(1.0)
    };
    assert_eq!(grid_of(&path, &tall).unwrap().occupied_count(), 4 * 8);
    let err = grid_of(&path, &strict(1.0)).unwrap_err();
    assert!(
        matches!(
            &err,
            GridError::Footprint(FootprintError::BadHeight { feature, .. }) if feature == "0"
        ),
        "{err}"
    );
}

/// An OpenStreetMap export is in degrees: read as metres without `origin_lonlat`, a city would
/// be one cell, so the reader projects it about the data's centre and says so, with the origin
/// that gives the same grid.
#[test]
fn degrees_without_an_origin_are_projected_about_their_centre() {
    let block = r#"{"type":"Polygon","coordinates":[[[12.4801,41.9020],[12.4809,41.9020],[12.4809,41.9027],[12.4801,41.9027],[12.4801,41.9020]]]}"#;
    let path = write("rome.geojson", &collection(&[(block, r#"{"height": 12}"#)]));
    let (grid, report) = read_footprints(&path, &opts(1.0)).unwrap();
    let (lon, lat) = report.chosen_origin_lonlat.expect("a chosen origin");
    assert!((lon - 12.4805).abs() < 1e-12 && (lat - 41.90235).abs() < 1e-12);
    let note = report.origin_note("rome.geojson").expect("a note");
    // Printed in full, so the flag reproduces the origin to the last bit.
    assert!(
        note.contains(&format!("--origin-lonlat {lon},{lat} ")),
        "{note}"
    );
    let given = MapOptions {
        origin_lonlat: Some((12.4805, 41.90235)),
        ..opts(1.0)
    };
    let (same, given_report) = read_footprints(&path, &given).unwrap();
    assert_eq!(same, grid);
    assert_eq!(same.origin(), grid.origin());
    assert_eq!(given_report.chosen_origin_lonlat, None);
    assert_eq!(given_report.origin_lonlat, Some((12.4805, 41.90235)));
    assert_eq!(report.origin_lonlat, Some((lon, lat)));
    assert_eq!(given_report.origin_note("rome.geojson"), None);
    // With the origin the block is about 66 × 78 m.
    let lonlat = MapOptions {
        origin_lonlat: Some((12.4805, 41.90235)),
        ..opts(1.0)
    };
    let grid = grid_of(&path, &lonlat).unwrap();
    assert!(
        (60..=72).contains(&grid.nx()) && (72..=84).contains(&grid.ny()),
        "{:?}",
        grid.dims()
    );
    // A file whose every feature is skipped has no extent to judge: it fails for that reason.
    let bare = write(
        "bare.geojson",
        &collection(&[(block, r#"{"name": "no height"}"#)]),
    );
    assert!(matches!(
        grid_of(&bare, &opts(1.0)).unwrap_err(),
        GridError::Footprint(FootprintError::NoFootprints { .. })
    ));
    // A local map in metres, however small its coordinates, is a metre or more across.
    let hut = write("hut.geojson", &collection(&[(SQUARE, r#"{"height": 3}"#)]));
    assert_eq!(grid_of(&hut, &opts(1.0)).unwrap().dims(), [4, 4, 3]);
}
