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
fn caller_bounds_without_a_resolution_are_refused() {
    let options = MapOptions {
        origin: Some(Point3::origin()),
        shape: Some([4, 4, 4]),
        ..MapOptions::default()
    };
    let err = load_map("/nonexistent/a.pcd", &options).expect_err("no res");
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

/// One of the reference-library fixtures in `examples/maps`.
#[cfg(all(feature = "pointcloud", feature = "mesh", feature = "footprints"))]
fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/maps")
        .join(name)
}

/// Each fixture loads without a resolution at the size the report names, and that grid is the
/// one an explicit resolution of that size gives.
#[cfg(all(feature = "pointcloud", feature = "mesh", feature = "footprints"))]
#[test]
#[expect(
    clippy::float_cmp,
    reason = "cell sizes on the 1-2-5 series are exact, and the grid keeps the one it is given"
)]
fn every_fixture_loads_without_a_resolution_at_the_size_it_reports() {
    let files = [
        "block.ply",
        "block.pcd",
        "block.las",
        "block.laz",
        "campus.obj",
        "campus.stl",
        "campus.glb",
        "campus_mesh.ply",
        "campus.geojson",
    ];
    for name in files {
        let path = fixture(name);
        let loaded = load_map_with_report(&path, &MapOptions::default()).expect(name);
        let chosen = loaded.cell_size.expect(name);
        assert_eq!(loaded.grid.resolution_m(), chosen.resolution_m, "{name}");
        assert!(
            chosen.resolution_m >= cell_size::MIN_DEFAULT_CELL_M,
            "{name}"
        );
        assert_eq!(
            cell_size::series_ceil(chosen.resolution_m),
            chosen.resolution_m
        );
        let explicit = MapOptions {
            resolution: Some(chosen.resolution_m),
            ..MapOptions::default()
        };
        let again = load_map_with_report(&path, &explicit).expect(name);
        assert_eq!(again.grid, loaded.grid, "{name}");
        assert_eq!(again.grid.origin(), loaded.grid.origin(), "{name}");
        assert!(again.cell_size.is_none(), "{name}");
        let basis_ok = match (loaded.format, chosen.basis) {
            (MapFormat::Las, CellSizeBasis::AerialSpacing { spacing_m }) => {
                spacing_m <= chosen.resolution_m
            }
            (
                MapFormat::Pcd | MapFormat::PlyPoints,
                CellSizeBasis::NeighbourSpacing { spacing_m, .. },
            ) => spacing_m <= chosen.resolution_m,
            (MapFormat::Mesh, CellSizeBasis::MeshExtent { longest_side_m }) => {
                longest_side_m / 1000.0 <= chosen.resolution_m
            }
            (MapFormat::Footprints, CellSizeBasis::Scene) => chosen.resolution_m == 1.0,
            _ => false,
        };
        assert!(basis_ok, "{name}: {:?} {chosen:?}", loaded.format);
    }
    // Formats with their own cell size choose none.
    let bt = load_map_with_report(fixture("block.bt"), &MapOptions::default()).expect("bt");
    assert!(bt.cell_size.is_none());
}

/// The fixture in lon/lat loads without an origin: projected about its centre, with a note
/// naming the origin that gives the same grid.
#[cfg(all(feature = "pointcloud", feature = "mesh", feature = "footprints"))]
#[test]
fn lonlat_footprints_load_without_an_origin() {
    let path = fixture("campus_lonlat.geojson");
    let loaded = load_map_with_report(&path, &MapOptions::default()).expect("loads");
    let report = loaded.footprints.as_ref().expect("a footprint report");
    let (lon, lat) = report.chosen_origin_lonlat.expect("an origin");
    assert_eq!(loaded.notes.len(), 1, "{:?}", loaded.notes);
    assert_eq!(loaded.origin_lonlat(), Some((lon, lat)));
    let given = format!("--origin-lonlat {lon},{lat} ");
    assert!(loaded.notes[0].contains(&given), "{}", loaded.notes[0]);
    let with_origin = MapOptions {
        origin_lonlat: Some((lon, lat)),
        ..MapOptions::default()
    };
    let again = load_map_with_report(&path, &with_origin).expect("loads");
    assert_eq!(again.grid, loaded.grid);
    assert!(again.notes.is_empty());
    assert_eq!(again.origin_lonlat(), Some((lon, lat)));
}

/// A cloud whose own spacing would make too many cells is read at a coarser size, not refused.
#[cfg(feature = "pointcloud")]
#[test]
fn a_cloud_past_the_cap_is_coarsened() {
    use std::fmt::Write as _;
    let dir = std::env::temp_dir().join(format!("dastar-cell-cap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("spread.ply");
    // A 0.01 m lattice (100 × 100) and one point 5 km away: 0.05 m cells would be 10¹¹.
    let mut text = String::from(
        "ply\nformat ascii 1.0\nelement vertex 10001\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
    );
    for i in 0..10_000 {
        let (x, y) = (f64::from(i % 100) * 0.01, f64::from(i / 100) * 0.01);
        writeln!(text, "{x} {y} 0").expect("a String takes writes");
    }
    text.push_str("5000 5000 10\n");
    std::fs::write(&path, text).expect("write");
    let loaded = load_map_with_report(&path, &MapOptions::default()).expect("loads");
    let chosen = loaded.cell_size.expect("chosen");
    assert_eq!(chosen.coarsened_from_m, Some(cell_size::MIN_DEFAULT_CELL_M));
    assert!(loaded.grid.cell_count() as u64 <= DEFAULT_CELL_CAP);
    // The next finer size would not have fitted: 5000 m / r squared times 10 m / r.
    let finer = cell_size::series_ceil(chosen.resolution_m * 0.4);
    assert!(finer < chosen.resolution_m);
    let cells = (5000.0 / finer).powi(2) * (10.0 / finer).max(1.0);
    assert!(cells > DEFAULT_CELL_CAP as f64, "{finer}: {cells}");
    assert!(
        chosen.to_string().contains("coarsened from 0.05 m"),
        "{chosen}"
    );
    // Both the lattice and the far point are occupied.
    assert_eq!(loaded.grid.occupied_count(), 2);
}

/// A box scene without a resolution is voxelised at 1 m, and says so.
#[test]
#[expect(clippy::float_cmp, reason = "1 m is exact")]
fn a_box_scene_defaults_to_metre_cells() {
    let dir = std::env::temp_dir().join(format!("dastar-scene-default-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("two.scene");
    std::fs::write(&path, "bounds 0 0 0 20 10 8\n2 2 0 5 5 6\n").expect("write");
    let loaded = load_map_with_report(&path, &MapOptions::default()).expect("loads");
    let chosen = loaded.cell_size.expect("chosen");
    assert_eq!(chosen.basis, CellSizeBasis::Scene);
    assert_eq!(loaded.grid.resolution_m(), 1.0);
    assert_eq!(loaded.grid.dims(), [20, 10, 8]);
    assert_eq!(loaded.grid.occupied_count(), 3 * 3 * 6);
}
