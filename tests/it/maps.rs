//! `dastar plan|fly --map` on the example maps of every format in `examples/maps/` (the block
//! in OctoMap and every point-cloud format, the campus in every mesh and footprint format), and the
//! one-line errors of bad map files and options.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::{Command, Output};

fn dastar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args(args)
        .output()
        .expect("dastar runs")
}

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/maps")
}

/// Exit 1 with exactly one line on stderr, an `error:` line containing `needle`.
fn assert_one_line_failure(out: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: ") && err.contains(needle),
        "expected {needle:?} in {err:?}"
    );
}

/// `dastar compare --map examples/maps/NAME` with `extra` options: it succeeds, names the map and
/// the default DA* trajectory flight reaches its goal.
fn fly_on_example(name: &str, extra: &[&str], out_dir: &std::path::Path) {
    let path = examples().join(name);
    let path = path.to_str().expect("utf-8");
    let mut args = vec!["compare", "--map", path];
    args.extend(extra);
    args.extend(["--out", out_dir.to_str().expect("utf-8")]);
    let out = dastar(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains(&format!("Flights on map {path}")), "{text}");
    assert!(
        text.contains("DA* (trajectory, time-optimal) | reached"),
        "{name}: {text}"
    );
}

#[test]
fn fly_on_the_example_map_of_every_format() {
    let out_dir = std::env::temp_dir().join(format!("dastar-maps-{}", std::process::id()));
    let block = ["--start", "1.5,1.5,2.5", "--goal", "18.5,14.5,2.5"];
    // The OctoMap has its own cell size; the point clouds fly at 1 m here (their spacing gives
    // 0.5 m by default).
    fly_on_example("block.bt", &block, &out_dir);
    for name in ["block.ply", "block.pcd", "block.las", "block.laz"] {
        fly_on_example(
            name,
            &[&block[..], &["--resolution", "1"]].concat(),
            &out_dir,
        );
    }
    // The campus in every mesh and footprint format.
    let campus = [
        "--resolution",
        "0.5",
        "--start",
        "2,2,3",
        "--goal",
        "58,38,3",
    ];
    for name in [
        "campus.obj",
        "campus.stl",
        "campus.glb",
        "campus_mesh.ply",
        "campus.geojson",
    ] {
        fly_on_example(name, &campus, &out_dir);
    }
    let lonlat = [&campus[..], &["--origin-lonlat", "8.5417,47.3769"]].concat();
    fly_on_example("campus_lonlat.geojson", &lonlat, &out_dir);
    std::fs::remove_dir_all(&out_dir).ok();
}

