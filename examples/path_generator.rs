//! The path generator on the `pipeline` bench's ten paper paths (60×50×20 m, 10 buildings,
//! seeds 0–9; the searches run before the measured part), for instruction counts and output
//! checks:
//!
//! ```sh
//! cargo build --release --example path_generator
//! valgrind --tool=callgrind --toggle-collect='path_generator::measured' \
//!     target/release/examples/path_generator fit      # simplify, fit and certify
//! valgrind --tool=callgrind --toggle-collect='path_generator::measured' \
//!     target/release/examples/path_generator speed    # the time-optimal speed profile
//! target/release/examples/path_generator all 200      # both, 200 times: wall time per path
//! target/release/examples/path_generator digest       # a hash of every output bit per path
//! valgrind --tool=callgrind --toggle-collect='path_generator::measured_city' \
//!     target/release/examples/path_generator city     # the 1 km city's corner-to-corner path
//! ```
//!
//! Callgrind's counts repeat to the instruction whatever else the machine runs, so they compare
//! two builds where wall time under load cannot; `digest` shows whether a change left every
//! curve, sample, certificate and profile as it was.

use std::hint::black_box;
use std::time::Instant;

use dastar::nurbs::NurbsCurve;
use dastar::pipeline::Pipeline;
use dastar::planner::PlannedPath;

#[path = "../benches/common/city_path.rs"]
mod city_path;
#[path = "../benches/common/paper_paths.rs"]
mod paper_paths;
use city_path::city_corner;
use paper_paths::scenes;

fn main() {
    let mut args = std::env::args().skip(1);
    let stage = args.next().unwrap_or_else(|| "all".to_owned());
    let repeats: usize = args.next().and_then(|r| r.parse().ok()).unwrap_or(1);
    if stage == "city" {
        let (pipeline, raw) = city_corner();
        let clock = Instant::now();
        for _ in 0..repeats {
            measured_city(&pipeline, &raw);
        }
        let per_path = clock.elapsed().as_secs_f64() / repeats as f64;
        println!("city: {:.1} ms per path", 1e3 * per_path);
        return;
    }
    let scenes = scenes();
    if stage == "digest" {
        digest(&scenes);
        return;
    }
    let curves: Vec<NurbsCurve> = scenes
        .iter()
        .map(|(p, raw)| p.smooth_path(raw.clone()).expect("certifies").curve)
        .collect();
    let clock = Instant::now();
    for _ in 0..repeats {
        measured(&stage, &scenes, &curves);
    }
    let per_path = clock.elapsed().as_secs_f64() / (scenes.len() * repeats) as f64;
    println!("{stage}: {:.3} ms per path", 1e3 * per_path);
}

/// One pass over the ten paths: `fit` (simplify, fit and certify), `speed` (the profile of
/// each certified curve) or anything else for both.
#[inline(never)]
fn measured(stage: &str, scenes: &[(Pipeline, PlannedPath)], curves: &[NurbsCurve]) {
    for ((pipeline, raw), curve) in scenes.iter().zip(curves) {
        match stage {
            "fit" => {
                black_box(pipeline.smooth_path(raw.clone()).expect("certifies"));
            }
            "speed" => {
                black_box(pipeline.speed_profile(curve).expect("solves"));
            }
            _ => {
                let path = pipeline.smooth_path(raw.clone()).expect("certifies");
                black_box(pipeline.speed_profile(&path.curve).expect("solves"));
            }
        }
    }
}

/// Simplify, fit and certify the city's corner-to-corner path.
#[inline(never)]
fn measured_city(pipeline: &Pipeline, raw: &PlannedPath) {
    black_box(pipeline.smooth_path(raw.clone()).expect("certifies"));
}

/// An FNV-1a hash of bytes.
struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn values(&mut self, values: impl IntoIterator<Item = f64>) {
        values
            .into_iter()
            .for_each(|x| self.bytes(&x.to_bits().to_le_bytes()));
    }
}

/// Prints an FNV-1a hash of every output bit of each path (curve, samples, certificate,
/// radius, α, refinements, profile) and of all ten.
fn digest(scenes: &[(Pipeline, PlannedPath)]) {
    let mut all = 0_u64;
    for (seed, (pipeline, raw)) in scenes.iter().enumerate() {
        let path = pipeline.smooth_path(raw.clone()).expect("certifies");
        let curve = &path.curve;
        let profile = pipeline.speed_profile(curve).expect("solves");
        let mut hash = Fnv(0xcbf2_9ce4_8422_2325);
        hash.values(
            curve
                .control_points()
                .iter()
                .flat_map(|p| p.iter().copied()),
        );
        hash.values(curve.weights().iter().copied());
        hash.values(curve.knots().iter().copied());
        hash.values(path.samples.iter().flat_map(|p| p.iter().copied()));
        hash.values([path.certified_radius_m, path.alpha_used]);
        hash.bytes(format!("{:?} {}", path.certificate, path.refinements).as_bytes());
        hash.values(profile.t_s.iter().chain(&profile.s_m).copied());
        hash.values(
            profile
                .velocity
                .iter()
                .chain(&profile.acceleration)
                .flat_map(|v| v.iter().copied()),
        );
        println!(
            "seed {seed}: {:016x}, {} samples, α {}, {} refinements, {:.12} s",
            hash.0,
            path.samples.len(),
            path.alpha_used,
            path.refinements,
            profile.duration_s()
        );
        all = all.rotate_left(7) ^ hash.0;
    }
    println!("all ten: {all:016x}");
}
