//! `dastar compare` and `dastar plan` over a DEM, height rules and zones, exporting the DA* route
//! as a mission.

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

/// The towers map of these tests, written to `dir`.
fn towers_map(dir: &Path) -> PathBuf {
    let map = dir.join("towers.txt");
    std::fs::write(
        &map,
        "bounds 0 0 0 30 20 40\n8 0 0 12 12 25\n18 8 0 22 20 25\n",
    )
    .expect("write");
    map
}

/// `dastar plan` on the towers map from (2.5, 2.5, 12.5) to (27.5, 17.5, 12.5) m with the origin
/// at (0.5°, 0.5°), then `extra`.
fn plan_on_towers(map: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "plan",
        "--map",
        text(map),
        "--resolution",
        "1",
        "--start",
        "2.5,2.5,12.5",
        "--goal",
        "27.5,17.5,12.5",
        "--origin-lonlat",
        "0.5,0.5",
    ];
    args.extend_from_slice(extra);
    dastar(&args)
}

/// Local metres of a `[lat, lon]` near (0.5°, 0.5°), as [`zones_file`] places its circles.
fn local_xy(lat: f64, lon: f64) -> [f64; 2] {
    [(lon - 0.5) * 111_301.0, (lat - 0.5) * 110_574.0]
}

#[test]
fn plan_over_a_dem_and_zones_exports_a_qgroundcontrol_plan() {
    let dir = temp_dir("geo-plan");
    let (map, dem, zones) = (towers_map(&dir), flat_tile(&dir), zones_file(&dir));
    let route = dir.join("route.plan");
    // The origin sits 90 m AMSL on ground at 100 m: the ground is local z = 10.
    let out = plan_on_towers(
        &map,
        &[
            "--origin-alt",
            "90",
            "--dem",
            text(&dem),
            "--max-agl",
            "20",
            "--zones",
            text(&zones),
            "--authorised",
            "AUTH-1",
            "--export",
            text(&route),
            "--alt-frame",
            "amsl",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("1 blocking the map (NO-FLY)"), "{err}");
    assert!(err.contains("items of 500"), "{err}");
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&route).expect("exported")).expect("JSON");
    assert_eq!(plan["fileType"], "Plan");
    assert_eq!(plan["mission"]["version"], 2);
    let items = plan["mission"]["items"].as_array().expect("items");
    let commands: Vec<u64> = items
        .iter()
        .map(|i| i["command"].as_u64().expect("command"))
        .collect();
    // MAV_CMD_NAV_TAKEOFF first, MAV_CMD_NAV_LOITER_UNLIM last, waypoints between.
    assert_eq!(commands.first(), Some(&22), "{commands:?}");
    assert_eq!(commands.last(), Some(&17), "{commands:?}");
    let waypoints: Vec<[f64; 3]> = items
        .iter()
        .filter(|i| i["command"] == 16)
        .map(|i| {
            assert_eq!(i["frame"], 0, "AMSL items are in MAV_FRAME_GLOBAL");
            let p = |n: usize| i["params"][n].as_f64().expect("param");
            [p(4), p(5), p(6)]
        })
        .collect();
    assert!(waypoints.len() >= 2, "{waypoints:?}");
    for &[lat, lon, alt] in &waypoints {
        // Above the 100 m ground and within the 20 m ceiling; clear of the prohibited circle
        // of 3 m around (15, 5) m by the 0.5 m UAV radius (less the degree scale's error).
        assert!(alt > 100.0 && alt <= 120.0, "{alt}");
        let [x, y] = local_xy(lat, lon);
        assert!(
            (x - 15.0).hypot(y - 5.0) > 3.4,
            "waypoint ({x}, {y}) in the zone"
        );
    }
    let last = waypoints[waypoints.len() - 1];
    let [x, y] = local_xy(last[0], last[1]);
    assert!((x - 27.5).hypot(y - 17.5) < 0.1, "ends at ({x}, {y})");
    assert_eq!(
        plan["geoFence"]["circles"].as_array().map(Vec::len),
        Some(1)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plan_refuses_bad_geographic_values_in_one_line() {
    let dir = temp_dir("geo-plan-bad");
    let (map, dem) = (towers_map(&dir), flat_tile(&dir));
    let (missing, csv) = (dir.join("missing.hgt"), dir.join("route.csv"));
    let cases: [&[&str]; 5] = [
        &["--export", text(&csv)],
        &["--dem", text(&missing)],
        &["--window", "2026-06-01T12:00:00Z,2026-06-01T11:00:00Z"],
        &["--window", "2026-06-01T12:00:00Z"],
        &["--dem", text(&dem), "--origin-alt", "90", "--max-agl", "1"],
    ];
    for extra in cases {
        let out = plan_on_towers(&map, extra);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{extra:?}: {err}");
        let errors = err.lines().filter(|l| l.starts_with("error:")).count();
        assert_eq!(errors, 1, "{extra:?}: {err}");
        assert!(!err.contains("panicked"), "{extra:?}: {err}");
    }
    // Without --map there is no grid to build a DEM into.
    let out = dastar(&["plan", "--origin-lonlat", "0.5,0.5", "--dem", text(&dem)]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("--map"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// An ED-269 file with one prohibited circle of 3 m around the towers map's goal, active only
/// on 2026-06-01 from 10:00 to 11:00 UTC.
fn timed_zone_file(dir: &Path) -> PathBuf {
    let path = dir.join("timed.json");
    let body = format!(
        r#"{{"features": [{{"identifier": "TIMED", "restriction": "PROHIBITED",
          "applicability": {{"startDateTime": "2026-06-01T10:00:00Z", "endDateTime": "2026-06-01T11:00:00Z"}},
          "geometry": [{{"uomDimensions": "M", "lowerLimit": 0, "lowerVerticalReference": "AMSL",
            "upperLimit": 1000, "upperVerticalReference": "AMSL",
            "horizontalProjection": {{"type": "Circle", "center": [{}, {}], "radius": 3}}}}]}}]}}"#,
        0.5 + 27.5 / 111_301.0,
        0.5 + 17.5 / 110_574.0
    );
    std::fs::write(&path, body).expect("write");
    path
}

