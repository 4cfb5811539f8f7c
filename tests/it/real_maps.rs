//! Real maps as people have them, flown with `dastar compare --map FILE --start A --goal B` and no
//! other flag than a map needs (`--default-height` for footprints without heights; the cell size
//! and a lon/lat origin come from the data): robot OctoMap scans, airborne lidar, a terrestrial
//! scan, a Kinect frame, a city mesh and OpenStreetMap footprint exports. None of the files is
//! part of the repository; they are read from `DASTAR_REAL_MAPS` (default `../realdata` beside
//! it) and a missing file skips its check with one line. `docs/maps.md` lists the files and where
//! they come from; `make verify-real-maps` runs these checks on a release build.
//!
//! Start and goal are the two far ends of the largest free component of the grid inflated by the
//! UAV radius, as the planner sees it: the pair a double breadth-first sweep over face
//! neighbours finds, so a path between them exists under any neighbourhood rule.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::process::Command;

use dastar::grid::{GridIndex, MapOptions, VoxelGrid, load_map, load_map_with_report};
use nalgebra::Point3;
use serde_json::Value;

/// The UAV radius `dastar compare` uses by default, m.
const RADIUS_M: f64 = dastar::pipeline::DEFAULT_UAV_RADIUS_M;

/// The folder holding the real files.
fn real_maps_dir() -> PathBuf {
    std::env::var_os("DASTAR_REAL_MAPS").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../realdata"),
        PathBuf::from,
    )
}

/// The path of one real file, or `None` (after one line saying so) when it is missing.
fn real_file(name: &str) -> Option<PathBuf> {
    let path = real_maps_dir().join(name);
    if path.exists() {
        Some(path)
    } else {
        eprintln!(
            "skipped: {} is missing (set DASTAR_REAL_MAPS)",
            path.display()
        );
        None
    }
}

/// The face neighbours of `cell` inside `grid`'s box, as flat indices.
fn face_neighbours(grid: &VoxelGrid, cell: GridIndex) -> impl Iterator<Item = usize> + '_ {
    let [nx, ny, nz] = grid.dims();
    let GridIndex { i, j, k } = cell;
    [
        (i > 0).then(|| GridIndex::new(i - 1, j, k)),
        (i + 1 < nx).then(|| GridIndex::new(i + 1, j, k)),
        (j > 0).then(|| GridIndex::new(i, j - 1, k)),
        (j + 1 < ny).then(|| GridIndex::new(i, j + 1, k)),
        (k > 0).then(|| GridIndex::new(i, j, k - 1)),
        (k + 1 < nz).then(|| GridIndex::new(i, j, k + 1)),
    ]
    .into_iter()
    .flatten()
    .map(|n| grid.flat_index_unchecked(n))
}

/// Breadth-first distances (in face steps) over the free cells of `grid` from `from`, written
/// into `dist` (`u32::MAX` = not reached); returns the farthest cell reached and its distance.
fn sweep(grid: &VoxelGrid, from: usize, dist: &mut [u32]) -> (usize, u32) {
    dist.fill(u32::MAX);
    let mut queue = VecDeque::from([from]);
    dist[from] = 0;
    let mut far = from;
    while let Some(flat) = queue.pop_front() {
        far = flat;
        let next = dist[flat] + 1;
        for n in face_neighbours(grid, grid.cell_of_flat(flat)) {
            if dist[n] == u32::MAX && !grid.is_occupied_flat(n) {
                dist[n] = next;
                queue.push_back(n);
            }
        }
    }
    (far, dist[far])
}

/// The two far ends of the largest face-connected free component of `inflated`, as cell
/// centres, or `None` when no cell is free.
fn far_ends(inflated: &VoxelGrid) -> Option<(Point3<f64>, Point3<f64>)> {
    let mut seen = vec![false; inflated.cell_count()];
    let mut queue = VecDeque::new();
    let mut best: Option<(usize, usize)> = None;
    for seed in 0..inflated.cell_count() {
        if seen[seed] || inflated.is_occupied_flat(seed) {
            continue;
        }
        seen[seed] = true;
        queue.push_back(seed);
        let mut size = 0;
        while let Some(flat) = queue.pop_front() {
            size += 1;
            for n in face_neighbours(inflated, inflated.cell_of_flat(flat)) {
                if !seen[n] && !inflated.is_occupied_flat(n) {
                    seen[n] = true;
                    queue.push_back(n);
                }
            }
        }
        if best.is_none_or(|(_, n)| size > n) {
            best = Some((seed, size));
        }
    }
    let (seed, _) = best?;
    let mut dist = vec![u32::MAX; inflated.cell_count()];
    let (a, _) = sweep(inflated, seed, &mut dist);
    let (b, _) = sweep(inflated, a, &mut dist);
    let centre = |flat| inflated.cell_center_unchecked(inflated.cell_of_flat(flat));
    Some((centre(a), centre(b)))
}

