use super::*;
use approx::assert_relative_eq;
use dastar_nurbs::SpeedLimits;
use dastar_planner::PlannerConfig;

#[test]
fn default_config_is_valid() {
    PipelineConfig::default().validate().unwrap();
}

fn field_of(err: &Error) -> &'static str {
    match err {
        Error::InvalidConfig { field, .. } => field,
        other => panic!("expected InvalidConfig, got {other:?}"),
    }
}

#[test]
fn negative_or_nan_uav_radius_is_rejected() {
    for v in [-0.1, f64::NAN, f64::INFINITY] {
        let c = PipelineConfig {
            uav_radius_m: v,
            ..PipelineConfig::default()
        };
        assert_eq!(field_of(&c.validate().unwrap_err()), "uav_radius_m");
    }
}

#[test]
fn zero_resolution_is_rejected() {
    let c = PipelineConfig {
        resolution_m: 0.0,
        ..PipelineConfig::default()
    };
    assert_eq!(field_of(&c.validate().unwrap_err()), "resolution_m");
}

#[test]
fn zero_certify_spacing_is_rejected() {
    let c = PipelineConfig {
        certify_spacing_m: 0.0,
        ..PipelineConfig::default()
    };
    let err = c.validate().unwrap_err();
    assert_eq!(field_of(&err), "certify_spacing_m");
    assert!(err.to_string().contains("got 0"), "{err}");
}

#[test]
fn a_tiny_alpha_step_is_rejected() {
    let config = PipelineConfig {
        alpha_step: 1e-300,
        ..PipelineConfig::default()
    };
    assert!(matches!(
        config.validate(),
        Err(Error::InvalidConfig {
            field: "alpha_step",
            ..
        })
    ));
}

#[test]
fn non_positive_alpha_step_is_rejected() {
    let c = PipelineConfig {
        alpha_step: -0.1,
        ..PipelineConfig::default()
    };
    assert_eq!(field_of(&c.validate().unwrap_err()), "alpha_step");
}

#[test]
fn max_alpha_outside_its_range_is_rejected() {
    for v in [0.4, 1.1, f64::NAN] {
        let c = PipelineConfig {
            max_alpha: v,
            ..PipelineConfig::default()
        };
        assert_eq!(field_of(&c.validate().unwrap_err()), "max_alpha", "{v}");
    }
}

#[test]
fn nested_configs_are_validated() {
    let c = PipelineConfig {
        planner: PlannerConfig {
            w_obs: -1.0,
            ..PlannerConfig::paper_density()
        },
        ..PipelineConfig::default()
    };
    assert!(matches!(c.validate(), Err(Error::Plan(_))));
    let c = PipelineConfig {
        speed: SpeedLimits {
            v_max_mps: 0.0,
            ..SpeedLimits::default()
        },
        ..PipelineConfig::default()
    };
    let err = c.validate().unwrap_err();
    assert!(matches!(err, Error::Nurbs(_)));
    assert!(err.to_string().contains("v_max_mps"), "{err}");
}

#[test]
fn alpha_ladder_runs_from_alpha_to_max_alpha() {
    let ladder = PipelineConfig::default().alpha_ladder();
    assert_eq!(ladder.len(), 6);
    for (k, a) in ladder.iter().enumerate() {
        assert_relative_eq!(*a, 0.5 + 0.1 * k as f64, epsilon = 1e-12);
    }
    let fixed = PipelineConfig {
        max_alpha: 0.5,
        ..PipelineConfig::default()
    };
    assert_eq!(fixed.alpha_ladder(), vec![0.5]);
    let coarse = PipelineConfig {
        alpha_step: 0.3,
        ..PipelineConfig::default()
    };
    let ladder = coarse.alpha_ladder();
    assert_eq!(ladder.len(), 3);
    assert_relative_eq!(ladder[1], 0.8, epsilon = 1e-12);
    assert_relative_eq!(ladder[2], 1.0);
}

#[test]
fn a_one_node_path_is_start_is_goal() {
    let scene = dastar_grid::paper_scene(5, 0).unwrap();
    let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default()).unwrap();
    let p = Point3::new(2.5, 2.5, 1.5);
    let err = pipeline.run(p, p).unwrap_err();
    assert!(matches!(err, Error::StartIsGoal { .. }), "{err:?}");
    assert!(err.to_string().contains("same cell"), "{err}");
}

/// Random curves through random waypoints over one of the paper's scenes: some clear, most
/// crossing a building somewhere along their length.
fn random_curves(seed: u64, count: usize) -> Vec<NurbsCurve> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let n = rng.random_range(2..12);
            let points: Vec<Point3<f64>> = (0..n)
                .map(|_| {
                    Point3::new(
                        rng.random_range(1.0..59.0),
                        rng.random_range(1.0..49.0),
                        rng.random_range(0.5..19.0),
                    )
                })
                .collect();
            let d_obs: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..1.0)).collect();
            let smoothing = SmoothingConfig {
                alpha: rng.random_range(0.0..1.0),
                ..SmoothingConfig::default()
            };
            NurbsCurve::from_waypoints(&points, &d_obs, &smoothing).unwrap()
        })
        .collect()
}

#[test]
fn an_early_verdict_is_the_answer_of_the_whole_certificate() {
    // Stopping at the first chunk that collides may only skip work: a curve it lets through has
    // the samples and radius that full sampling gives (so the same certificate), and one it
    // stops collides.
    let (mut clear, mut early) = (0, 0);
    for seed in 0..4 {
        let scene = dastar_grid::paper_scene(10, seed).unwrap();
        let pipeline = Pipeline::from_scene(&scene, PipelineConfig::default()).unwrap();
        for curve in random_curves(seed, 40) {
            let mut timings = StageTimings::default();
            let full = pipeline
                .sample(curve.clone(), Need::Whole, &mut timings)
                .unwrap()
                .expect("whole sampling always answers");
            let certificate = pipeline.certify(&full, &mut timings).unwrap();
            assert_eq!(full.samples.len(), full.params.len());
            let verdict = pipeline.sample(curve, Need::Verdict, &mut timings).unwrap();
            if let Some(verdict) = verdict {
                assert_eq!(verdict.params, full.params);
                assert_eq!(verdict.samples, full.samples);
                assert_eq!(verdict.radius_m.to_bits(), full.radius_m.to_bits());
                clear += usize::from(certificate.is_clear());
            } else {
                assert!(!certificate.is_clear(), "{certificate:?}");
                early += 1;
            }
        }
    }
    // Both branches ran.
    assert!(
        clear > 0 && early > 0,
        "{clear} clear, {early} stopped early"
    );
}
