//! `NurbsCurve::from_waypoints` and `time_optimal` on fuzzed waypoints: never a panic, and a
//! profile that comes back keeps `v_max` and `a_max` along the whole curve (sampled densely with
//! the exact timing of `Trajectory::resample_along`), not only at its grid points.
#![no_main]
use arbitrary::Arbitrary;
use dastar_nurbs::{NurbsCurve, SmoothingConfig, SpeedLimits, time_optimal};
use libfuzzer_sys::fuzz_target;
use nalgebra::Point3;

#[derive(Arbitrary, Debug)]
struct Case {
    /// Waypoints on a 0.25 m lattice within ±32 m, as on a voxel map.
    points: Vec<[i8; 3]>,
    d_obs: Vec<u8>,
    alpha: u8,
    v_max: u8,
    a_max: u8,
}

fuzz_target!(|case: Case| {
    if case.points.len() > 24 {
        return;
    }
    let points: Vec<Point3<f64>> = case
        .points
        .iter()
        .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])) * 0.25)
        .collect();
    let d_obs: Vec<f64> = (0..points.len())
        .map(|i| f64::from(case.d_obs.get(i).copied().unwrap_or(0) % 27) / 26.0)
        .collect();
    let config = SmoothingConfig {
        alpha: f64::from(case.alpha) / 255.0,
        ..SmoothingConfig::default()
    };
    let Ok(curve) = NurbsCurve::from_waypoints(&points, &d_obs, &config) else {
        return;
    };
    let limits = SpeedLimits {
        v_max_mps: 0.5 + f64::from(case.v_max % 40) * 0.25,
        a_max_mps2: 0.5 + f64::from(case.a_max % 40) * 0.25,
        ..SpeedLimits::default()
    };
    let Ok(profile) = time_optimal(&curve, &limits) else {
        return;
    };
    let Ok(dense) = profile.resample_along(&curve, 0.02) else {
        return;
    };
    for (v, a) in dense.velocity.iter().zip(&dense.acceleration) {
        assert!(
            v.norm() <= limits.v_max_mps * (1.0 + 1e-6),
            "|v| = {}",
            v.norm()
        );
        assert!(
            a.norm() <= limits.a_max_mps2 * (1.0 + 1e-3),
            "|a| = {}",
            a.norm()
        );
    }
});