/// `x,y,z` as `dastar compare` reads a point.
fn triple(p: Point3<f64>) -> String {
    format!("{},{},{}", p.x, p.y, p.z)
}

/// Loads `name` as `dastar compare` would (its extra `flags` mirrored in `opts`), finds the far
/// ends, runs `dastar compare --map FILE --start A --goal B FLAGS`, and checks that the DA\*
/// trajectory row reaches the goal and keeps the UAV radius. Returns the table.
fn fly_far_ends(name: &str, opts: &MapOptions, flags: &[&str]) -> Option<String> {
    let path = real_file(name)?;
    let grid = load_map(&path, opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    let inflated = grid.inflate(RADIUS_M).expect("a valid radius");
    let (start, goal) = far_ends(&inflated).unwrap_or_else(|| panic!("{name}: no free cell"));
    let out_dir = std::env::temp_dir().join(format!("dastar-real-{}-{name}", std::process::id()));
    let (start, goal) = (triple(start), triple(goal));
    let mut args = vec!["compare", "--map", path.to_str().expect("a UTF-8 path")];
    args.extend(["--start", &start, "--goal", &goal]);
    args.extend(flags);
    eprintln!("dastar {}", args.join(" "));
    let out = Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args(&args)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .expect("dastar runs");
    let table = String::from_utf8_lossy(&out.stdout).into_owned();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    eprintln!("{table}{err}");
    assert!(out.status.success(), "{name}: {err}");
    assert!(
        out_dir.join("flight.png").exists(),
        "{name}: no picture written"
    );
    let row = table
        .lines()
        .find(|l| l.starts_with("| DA* (trajectory"))
        .unwrap_or_else(|| panic!("{name}: no DA* trajectory row in\n{table}"));
    let header = table
        .lines()
        .find(|l| l.starts_with("| Variant"))
        .expect("a table header");
    let column = |title: &str| {
        let i = header
            .split('|')
            .position(|h| h.trim().starts_with(title))
            .unwrap_or_else(|| panic!("no {title} column in {header}"));
        row.split('|').nth(i).expect("a full row").trim()
    };
    assert_eq!(column("Outcome"), "reached", "{name}: {row}");
    let clearance: f64 = column("Min clearance")
        .parse()
        .unwrap_or_else(|_| panic!("{name}: clearance in {row}"));
    assert!(clearance >= RADIUS_M, "{name}: {row}");
    let _ = std::fs::remove_dir_all(&out_dir);
    Some(table)
}

/// The middle of the longitude/latitude box of a GeoJSON file's coordinates.
fn lonlat_centre(path: &Path) -> (f64, f64) {
    fn walk(v: &Value, lo: &mut [f64; 2], hi: &mut [f64; 2]) {
        match v.as_array() {
            Some(a) if a.len() >= 2 && a.iter().all(Value::is_number) => {
                for axis in 0..2 {
                    let c = a[axis].as_f64().expect("a number");
                    lo[axis] = lo[axis].min(c);
                    hi[axis] = hi[axis].max(c);
                }
            }
            Some(a) => a.iter().for_each(|x| walk(x, lo, hi)),
            None => {
                if let Some(o) = v.as_object() {
                    o.values().for_each(|x| walk(x, lo, hi));
                }
            }
        }
    }
    let text = std::fs::read_to_string(path).expect("a readable file");
    let json: Value = serde_json::from_str(&text).expect("JSON");
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for f in json["features"].as_array().expect("features") {
        walk(&f["geometry"]["coordinates"], &mut lo, &mut hi);
    }
    (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]))
}

