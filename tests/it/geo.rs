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

/// `dastar compare` over the towers map and a flat 100 m DEM, the origin given by `origin`,
/// exporting the DA* route as a waypoint file: its text, or the command's stderr on failure.
fn export_over_a_dem(name: &str, origin: &[&str]) -> Result<String, String> {
    let dir = temp_dir(name);
    let dem = flat_tile(&dir);
    let map = dir.join("towers.txt");
    std::fs::write(
        &map,
        "bounds 0 0 0 30 20 40\n8 0 0 12 12 25\n18 8 0 22 20 25\n",
    )
    .expect("write");
    let route = dir.join("route.waypoints");
    let mut args = vec![
        "compare",
        "--map",
        text(&map),
        "--resolution",
        "1",
        "--start",
        "2.5,2.5,12.5",
        "--goal",
        "27.5,17.5,12.5",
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
    ];
    args.extend_from_slice(origin);
    let out = dastar(&args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    let result = if out.status.success() {
        assert!(err.contains("items of 500"), "{err}");
        Ok(std::fs::read_to_string(&route).expect("exported"))
    } else {
        Err(err)
    };
    std::fs::remove_dir_all(&dir).ok();
    result
}

#[test]
fn fly_over_a_dem_exports_a_waypoint_file_within_the_rules() {
    // The origin sits 90 m AMSL on ground at 100 m: the ground is local z = 10.
    let wpl = export_over_a_dem(
        "geo-fly",
        &["--origin-lonlat", "0.5,0.5", "--origin-alt", "90"],
    )
    .expect("the export succeeds");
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
    // The altitude may come with the longitude and latitude instead.
    let same = export_over_a_dem("geo-fly-alt", &["--origin-lonlat", "0.5,0.5,90"]);
    assert_eq!(same.as_deref(), Ok(wpl.as_str()));
    let twice = export_over_a_dem(
        "geo-fly-twice",
        &["--origin-lonlat", "0.5,0.5,90", "--origin-alt", "90"],
    )
    .expect_err("the altitude given twice is refused");
    assert!(
        twice.contains("given twice") && twice.lines().count() == 1,
        "{twice}"
    );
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

/// An ED-269 file over the towers map at (0.5°, 0.5°): a prohibited circle around (15, 5) m and
/// a circle needing authorisation `AUTH-1` around the goal (27.5, 17.5) m, both 0–1000 m AMSL.
fn zones_file(dir: &Path) -> PathBuf {
    // Metres to degrees near (0.5°, 0.5°), to well under a decimetre over 30 m.
    let lonlat = |x: f64, y: f64| [0.5 + x / 111_301.0, 0.5 + y / 110_574.0];
    let circle = |id: &str, restriction: &str, c: [f64; 2], r: f64| {
        format!(
            r#"{{"identifier": "{id}", "restriction": "{restriction}", "geometry": [{{"uomDimensions": "M",
              "lowerLimit": 0, "lowerVerticalReference": "AMSL", "upperLimit": 1000, "upperVerticalReference": "AMSL",
              "horizontalProjection": {{"type": "Circle", "center": [{}, {}], "radius": {r}}}}}]}}"#,
            c[0], c[1]
        )
    };
    let path = dir.join("zones.json");
    let body = format!(
        r#"{{"features": [{}, {}]}}"#,
        circle("NO-FLY", "PROHIBITED", lonlat(15.0, 5.0), 3.0),
        circle("AUTH-1", "REQ_AUTHORISATION", lonlat(27.5, 17.5), 2.0)
    );
    std::fs::write(&path, body).expect("write");
    path
}

#[test]
fn fly_keeps_out_of_zones_unless_authorised() {
    let dir = temp_dir("geo-zones");
    let map = dir.join("towers.txt");
    std::fs::write(
        &map,
        "bounds 0 0 0 30 20 40\n8 0 0 12 12 25\n18 8 0 22 20 25\n",
    )
    .expect("write");
    let zones = zones_file(&dir);
    let run = |extra: &[&str]| {
        let mut args = vec![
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
            "--zones",
            text(&zones),
            "--out",
            text(&dir),
        ];
        args.extend_from_slice(extra);
        dastar(&args)
    };
    // Without the authorisation the goal lies in a blocked zone: one line, no panic.
    let out = run(&[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("2 blocking the map (NO-FLY, AUTH-1)"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let plan = dir.join("route.plan");
    let out = run(&["--authorised", "AUTH-1,OTHER", "--export", text(&plan)]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("1 blocking the map (NO-FLY), 1 not blocking"),
        "{err}"
    );
    // The blocking zone is the plan's one exclusion geofence, centre as [lat, lon].
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).expect("exported")).expect("JSON");
    let fence = &plan["geoFence"];
    assert_eq!(fence["polygons"].as_array().map(Vec::len), Some(0));
    let circles = fence["circles"].as_array().expect("circles");
    assert_eq!(circles.len(), 1, "{fence}");
    assert_eq!(circles[0]["inclusion"], false);
    assert_eq!(circles[0]["circle"]["radius"], 3.0);
    let centre = &circles[0]["circle"]["center"];
    let lat = centre[0].as_f64().expect("lat");
    let lon = centre[1].as_f64().expect("lon");
    assert!((lat - (0.5 + 5.0 / 110_574.0)).abs() < 1e-9, "{centre}");
    assert!((lon - (0.5 + 15.0 / 111_301.0)).abs() < 1e-9, "{centre}");
    std::fs::remove_dir_all(&dir).ok();
}