#[test]
fn a_zone_blocks_only_when_its_applicability_meets_the_window() {
    let dir = temp_dir("geo-window");
    let (map, zones) = (towers_map(&dir), timed_zone_file(&dir));
    let run = |window: Option<&str>| {
        let mut extra = vec!["--zones", text(&zones)];
        if let Some(w) = window {
            extra.extend(["--window", w]);
        }
        let out = plan_on_towers(&map, &extra);
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    // The goal lies in the zone: it blocks without a window and in windows that meet its hour.
    for window in [
        None,
        Some("2026-06-01T10:30:00Z,2026-06-01T12:00:00Z"),
        Some("2026-06-01T12:30:00+02:00,2026-06-01T12:40:00+02:00"),
        // 2026-06-01T10:59:00Z and 11:30:00Z in seconds since the epoch.
        Some("1780311540,1780313400"),
    ] {
        let (ok, err) = run(window);
        assert!(!ok, "{window:?}: {err}");
        assert!(
            err.contains("1 blocking the map (TIMED)"),
            "{window:?}: {err}"
        );
    }
    for window in [
        "2026-06-01T11:00:01Z,2026-06-01T12:00:00Z",
        "2026-06-01T08:00:00Z,2026-06-01T09:59:59Z",
        "1780313400,1780317000",
    ] {
        let (ok, err) = run(Some(window));
        assert!(ok, "{window}: {err}");
        assert!(
            err.contains("0 blocking the map (), 1 not blocking"),
            "{window}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `dastar plan` over the example's footprints, DEM and zones, exporting a `.plan` to `route`,
/// the origin given by `origin` (none: the footprints' centre): the command's stderr.
fn plan_example_footprints(route: &Path, origin: &[&str]) -> String {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/geo");
    let [map, dem, zones] =
        ["buildings.geojson", "dem.tif", "zones.json"].map(|name| examples.join(name));
    let mut args = vec![
        "plan",
        "--map",
        text(&map),
        "--origin-alt",
        "400",
        "--resolution",
        "2",
        "--bounds",
        "-140,-90,0,140,90,100",
        "--start",
        "-125,-75,20",
        "--goal",
        "125,75,40",
        "--dem",
        text(&dem),
        "--max-agl",
        "120",
        "--min-agl",
        "10",
        "--zones",
        text(&zones),
        "--export",
        text(route),
    ];
    args.extend_from_slice(origin);
    let out = dastar(&args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    err
}

/// Footprints in lon/lat bring their own origin: without --origin-lonlat the DEM, the zones and
/// the export use the footprints' centre, and the flag the note prints gives the same mission.
#[test]
fn lonlat_footprints_give_the_geographic_frame_without_an_origin() {
    let dir = temp_dir("geo-map-origin");
    let (chosen, given) = (dir.join("chosen.plan"), dir.join("given.plan"));
    let err = plan_example_footprints(&chosen, &[]);
    assert!(
        err.contains("2 blocking the map (EX-HELIPAD, EX-AUTH)"),
        "{err}"
    );
    let flag = err
        .split("--origin-lonlat ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .expect("the note names the origin");
    let again = plan_example_footprints(&given, &["--origin-lonlat", flag]);
    assert!(!again.contains("local origin at their centre"), "{again}");
    let read = |p: &Path| std::fs::read_to_string(p).expect("exported");
    assert_eq!(read(&chosen), read(&given));
    // The export is placed at that centre: home is the start, about (-125, -75) m from it.
    let plan: serde_json::Value = serde_json::from_str(&read(&chosen)).expect("JSON");
    let home = &plan["mission"]["plannedHomePosition"];
    let (lat, lon) = (
        home[0].as_f64().expect("lat"),
        home[1].as_f64().expect("lon"),
    );
    let (lon0, lat0) = flag.split_once(',').expect("LON,LAT");
    let (lon0, lat0): (f64, f64) = (lon0.parse().expect("lon"), lat0.parse().expect("lat"));
    let dx = (lon - lon0) * 111_320.0 * lat0.to_radians().cos();
    let dy = (lat - lat0) * 111_132.0;
    assert!(
        (dx + 125.0).abs() < 2.0 && (dy + 75.0).abs() < 2.0,
        "home at ({dx}, {dy}) m"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A map in metres has no geographic origin: the zones still need --origin-lonlat.
#[test]
fn a_map_in_metres_without_an_origin_refuses_zones_in_one_line() {
    let dir = temp_dir("geo-metres-no-origin");
    let (map, zones) = (towers_map(&dir), zones_file(&dir));
    let out = dastar(&[
        "plan",
        "--map",
        text(&map),
        "--resolution",
        "1",
        "--start",
        "2.5,2.5,12.5",
        "--goal",
        "27.5,17.5,12.5",
        "--zones",
        text(&zones),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--origin-lonlat") && err.lines().count() == 1 && !err.contains("panicked"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A 60 × 20 × 10 m map with no obstacles at (0.5°, 0.5°), and a zones file with one
/// CONDITIONAL circle of 6 m around (30, 10) m, 0–1000 m AMSL, across the straight line from
/// (2.5, 10.5) to (57.5, 10.5) m.
fn conditional_map(dir: &Path) -> (PathBuf, PathBuf) {
    let map = dir.join("open.txt");
    std::fs::write(&map, "bounds 0 0 0 60 20 10\n").expect("write");
    let zones = dir.join("conditional.json");
    let [lon, lat] = [0.5 + 30.0 / 111_301.0, 0.5 + 10.0 / 110_574.0];
    std::fs::write(
        &zones,
        format!(
            r#"{{"features": [{{"identifier": "PARK", "restriction": "CONDITIONAL", "geometry": [{{"uomDimensions": "M",
              "lowerLimit": 0, "lowerVerticalReference": "AMSL", "upperLimit": 1000, "upperVerticalReference": "AMSL",
              "horizontalProjection": {{"type": "Circle", "center": [{lon}, {lat}], "radius": 6}}}}]}}]}}"#
        ),
    )
    .expect("write");
    (map, zones)
}

/// `command` across [`conditional_map`]'s `map` and `zones` from `start` to (57.5, 10.5, 5.5) m.
fn conditional_args<'a>(
    command: &'a str,
    map: &'a Path,
    zones: &'a Path,
    start: &'a str,
) -> Vec<&'a str> {
    vec![
        command,
        "--map",
        text(map),
        "--resolution",
        "1",
        "--start",
        start,
        "--goal",
        "57.5,10.5,5.5",
        "--origin-lonlat",
        "0.5,0.5",
        "--zones",
        text(zones),
    ]
}

/// `dastar plan --json` across [`conditional_map`] from `start`, then `extra`: stderr and JSON.
fn plan_conditional(dir: &Path, start: &str, extra: &[&str]) -> (String, serde_json::Value) {
    let (map, zones) = conditional_map(dir);
    let mut args = conditional_args("plan", &map, &zones, start);
    args.push("--json");
    args.extend_from_slice(extra);
    let out = dastar(&args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    (err, serde_json::from_slice(&out.stdout).expect("JSON"))
}

/// The closest a planned path's nodes come to the circle's centre (30, 10) m, horizontally.
fn closest_to_centre(v: &serde_json::Value) -> f64 {
    v["path"]
        .as_array()
        .expect("path")
        .iter()
        .map(|row| {
            let p = |a: usize| row[a].as_f64().expect("coordinate");
            (p(0) - 30.0).hypot(p(1) - 10.0)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A conditional zone is a cost: a heavy weight goes around it, a light one crosses it and pays
/// for the metres inside, and a start inside it still plans.
#[test]
fn conditional_zones_cost_without_blocking() {
    let dir = temp_dir("geo-conditional");
    let start = "2.5,10.5,5.5";
    let (err, around) = plan_conditional(&dir, start, &["--conditional-weight", "20"]);
    assert!(err.contains("1 conditional zones (PARK)"), "{err}");
    assert!(err.contains("0 blocking the map"), "{err}");
    assert_eq!(around["algorithm"], "AStar", "a penalty runs A*");
    // Clear of the circle and the 0.5 m UAV radius.
    assert!(
        closest_to_centre(&around) > 6.5,
        "{}",
        closest_to_centre(&around)
    );
    let cost = |v: &serde_json::Value, k: &str| v[k].as_f64().expect(k);
    assert!(cost(&around, "conditional_penalty") < 1e-9);

    let (_, straight) = plan_conditional(&dir, start, &["--conditional-weight", "0"]);
    assert!(closest_to_centre(&straight) < 1.0);
    assert!(straight["conditional_penalty"].is_null());
    assert!((cost(&straight, "cost") - 55.0).abs() < 1e-9);
    assert!(cost(&around, "length_m") > 55.0);

    // Cheap enough to cross: the cost is the length plus the penalty on the metres inside
    // (the circle and the UAV radius, some 13-15 m).
    let (_, light) = plan_conditional(&dir, start, &["--conditional-weight", "0.05"]);
    assert!(closest_to_centre(&light) < 1.0);
    let penalty = cost(&light, "conditional_penalty");
    assert!((0.05 * 12.0..=0.05 * 16.0).contains(&penalty), "{penalty}");
    assert!((cost(&light, "cost") - cost(&light, "length_m") - penalty).abs() < 1e-9);

    // The zone never blocks: a start at its centre plans.
    let (_, inside) = plan_conditional(&dir, "30.5,10.5,5.5", &["--conditional-weight", "20"]);
    assert!(cost(&inside, "conditional_penalty") > 0.0);
    assert!(
        plan_conditional_fails(&dir, &["--conditional-weight", "-1"])
            .contains("--conditional-weight")
    );
    assert!(
        plan_conditional_fails(&dir, &["--conditional-weight", "1", "--algorithm", "jps"])
            .contains("jump point search")
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `dastar compare` costs a conditional zone in every row's search: a heavy weight takes all
/// three searches around it, paying nothing, and a light one takes them across it, paying for
/// the metres inside.
#[test]
fn compare_costs_conditional_zones_in_every_search() {
    let dir = temp_dir("geo-compare-conditional");
    let (map, zones) = conditional_map(&dir);
    let paid = |weight: &str| -> Vec<f64> {
        let mut args = conditional_args("compare", &map, &zones, "2.5,10.5,5.5");
        args.extend_from_slice(&["--conditional-weight", weight, "--out", text(&dir)]);
        let out = dastar(&args);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{err}");
        let line = err
            .lines()
            .find(|l| l.contains("paid for flying inside conditional zones"))
            .unwrap_or_else(|| panic!("no note of the penalty paid: {err}"));
        let (_, rows) = line.split_once("zones: ").expect("rows");
        let labels = ["A*", "A* + smoothing", "DA*"];
        let rows: Vec<_> = rows
            .split(", ")
            .map(|r| r.rsplit_once(' ').expect(r))
            .collect();
        assert_eq!(
            rows.iter().map(|r| r.0).collect::<Vec<_>>(),
            labels,
            "{line}"
        );
        rows.iter()
            .map(|(_, v)| v.parse().unwrap_or_else(|_| panic!("{v} in {line}")))
            .collect()
    };
    assert_eq!(paid("20"), [0.0; 3], "a heavy weight goes around");
    for p in paid("0.05") {
        // The circle and the UAV radius, some 13-15 m, at 0.05 a metre.
        assert!((0.05 * 12.0..=0.05 * 16.0).contains(&p), "{p}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The one-line error of a failing [`plan_conditional`].
fn plan_conditional_fails(dir: &Path, extra: &[&str]) -> String {
    let (map, zones) = conditional_map(dir);
    let mut args = conditional_args("plan", &map, &zones, "2.5,10.5,5.5");
    args.extend_from_slice(extra);
    let out = dastar(&args);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(err.lines().count(), 1, "{err}");
    err
}
