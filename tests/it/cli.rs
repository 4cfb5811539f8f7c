//! The `dastar` program as a user runs it.

use std::process::{Command, Output};

use serde_json::Value;

fn dastar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args(args)
        .output()
        .expect("dastar runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A user mistake prints one `error:` line, exits non-zero and never panics.
fn assert_clean_failure(out: &Output, needle: &str) {
    assert!(!out.status.success());
    let err = stderr(out);
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    assert!(err.contains(needle), "expected {needle:?} in {err:?}");
}

#[test]
fn plan_json_on_the_default_scene_has_the_documented_fields() {
    let out = dastar(&["plan", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let path = v["path"].as_array().expect("path rows");
    assert!(path.len() > 2);
    assert!(
        path.iter()
            .all(|row| row.as_array().is_some_and(|r| r.len() == 4))
    );
    assert_eq!(v["cells"].as_array().map(Vec::len), Some(path.len()));
    let d_obs = path.iter().map(|r| r[3].as_f64().expect("number"));
    assert!(d_obs.clone().all(|d| (0.0..=1.0).contains(&d)));
    assert!(
        v["cost"].as_f64().is_some_and(|c| c > 50.0),
        "start and goal are ~75 m apart"
    );
    assert!(v["length_m"].as_f64().is_some());
    assert!(v["expanded"].as_u64().is_some_and(|e| e > 0));
    assert!(v["elapsed_us"].as_u64().is_some());
}

#[test]
fn plan_summary_is_readable_and_flags_change_the_search() {
    let out = dastar(&[
        "plan",
        "--obstacles",
        "5",
        "--seed",
        "3",
        "--heuristic",
        "octile",
        "--connectivity",
        "6",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("5 buildings, seed 3"), "{text}");
    assert!(text.contains("Octile heuristic, 6-connected"), "{text}");
    assert!(text.contains("expanded"), "{text}");
}

#[test]
fn plan_on_a_map_file_needs_start_and_goal() {
    let map = data_dir_or_skip!().join("Simple.3dmap");
    let map = map.to_str().expect("utf-8 path");
    assert_clean_failure(
        &dastar(&["plan", "--map", map]),
        "--start and --goal are required",
    );
    let out = dastar(&[
        "plan",
        "--map",
        map,
        "--start",
        "10.5,10.5,10.5",
        "--goal",
        "90.5,100.5,80.5",
        "--json",
        "--heuristic",
        "octile",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["dims"], serde_json::json!([105, 132, 105]));
}

#[test]
fn plan_errors_are_one_clear_line() {
    assert_clean_failure(
        &dastar(&[
            "plan",
            "--map",
            "/nonexistent/x.3dmap",
            "--start",
            "1,1,1",
            "--goal",
            "2,2,2",
        ]),
        "error: cannot access /nonexistent/x.3dmap",
    );
    assert_clean_failure(
        &dastar(&["plan", "--start", "1,2"]),
        "expected three comma-separated numbers",
    );
    assert_clean_failure(&dastar(&["plan", "--goal", "500,1,1"]), "inside the map");
    assert_clean_failure(
        &dastar(&["plan", "--connectivity", "8"]),
        "must be 6, 18 or 26",
    );
    assert_clean_failure(&dastar(&["plan", "--w-obs", "-1"]), "w_obs");
    assert_clean_failure(&dastar(&["plan", "--uav-radius", "nan"]), "radius");
    // The paper's density heuristic is not a uniform-cost search: jump point search refuses it.
    assert_clean_failure(
        &dastar(&["plan", "--algorithm", "jps"]),
        "jump point search needs uniform step costs",
    );
}

#[test]
fn plan_reports_the_algorithm_it_ran() {
    for (flag, expected) in [("auto", "Jps"), ("astar", "AStar"), ("jps", "Jps")] {
        let out = dastar(&[
            "plan",
            "--heuristic",
            "octile",
            "--algorithm",
            flag,
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["algorithm"], expected, "--algorithm {flag}");
    }
}

#[test]
fn scen_json_prints_one_object_per_scenario_and_nothing_else() {
    let dir = data_dir_or_skip!();
    let (map, scen) = (dir.join("Simple.3dmap"), dir.join("Simple.3dmap.3dscen"));
    let out = dastar(&[
        "scen",
        map.to_str().expect("utf-8"),
        scen.to_str().expect("utf-8"),
        "--limit",
        "25",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let lines: Vec<&str> = std::str::from_utf8(&out.stdout)
        .expect("utf-8")
        .lines()
        .collect();
    assert_eq!(lines.len(), 25);
    for (n, line) in lines.iter().enumerate() {
        let v: Value = serde_json::from_str(line).expect("each line is JSON");
        assert_eq!(v["index"].as_u64(), Some(n as u64));
        let (cost, optimal) = (
            v["cost"].as_f64().expect("cost"),
            v["optimal"].as_f64().expect("optimal"),
        );
        assert!(
            (cost - optimal).abs() <= 1e-6 * optimal,
            "row {n}: {cost} vs {optimal}"
        );
        for key in ["start", "goal", "expanded", "elapsed_us"] {
            assert!(!v[key].is_null(), "row {n} lacks {key}");
        }
    }
}

#[test]
fn scen_text_reports_costs_beside_optima_with_every() {
    let dir = data_dir_or_skip!();
    let (map, scen) = (dir.join("Simple.3dmap"), dir.join("Simple.3dmap.3dscen"));
    let out = dastar(&[
        "scen",
        map.to_str().expect("utf-8"),
        scen.to_str().expect("utf-8"),
        "--limit",
        "5",
        "--every",
        "100",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("   400  "), "rows 0, 100, …, 400: {text}");
    assert!(
        text.contains("5 scenarios: 5 match the listed optimum, 0 do not"),
        "{text}"
    );
}

#[test]
fn scen_with_a_malformed_file_names_the_line() {
    let dir = std::env::temp_dir().join(format!("dastar-it-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bad = dir.join("bad.3dmap");
    std::fs::write(&bad, "voxel 4 4 4\n1 2 3\n1 2\n").expect("write");
    let scen = data_dir_or_skip!().join("Simple.3dmap.3dscen");
    let out = dastar(&[
        "scen",
        bad.to_str().expect("utf-8"),
        scen.to_str().expect("utf-8"),
    ]);
    assert_clean_failure(&out, "bad.3dmap:3");
    std::fs::remove_dir_all(&dir).ok();
}

/// The first scenario of `Simple.3dmap.3dscen`, `56 76 52 48 85 45` (15.3 m), at cell centres.
const SIMPLE_START: &str = "56.5,76.5,52.5";
const SIMPLE_GOAL: &str = "48.5,85.5,45.5";

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("dastar-it-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// `assert_clean_failure`, and the message is a single line.
fn assert_one_line_failure(out: &Output, needle: &str) {
    assert_clean_failure(out, needle);
    assert_eq!(stderr(out).trim_end().lines().count(), 1, "{}", stderr(out));
}

#[test]
fn fly_on_a_map_file_prints_the_comparison_and_writes_both_files() {
    let map = data_dir_or_skip!().join("Simple.3dmap");
    let dir = temp_dir("fly-map");
    let out = dastar(&[
        "compare",
        "--map",
        map.to_str().expect("utf-8"),
        "--start",
        SIMPLE_START,
        "--goal",
        SIMPLE_GOAL,
        "--out",
        dir.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Simple.3dmap (105×132×105 cells of 1 m, 512 occupied, merged into 4 boxes)"),
        "{text}"
    );
    for label in [
        "Original A* (raw nodes, triplet) | reached",
        "A* + smoothing (triplet) | reached",
        "DA* (triplet) | reached",
        "DA* (trajectory, time-optimal) | reached",
    ] {
        assert!(text.contains(label), "{label:?} in {text}");
    }
    for file in ["flight.mcap", "flight.png"] {
        let len = std::fs::metadata(dir.join(file)).map(|m| m.len());
        assert!(len.as_ref().is_ok_and(|&n| n > 1000), "{file}: {len:?}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fly_on_a_scene_file_prints_the_comparison() {
    let dir = temp_dir("fly-scene");
    let scene = dir.join("city.txt");
    std::fs::write(
        &scene,
        "# two towers\nbounds 0 0 0 30 20 10\n8 0 0 12 12 10\n18 8 0 22 20 10\n",
    )
    .expect("write");
    let out = dastar(&[
        "compare",
        "--scene",
        scene.to_str().expect("utf-8"),
        "--start",
        "2.5,2.5,2.5",
        "--goal",
        "27.5,17.5,2.5",
        "--out",
        dir.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("city.txt (2 boxes in (0, 0, 0) to (30, 20, 10) m)"),
        "{text}"
    );
    assert!(
        text.contains("DA* (trajectory, time-optimal) | reached"),
        "{text}"
    );
    assert!(dir.join("flight.png").is_file());

    std::fs::write(&scene, "bounds 0 0 0 30 20 10\n8 0 0 12 12\n").expect("write");
    let out = dastar(&[
        "compare",
        "--scene",
        scene.to_str().expect("utf-8"),
        "--start",
        "2.5,2.5,2.5",
        "--goal",
        "27.5,17.5,2.5",
    ]);
    assert_one_line_failure(&out, "city.txt:2: expected 6 numbers");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fly_flag_mistakes_are_one_line_errors() {
    let map = data_dir_or_skip!().join("Simple.3dmap");
    let map = map.to_str().expect("utf-8");
    let ends = ["--start", SIMPLE_START, "--goal", SIMPLE_GOAL];
    let with_ends = |extra: &[&str]| {
        let mut args = vec!["compare"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&ends);
        dastar(&args)
    };
    assert_one_line_failure(
        &dastar(&["compare", "--map", map]),
        "error: --start and --goal are required with --map",
    );
    assert_one_line_failure(
        &dastar(&["compare", "--scene", "city.txt", "--start", "1,1,1"]),
        "error: --start and --goal are required with --scene",
    );
    assert_one_line_failure(
        &with_ends(&["--map", map, "--seed", "3"]),
        "error: --seed and --obstacles choose the random paper scene and cannot be combined with --map",
    );
    assert_one_line_failure(
        &with_ends(&["--scene", "city.txt", "--obstacles", "5"]),
        "cannot be combined with --scene",
    );
    assert_one_line_failure(
        &with_ends(&["--map", map, "--scene", "city.txt"]),
        "error: --map and --scene cannot be combined",
    );
    assert_one_line_failure(
        &with_ends(&["--map", map, "--uav-radius", "-1"]),
        "uav_radius_m",
    );
    assert_one_line_failure(
        &with_ends(&["--scene", "/nonexistent/city.txt"]),
        "error: cannot access /nonexistent/city.txt",
    );
    assert_one_line_failure(
        &with_ends(&["--map", map, "--slack-speed-gain", "-1"]),
        "speed gain_per_s must be finite and positive, got -1",
    );
    assert_one_line_failure(
        &dastar(&["reproduce", "table4", "--slack-speed-min", "0"]),
        "speed min_mps must be finite and positive, got 0",
    );
}

#[test]
fn fly_from_inside_an_obstacle_is_a_clear_error() {
    let map = data_dir_or_skip!().join("Simple.3dmap");
    // Voxel (50, 50, 50) is the first one the map lists as blocked.
    let out = dastar(&[
        "compare",
        "--map",
        map.to_str().expect("utf-8"),
        "--start",
        "50.5,50.5,50.5",
        "--goal",
        SIMPLE_GOAL,
    ]);
    assert_one_line_failure(
        &out,
        "error: start cell (50, 50, 50) is occupied (an obstacle or its safety zone)",
    );
}

#[test]
fn fly_is_the_deprecated_name_of_compare() {
    let old = dastar(&["fly", "--help"]);
    let new = dastar(&["compare", "--help"]);
    assert!(old.status.success() && new.status.success());
    // The same command, with one note on stderr naming the new name.
    assert_eq!(old.stdout, new.stdout);
    assert!(
        stderr(&old).contains("`dastar fly` is now `dastar compare`"),
        "{}",
        stderr(&old)
    );
    assert!(stderr(&new).is_empty(), "{}", stderr(&new));
}
