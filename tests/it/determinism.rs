//! Same inputs, same bits: the whole pipeline and its flights repeat exactly within a process and
//! across processes, and every file the program writes appears whole or not at all.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use dastar::fly::{FlyConfig, fly_comparison};
use dastar_grid::{Scene, UrbanSceneConfig};

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("dastar-determinism-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn fly_command(dir: &Path) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_dastar"));
    cmd.args(["fly", "--max-time", "120", "--out"]).arg(dir);
    cmd.stdout(Stdio::null()).stderr(Stdio::null());
    cmd
}

/// The files of `dir` by name, temporary files (`.name.XXXXXX.tmp…`) apart.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut out: Vec<(String, Vec<u8>)> = entries
        .map(|e| e.expect("a directory entry"))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| !name.starts_with('.'))
        .map(|name| {
            let bytes = std::fs::read(dir.join(&name)).expect("a finished file reads");
            (name, bytes)
        })
        .collect();
    out.sort();
    out
}

#[test]
fn the_comparison_repeats_bit_for_bit_in_one_process() {
    let urban = UrbanSceneConfig::default();
    let scene = Scene::random_urban(&urban, 3).expect("a paper scene");
    let mut config = FlyConfig::default();
    config.sim.max_time_s = 120.0;
    let run = || fly_comparison(&scene, urban.start, urban.goal, &config).expect("it flies");
    let (a, b) = (run(), run());
    // `{:?}` prints every f64 in its shortest round-trip form, so equal text means equal bits.
    // The rows hold each variant's reference (the curve's samples), waypoints, metrics and whole
    // state log; search statistics are left out, as they carry wall-clock times.
    assert_eq!(format!("{:?}", a.rows), format!("{:?}", b.rows));
    assert_eq!(a.astar_raw.cells, b.astar_raw.cells);
    assert_eq!(a.dastar.raw.cells, b.dastar.raw.cells);
    assert_eq!(
        format!("{:?}", a.dastar.trajectory),
        format!("{:?}", b.dastar.trajectory)
    );
}

#[test]
fn two_processes_write_identical_files() {
    let (a, b) = (scratch("a"), scratch("b"));
    assert!(fly_command(&a).status().expect("dastar runs").success());
    assert!(fly_command(&b).status().expect("dastar runs").success());
    let (fa, fb) = (files(&a), files(&b));
    let names: Vec<&str> = fa.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["flight.mcap", "flight.png"]);
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(x == y, "{name} differs between two runs");
    }
    std::fs::remove_dir_all(&a).expect("cleanup");
    std::fs::remove_dir_all(&b).expect("cleanup");
}

#[test]
fn an_interrupted_run_leaves_no_partial_file_under_a_final_name() {
    let reference = scratch("reference");
    let started = Instant::now();
    assert!(
        fly_command(&reference)
            .status()
            .expect("dastar runs")
            .success()
    );
    let took = started.elapsed();
    let complete = files(&reference);
    assert_eq!(complete.len(), 2);
    // Killed (SIGKILL: no clean-up runs) at fractions of a full run, most of them while the
    // files are being written near the end.
    for fraction in [0.3, 0.6, 0.8, 0.9, 0.95, 0.98] {
        let dir = scratch(&format!("killed-{fraction}"));
        let mut child = fly_command(&dir).spawn().expect("dastar starts");
        std::thread::sleep(Duration::from_secs_f64(took.as_secs_f64() * fraction));
        let _ = child.kill();
        child.wait().expect("the child is reaped");
        for (name, bytes) in files(&dir) {
            let whole = complete.iter().find(|(n, _)| *n == name);
            assert!(
                whole.is_some_and(|(_, b)| *b == bytes),
                "{name} is under its final name but is not the complete file (killed at {fraction})"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    std::fs::remove_dir_all(&reference).expect("cleanup");
}
