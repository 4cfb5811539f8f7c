//! Speed profiles keep their limits between grid points, not only at them:
//! every profile the pipeline returns is sampled densely along its curve with the exact timing
//! of a profile whose `b = ṡ²` is linear in arc length between grid points, and its velocity
//! and acceleration are checked at every sample.

use dastar::nurbs::ArcLengthPath;
use dastar::pipeline::{Pipeline, PipelineConfig, PipelineResult};
use dastar::prelude::*;

/// Samples checked per grid interval.
const PER_INTERVAL: usize = 40;

/// The largest `(|v| / v_max, |a| / a_max)` over `PER_INTERVAL` points in every grid interval
/// of the profile, at `s_k + σ` with `b(σ) = b_k + (b_{k+1} − b_k)·σ/Δs`, velocity `T·√b`,
/// acceleration `N·b + T·s̈` (N the curve's own curvature vector there), at the time
/// `t_k + 2σ / (√b_k + √b(σ))`, which must increase from `t_k` to `t_{k+1}`.
fn dense_ratios(r: &PipelineResult, config: &PipelineConfig) -> (f64, f64) {
    let t = &r.trajectory;
    let (v_max, a_max) = (config.speed.v_max_mps, config.speed.a_max_mps2);
    let (mut v_ratio, mut a_ratio) = (0.0_f64, 0.0_f64);
    for k in 0..t.len() - 1 {
        let ds = t.s_m[k + 1] - t.s_m[k];
        let (b0, b1) = (
            t.velocity[k].norm_squared(),
            t.velocity[k + 1].norm_squared(),
        );
        let s_ddot = (b1 - b0) / (2.0 * ds);
        let mut previous = t.t_s[k];
        for j in 1..PER_INTERVAL {
            let sigma = ds * j as f64 / PER_INTERVAL as f64;
            let b = (b0 + (b1 - b0) * sigma / ds).max(0.0);
            let time = t.t_s[k] + 2.0 * sigma / (b0.sqrt() + b.sqrt());
            assert!(
                time > previous && time < t.t_s[k + 1] + 1e-9,
                "time {time} outside ({previous}, {}] in interval {k}",
                t.t_s[k + 1]
            );
            previous = time;
            let (_, tangent, normal) = r.curve.frame_at(t.s_m[k] + sigma);
            let v = tangent * b.sqrt();
            let a = normal * b + tangent * s_ddot;
            v_ratio = v_ratio.max(v.norm() / v_max);
            a_ratio = a_ratio.max(a.norm() / a_max);
        }
    }
    (v_ratio, a_ratio)
}

/// Runs the default pipeline on `scene`; returns the dense ratios.
fn ratios_on(scene: &Scene, start: Point3<f64>, goal: Point3<f64>, what: &str) -> (f64, f64) {
    let config = PipelineConfig::default();
    let mut pipeline = Pipeline::from_scene(scene, config).expect("the pipeline builds");
    let r = pipeline
        .run(start, goal)
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    dense_ratios(&r, &config)
}

/// Fails naming every scene whose profile breaks a limit between grid points (|v| beyond
/// rounding, |a| by more than 1e-3 relative); prints the worst ratios.
fn assert_all_within(ratios: &[(String, f64, f64)]) {
    let worst_v = ratios.iter().map(|r| r.1).fold(0.0, f64::max);
    let worst_a = ratios.iter().map(|r| r.2).fold(0.0, f64::max);
    println!(
        "{} profiles: worst |v|/v_max {worst_v:.6}, worst |a|/a_max {worst_a:.6}",
        ratios.len()
    );
    let failing: Vec<String> = ratios
        .iter()
        .filter(|(_, v, a)| *v > 1.0 + 1e-9 || *a > 1.0 + 1e-3)
        .map(|(what, v, a)| format!("{what}: |v|/v_max {v:.4}, |a|/a_max {a:.4}"))
        .collect();
    assert!(
        failing.is_empty(),
        "{} of {} profiles break a limit between grid points:\n{}",
        failing.len(),
        ratios.len(),
        failing.join("\n")
    );
}

/// The ten Table-4 maps (`dastar reproduce table4`: the paper's scene, 10 buildings, seeds
/// 0–9, its default start and goal).
#[test]
fn profiles_keep_the_limits_between_grid_points_on_the_table4_scenes() {
    let ends = UrbanSceneConfig::default();
    let ratios: Vec<_> = (0..10)
        .map(|seed| {
            let scene = dastar::grid::paper_scene(10, seed).unwrap();
            let what = format!("table-4 seed {seed}");
            let (v, a) = ratios_on(&scene, ends.start, ends.goal, &what);
            (what, v, a)
        })
        .collect();
    assert_all_within(&ratios);
}

/// Fifty seeded 60×50×20 m scenes with 5–15 buildings, start and goal at 2.5 m altitude.
#[test]
fn profiles_keep_the_limits_between_grid_points_on_random_scenes() {
    let ratios: Vec<_> = (0..50_u64)
        .map(|seed| {
            let config = UrbanSceneConfig {
                obstacles: 5 + (seed % 11) as usize,
                start: Point3::new(2.5, 2.5, 2.5),
                goal: Point3::new(57.5, 47.5, 2.5),
                ..UrbanSceneConfig::default()
            };
            let scene = Scene::random_urban(&config, 1000 + seed).unwrap();
            let what = format!("{} buildings, seed {}", config.obstacles, 1000 + seed);
            let (v, a) = ratios_on(&scene, config.start, config.goal, &what);
            (what, v, a)
        })
        .collect();
    assert_all_within(&ratios);
}
