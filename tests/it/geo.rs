//! `dastar compare` over a DEM with height rules, exporting the DA* route as a mission.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dastar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args(args)
        .output()
        .expect("dastar runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dastar-it-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn text(p: &Path) -> &str {
    p.to_str().expect("utf-8")
}

/// A 3″ SRTM tile at (0°, 0°)-(1°, 1°), 100 m everywhere.
fn flat_tile(dir: &Path) -> PathBuf {
    let path = dir.join("N00E000.hgt");
    let bytes: Vec<u8> = std::iter::repeat_n(100i16.to_be_bytes(), 1201 * 1201)
        .flatten()
        .collect();
    std::fs::write(&path, bytes).expect("write");
    path
}

#[test]
fn fly_over_a_dem_exports_a_waypoint_file_within_the_rules() {
    let dir = temp_dir("geo-fly");
    let dem = flat_tile(&dir);
    let map = dir.join("towers.txt");
    std::fs::write(
        &map,
        "bounds 0 0 0 30 20 40\n8 0 0 12 12 25\n18 8 0 22 20 25\n",
    )
    .expect("write");
    let route = dir.join("route.waypoints");
    // The origin sits 90 m AMSL on ground at 100 m: the ground is local z = 10.
    let out = dastar(&[
        "compare",
        "--map",
        text(&map),
        "--resolution",
        "1",
        "--start",
        "2.5,2.5,12.5",
        "--goal",
        "27.5,17.5,12.5",
        "--origin-lonlat",
        "0.5,0.5",
        "--origin-alt",
        "90",
        "--dem",
        text(&dem),
        "--max-agl",
        "20",
        "--export",
        text(&route),
        "--alt-frame",
        "terrain",
        "--out",
        text(&dir),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("items of 500"), "{err}");
    let wpl = std::fs::read_to_string(&route).expect("exported");
    let mut lines = wpl.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    for line in lines.skip(1) {
        let fields: Vec<&str> = line.split('\t').collect();
        assert_eq!(fields.len(), 12, "{line}");
        if fields[3] == "16" {
            // Terrain frame: the height above the 100 m ground, within the 20 m ceiling.
            assert_eq!(fields[2], "10");
            let agl: f64 = fields[10].parse().expect("altitude");
            assert!(agl > 0.0 && agl <= 20.0, "{line}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn geographic_options_without_an_origin_fail_in_one_line() {
    let dir = temp_dir("geo-no-origin");
    let out = dastar(&["compare", "--export", text(&dir.join("a.plan"))]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--origin-lonlat") && !err.contains("panicked"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
