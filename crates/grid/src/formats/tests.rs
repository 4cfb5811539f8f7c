//! Tests of the map options and format detection.

use super::*;

#[test]
fn options_are_validated() {
    let bad = [
        MapOptions {
            resolution: Some(0.0),
            ..MapOptions::default()
        },
        MapOptions {
            resolution: Some(f64::NAN),
            ..MapOptions::default()
        },
        MapOptions {
            origin: Some(Point3::new(f64::INFINITY, 0.0, 0.0)),
            shape: Some([1, 1, 1]),
            ..MapOptions::default()
        },
        MapOptions {
            origin: Some(Point3::origin()),
            ..MapOptions::default()
        },
        MapOptions {
            origin: Some(Point3::origin()),
            shape: Some([1, 0, 1]),
            ..MapOptions::default()
        },
        MapOptions {
            min_points: 0,
            ..MapOptions::default()
        },
        MapOptions {
            min_points: 256,
            ..MapOptions::default()
        },
        MapOptions {
            origin_lonlat: Some((181.0, 0.0)),
            ..MapOptions::default()
        },
        MapOptions {
            origin_lonlat: Some((0.0, -90.5)),
            ..MapOptions::default()
        },
        MapOptions {
            origin_lonlat: Some((f64::NAN, 0.0)),
            ..MapOptions::default()
        },
        MapOptions {
            default_height_m: Some(-1.0),
            ..MapOptions::default()
        },
    ];
    for options in bad {
        let err = options.validate().expect_err("invalid");
        assert!(err.is_invalid_input(), "{err}");
        assert!(err.to_string().starts_with("invalid map option"), "{err}");
    }
    MapOptions {
        origin_lonlat: Some((-180.0, 90.0)),
        ..MapOptions::default()
    }
    .validate()
    .expect("edges of the range are valid");
}

#[test]
fn formats_come_from_the_extension() {
    let cases = [
        ("a.BT", MapFormat::Octomap),
        ("a.pcd", MapFormat::Pcd),
        ("a.laz", MapFormat::Las),
        ("a.STL", MapFormat::Mesh),
        ("a.geojson", MapFormat::Footprints),
        ("a.3dmap", MapFormat::MovingAi),
        ("a.txt", MapFormat::BoxScene),
    ];
    for (name, format) in cases {
        assert_eq!(MapFormat::detect(Path::new(name)).expect(name), format);
    }
    let err = load_map("a.xyz", &MapOptions::default()).expect_err("unknown");
    assert!(
        err.to_string().contains("unknown map format \"xyz\""),
        "{err}"
    );
}

#[test]
fn point_formats_need_a_resolution() {
    let err = load_map("/nonexistent/a.pcd", &MapOptions::default()).expect_err("no res");
    assert!(matches!(err, MapError::NeedsResolution { .. }), "{err}");
    assert!(err.is_invalid_input());
}

#[cfg(not(feature = "mesh"))]
#[test]
fn a_missing_feature_is_named() {
    let options = MapOptions {
        resolution: Some(1.0),
        ..MapOptions::default()
    };
    let err = load_map("/nonexistent/a.obj", &options).expect_err("no mesh feature");
    assert!(err.to_string().contains("cargo feature `mesh`"), "{err}");
}