/// A robot OctoMap scan, flown with `--map --start --goal` alone.
fn octomap(name: &str) {
    fly_far_ends(name, &MapOptions::default(), &[]);
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_octomap_geb079() {
    octomap("geb079.bt");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_octomap_fr_078_tidyup() {
    octomap("fr_078_tidyup.bt");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_octomap_fr_079() {
    octomap("fr_079.bt");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_octomap_freiburg1_360_written_as_a_color_tree() {
    octomap("freiburg1_360.bt");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_octomap_fr_campus() {
    octomap("fr_campus.bt");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_octomap_new_college() {
    octomap("new_college.bt");
}

/// An airborne lidar tile at the cell size of its point spacing: feet become metres, the ground
/// is filled under the lowest return and 20 m of headroom is kept above the highest.
fn airborne(name: &str) {
    fly_far_ends(name, &MapOptions::default(), &[]);
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_lidar_autzen_trim_laz() {
    airborne("autzen_trim.laz");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_lidar_4_6_crop_las() {
    airborne("4_6_crop.las");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_lidar_hexbin_crop_las() {
    airborne("hexbin-crop.las");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_terrestrial_scan_csite1_pcd() {
    fly_far_ends("CSite1_red1-utm.pcd", &MapOptions::default(), &[]);
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_city_mesh_lyon_obj() {
    fly_far_ends(
        "lyon_ensemble_de_batiments_1.obj",
        &MapOptions::default(),
        &[],
    );
}

/// An OpenStreetMap export in longitude/latitude, projected about its own centre (chosen by
/// the reader, checked here against the centre of its coordinates' box), at the default cell
/// size, 10 m given to buildings that carry neither a height nor a level count.
fn footprints(name: &str) {
    let Some(path) = real_file(name) else { return };
    let opts = MapOptions {
        default_height_m: Some(10.0),
        ..MapOptions::default()
    };
    let loaded = load_map_with_report(&path, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    let chosen = loaded
        .footprints
        .and_then(|r| r.chosen_origin_lonlat)
        .unwrap_or_else(|| panic!("{name}: no lon/lat origin chosen"));
    let (lon, lat) = lonlat_centre(&path);
    assert!(
        (chosen.0 - lon).abs() < 1e-9 && (chosen.1 - lat).abs() < 1e-9,
        "{name}: {chosen:?} against ({lon}, {lat})"
    );
    fly_far_ends(name, &opts, &["--default-height", "10"]);
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_footprints_osm_rome_corso() {
    footprints("osm_rome_corso.geojson");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_footprints_osm_bavaria() {
    // 10.3 × 6.7 km: 1 m cells would make 697 M, so the default coarsens to 2 m.
    footprints("osm_bavaria_sternsinger.geojson");
}

#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_kinect_frame_region_growing_pcd() {
    // A 3 × 2 × 3 m room scanned by a Kinect, as PCL writes it (`binary_compressed`).
    fly_far_ends(
        "region_growing_rgb_tutorial.pcd",
        &MapOptions::default(),
        &[],
    );
}

/// With the straight-legs fallback off, no smooth curve keeps the radius in `geb079.bt`'s thin
/// free space: the curve rows fail with their reasons, Original A\* still flies, and the MCAP
/// and the picture are still written.
#[test]
#[ignore = "real files, release build: make verify-real-maps"]
fn real_octomap_geb079_draws_its_picture_when_the_curve_rows_fail() {
    let Some(path) = real_file("geb079.bt") else {
        return;
    };
    let grid = load_map(&path, &MapOptions::default()).expect("geb079 loads");
    let (start, goal) =
        far_ends(&grid.inflate(RADIUS_M).expect("a valid radius")).expect("a free cell");
    let out_dir = std::env::temp_dir().join(format!("dastar-real-fail-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args(["compare", "--map", path.to_str().expect("a UTF-8 path")])
        .args(["--start", &triple(start), "--goal", &triple(goal)])
        .arg("--no-straight-legs")
        .arg("--out")
        .arg(&out_dir)
        .output()
        .expect("dastar runs");
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        table.contains("| Original A* (raw nodes, triplet) | reached"),
        "{table}"
    );
    assert!(
        table.contains("| DA* (trajectory, time-optimal) | failed"),
        "{table}"
    );
    assert!(
        table.contains("- DA* (trajectory, time-optimal) failed: no collision-free smooth curve"),
        "{table}"
    );
    for file in ["flight.png", "flight.mcap"] {
        assert!(out_dir.join(file).is_file(), "no {file}");
    }
    let _ = std::fs::remove_dir_all(&out_dir);
}