#[test]
fn plan_on_an_octomap_reports_its_grid() {
    let path = examples().join("block.bt");
    let out = dastar(&[
        "plan",
        "--map",
        path.to_str().expect("utf-8"),
        "--start",
        "1.5,1.5,2.5",
        "--goal",
        "18.5,14.5,2.5",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["dims"], serde_json::json!([40, 32, 16]));
    assert_eq!(v["resolution_m"], serde_json::json!(0.5));
}

/// `dastar plan --map FILE --json` with `extra` flags: its stderr and the JSON grid report.
fn plan_json(name: &str, extra: &[&str]) -> (String, serde_json::Value) {
    let path = examples().join(name);
    let mut args = vec!["plan", "--map", path.to_str().expect("utf-8"), "--json"];
    args.extend(extra);
    let out = dastar(&args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{name}: {err}");
    (err, serde_json::from_slice(&out.stdout).expect("JSON"))
}

/// Without `--resolution`, a map without a cell size of its own gets one from the data and one
/// stderr line saying which and why; `--resolution` with that size gives the same grid.
#[test]
fn maps_without_a_resolution_say_the_cell_size_they_chose() {
    let ends = ["--start", "1.5,1.5,2.5", "--goal", "18.5,14.5,2.5"];
    let campus = ["--start", "2,2,3", "--goal", "58,38,3"];
    let cases = [
        ("block.ply", &ends, "from the point spacing"),
        ("block.pcd", &ends, "from the point spacing"),
        ("block.las", &ends, "from the mean point spacing"),
        ("campus.obj", &campus, "from the mesh's longest side"),
        ("campus.geojson", &campus, "the default for this format"),
    ];
    for (name, ends, basis) in cases {
        let (err, v) = plan_json(name, &ends[..]);
        let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("map: ")).collect();
        assert_eq!(lines.len(), 1, "{name}: {err}");
        let line = lines[0];
        assert!(
            line.ends_with("; --resolution to change") && line.contains(basis),
            "{name}: {line}"
        );
        let size: f64 = line
            .strip_prefix("map: cell size ")
            .and_then(|rest| rest.split(' ').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{name}: no size in {line}"));
        assert_eq!(v["resolution_m"].as_f64(), Some(size), "{name}");
        let given = size.to_string();
        let (again_err, again) = plan_json(name, &[&ends[..], &["--resolution", &given]].concat());
        assert_eq!(again["dims"], v["dims"], "{name}");
        assert!(!again_err.contains("map: "), "{name}: {again_err}");
    }
    // A file with its own cell size prints no such line.
    let (err, _) = plan_json("block.bt", &ends);
    assert!(!err.contains("map: "), "{err}");
}

/// Footprints in lon/lat fly without `--origin-lonlat`: one note names the origin chosen (the
/// data's centre) and the flag that gives the same grid.
#[test]
fn lonlat_footprints_say_the_origin_they_chose() {
    // Local metres about the campus's centre.
    let campus = [
        "--start",
        "-28,-18,3",
        "--goal",
        "28,18,3",
        "--resolution",
        "0.5",
    ];
    let (err, v) = plan_json("campus_lonlat.geojson", &campus);
    let notes: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("--origin-lonlat"))
        .collect();
    assert_eq!(notes.len(), 1, "{err}");
    let rest = notes[0].split("--origin-lonlat ").nth(1).expect("the flag");
    let flag = rest.split_whitespace().next().expect("LON,LAT");
    let given = [&campus[..], &["--origin-lonlat", flag]].concat();
    let (again_err, again) = plan_json("campus_lonlat.geojson", &given);
    assert_eq!(again["dims"], v["dims"]);
    assert!(!again_err.contains("--origin-lonlat"), "{again_err}");
}

#[test]
fn bad_maps_and_map_options_are_one_line_errors() {
    let dir = std::env::temp_dir().join(format!("dastar-badmaps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let ends = ["--start", "1.5,1.5,2.5", "--goal", "18.5,14.5,2.5"];
    let run = |map: &str, extra: &[&str]| {
        let mut args = vec!["plan", "--map", map];
        args.extend_from_slice(&ends);
        args.extend_from_slice(extra);
        dastar(&args)
    };
    let ply = examples().join("block.ply");
    let ply = ply.to_str().expect("utf-8");
    assert_one_line_failure(
        &run(ply, &["--resolution", "1", "--min-points", "0"]),
        "min_points",
    );
    let bt = std::fs::read(examples().join("block.bt")).expect("example");
    let truncated = dir.join("truncated.bt");
    std::fs::write(&truncated, &bt[..bt.len() - 1]).expect("write");
    assert_one_line_failure(&run(truncated.to_str().expect("utf-8"), &[]), "truncated");
    assert_one_line_failure(
        &run(
            examples().join("block.bt").to_str().expect("utf-8"),
            &["--resolution", "2"],
        ),
        "own resolution",
    );
    let geo = dir.join("city.geojson");
    std::fs::write(&geo, "{}").expect("write");
    assert_one_line_failure(
        &run(
            geo.to_str().expect("utf-8"),
            &["--resolution", "1", "--origin-lonlat", "200,10"],
        ),
        "origin_lonlat",
    );
    assert_one_line_failure(&run("map.xyz", &[]), "unknown map format");
    std::fs::remove_dir_all(&dir).ok();
}

/// An ASCII PLY cloud: a 10 m × 10 m floor of points at z = 5.2 m, one per 0.5 m.
fn floor_cloud(dir: &std::path::Path) -> String {
    let mut points = String::new();
    for n in 0..400 {
        let (x, y) = (
            0.25 + 0.5 * f64::from(n / 20),
            0.25 + 0.5 * f64::from(n % 20),
        );
        writeln!(points, "{x} {y} 5.2").expect("a String takes any text");
    }
    let text = format!(
        "ply\nformat ascii 1.0\nelement vertex 400\nproperty float x\nproperty float y\nproperty float z\nend_header\n{points}"
    );
    let path = dir.join("floor.ply");
    std::fs::write(&path, text).expect("write");
    path.to_str().expect("utf-8").to_owned()
}

#[test]
fn ground_headroom_and_bounds_flags() {
    let dir = std::env::temp_dir().join(format!("dastar-ground-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let cloud = floor_cloud(&dir);
    let plan = |extra: &[&str]| {
        let mut args = vec!["plan", "--map", &cloud, "--resolution", "1", "--json"];
        args.extend_from_slice(extra);
        dastar(&args)
    };
    let above = ["--start", "1.5,1.5,7.5", "--goal", "8.5,8.5,7.5"];
    // Headroom above the floor; the floor filled down to the grid's bottom.
    let lowest = [&above[..], &["--ground", "lowest", "--headroom", "4"]].concat();
    let out = plan(&lowest);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["dims"], serde_json::json!([10, 10, 5]));
    // A start under the floor is refused, naming the ground; without a filled ground the same
    // start is outside the cloud's bounds, whose bottom is the floor.
    let under = [
        "--start",
        "1.5,1.5,5.5",
        "--goal",
        "8.5,8.5,7.5",
        "--ground",
        "z=6.5",
        "--bounds",
        "0,0,0,10,10,10",
    ];
    assert_one_line_failure(&plan(&under), "inside the filled ground");
    let out = plan(&[&above[..], &["--bounds", "0,0,0,10,10,10"]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["dims"], serde_json::json!([10, 10, 10]));
    // Malformed values are clap's usage errors.
    for (flag, value, needle) in [
        ("--bounds", "0,0,0,10,10", "six numbers"),
        ("--ground", "deep", "z=VALUE"),
    ] {
        let out = plan(&[&above[..], &[flag, value]].concat());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.starts_with("error: ") && err.contains(needle), "{err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn footprint_flags_skip_or_refuse_unusable_buildings() {
    let dir = std::env::temp_dir().join(format!("dastar-osm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let square = |x: f64| {
        format!(
            r#"{{"type":"Polygon","coordinates":[[[{x},4],[{},4],[{},8],[{x},8],[{x},4]]]}}"#,
            x + 4.0,
            x + 4.0
        )
    };
    let text = format!(
        r#"{{"type":"FeatureCollection","features":[
            {{"type":"Feature","geometry":{},"properties":{{"@id":"way/1","building":"yes"}}}},
            {{"type":"Feature","geometry":{},"properties":{{"@id":"way/2","building:levels":0}}}},
            {{"type":"Feature","geometry":{},"properties":{{"@id":"way/3","roof":"9"}}}},
            {{"type":"Feature","geometry":{},"properties":{{"@id":"way/4","building:levels":2}}}}]}}"#,
        square(0.0),
        square(10.0),
        square(20.0),
        square(30.0)
    );
    let path = dir.join("osm.geojson");
    std::fs::write(&path, text).expect("write");
    let path = path.to_str().expect("utf-8");
    let plan = |extra: &[&str]| {
        let mut args = vec![
            "plan",
            "--map",
            path,
            "--resolution",
            "1",
            "--start",
            "6.5,5.5,0.5",
            "--goal",
            "16.5,5.5,0.5",
            "--json",
        ];
        args.extend_from_slice(extra);
        dastar(&args)
    };
    let out = plan(&[
        "--default-height",
        "5",
        "--height-key",
        "roof",
        "--levels-height",
        "2.5",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    // One line for the levels-0 building, naming it; the others have a height.
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("warning: ") && err.contains("way/2"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    // way/3 is the tallest: 9 m from the `roof` key.
    assert_eq!(v["dims"], serde_json::json!([34, 4, 9]));
    // Without a default height way/1 is skipped too: the bounds come from the caller.
    let out = plan(&["--height-key", "roof", "--bounds", "0,4,0,34,8,9"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(err.lines().count(), 2, "{err}");
    assert!(
        err.contains("way/1") && err.contains("without a height"),
        "{err}"
    );
    assert_one_line_failure(
        &plan(&["--default-height", "5", "--strict"]),
        "building:levels must be a positive",
    );
    std::fs::remove_dir_all(&dir).ok();
}
