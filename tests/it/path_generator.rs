//! The path generator end to end ([`dastar::pipeline::Pipeline`]): certified smooth curves and
//! speed profiles on the paper's maps, the α-raising and control-point-insertion repairs, the
//! straight legs where no smooth curve certifies, and `dastar reproduce table2`.

use std::path::PathBuf;
use std::process::Command;

use dastar::Error;
use dastar::pipeline::{PathForm, Pipeline, PipelineConfig};
use dastar::prelude::*;

/// Every sample at least `radius` (metres) from every box, by brute force.
fn assert_clear_of(samples: &[Point3<f64>], boxes: &[Aabb], radius: f64) {
    for (i, p) in samples.iter().enumerate() {
        for (b, obstacle) in boxes.iter().enumerate() {
            let d = obstacle.distance_to(p);
            assert!(d >= radius, "sample {i} {p} is {d} m from box {b}");
        }
    }
}

/// The paper's Monte-Carlo maps: 5, 10 and 15 buildings, several seeds. The whole pipeline
/// returns a certified curve that keeps the UAV radius from every building, a speed profile at
/// rest at both ends within both limits, and a curve shorter than the grid path.
#[test]
fn paper_scenes_give_certified_curves_and_feasible_speed_profiles() {
    let ends = UrbanSceneConfig::default();
    let config = PipelineConfig::default();
    let (v_max, a_max) = (config.speed.v_max_mps, config.speed.a_max_mps2);
    for obstacles in [5, 10, 15] {
        for seed in 0..4 {
            let scene = dastar::grid::paper_scene(obstacles, seed).unwrap();
            let mut pipeline = Pipeline::from_scene(&scene, config).unwrap();
            let r = pipeline.run(ends.start, ends.goal).unwrap();
            let what = format!("{obstacles} obstacles, seed {seed}");

            assert!(r.certificate.is_clear(), "{what}: {:?}", r.certificate);
            assert!(r.certified_radius_m >= config.uav_radius_m);
            assert!(r.certificate.min_clearance_m().unwrap() > config.uav_radius_m);
            assert_clear_of(&r.samples, scene.obstacles(), config.uav_radius_m);
            // The samples are the curve's, start and goal included.
            approx::assert_relative_eq!(r.samples[0], r.raw.points[0], epsilon = 1e-9);
            approx::assert_relative_eq!(
                *r.samples.last().unwrap(),
                *r.raw.points.last().unwrap(),
                epsilon = 1e-9
            );
            let spacing = r.curve.arc_length() / (r.samples.len() - 1) as f64;
            assert!(
                spacing <= config.certify_spacing_m,
                "{what}: spacing {spacing}"
            );

            assert!(
                r.curve.arc_length() < r.raw.length_m,
                "{what}: curve {} m vs raw {} m",
                r.curve.arc_length(),
                r.raw.length_m
            );
            assert!(r.waypoints.len() < r.raw.len(), "{what}");

            let t = &r.trajectory;
            assert!(t.len() >= 3);
            approx::assert_relative_eq!(t.t_s[0], 0.0);
            assert!(t.velocity[0].norm() < 1e-6, "{what}: starts at rest");
            assert!(
                t.velocity[t.len() - 1].norm() < 1e-6,
                "{what}: ends at rest"
            );
            for (k, (v, a)) in t.velocity.iter().zip(&t.acceleration).enumerate() {
                assert!(v.norm() <= v_max * (1.0 + 1e-3), "{what}: |v| at {k}");
                assert!(a.norm() <= a_max * (1.0 + 1e-3), "{what}: |a| at {k}");
            }
            assert!(
                t.t_s.windows(2).all(|w| w[1] > w[0]),
                "{what}: time increases"
            );
            // Not slower than flying the curve's length at v_max with a stop-start at each end.
            assert!(t.duration_s() >= r.curve.arc_length() / v_max);

            let timings = r.timings;
            assert!(timings.plan > std::time::Duration::ZERO);
            assert_eq!(
                timings.total(),
                timings.plan + timings.path_generation(),
                "{what}"
            );
        }
    }
}

/// One wall, 10 m long, across a 30×30×3 m map: start and goal on either side, so the path must
/// go round its end.
fn wall_scene() -> (Scene, Point3<f64>, Point3<f64>) {
    let b = |a| Aabb::from_array(a).expect("valid box");
    let scene = Scene::new(
        b([0.0, 0.0, 0.0, 30.0, 30.0, 3.0]),
        vec![b([10.0, 0.0, 0.0, 20.0, 20.0, 3.0])],
    )
    .expect("the wall lies inside the map");
    (
        scene,
        Point3::new(5.5, 5.5, 1.5),
        Point3::new(25.5, 5.5, 1.5),
    )
}

/// A configuration whose first curve cuts the wall's corners: simplification keeps only
/// near-reversals (so the control points lie far apart) and `ε = 1` flattens Eq. 8's density term
/// (so the corner waypoints do not pull hard), from mobility 0.
fn corner_cutting_config() -> PipelineConfig {
    PipelineConfig {
        simplify: SimplifyConfig {
            angle_threshold_rad: 3.1,
            density_threshold: 1.0,
            ..SimplifyConfig::default()
        },
        smoothing: SmoothingConfig {
            alpha: 0.0,
            eps: 1.0,
            ..SmoothingConfig::default()
        },
        // The paper's printed Eq. 5, whose path on this wall scene gives a curve that cuts the
        // corner (the density-aware default's path keeps further from the wall), with Eq. 8's
        // weights as printed: the clearance-derived curvature bound flattens the weight contrast
        // that raising α adds, and this test is about the α ladder itself.
        bound_curvature: false,
        ..PipelineConfig::paper()
    }
}

#[test]
fn raising_alpha_certifies_a_curve_that_cut_a_corner() {
    let (scene, start, goal) = wall_scene();
    let config = corner_cutting_config();

    // At the configured alpha alone the curve hits the wall …
    let fixed = PipelineConfig {
        max_alpha: config.smoothing.alpha,
        max_refinements: 0,
        straight_legs: false,
        ..config
    };
    let err = Pipeline::from_scene(&scene, fixed)
        .unwrap()
        .run_without_speed_profile(start, goal)
        .unwrap_err();
    assert!(matches!(err, Error::Uncertifiable { .. }), "{err}");

    // … and a higher mobility setting, with the same waypoints, clears it.
    let mut pipeline = Pipeline::from_scene(&scene, config).unwrap();
    let r = pipeline.run_without_speed_profile(start, goal).unwrap();
    assert!(r.alpha_used > config.smoothing.alpha, "{}", r.alpha_used);
    assert_eq!(r.refinements, 0);
    assert!(r.certificate.is_clear());
    assert_clear_of(&r.samples, scene.obstacles(), config.uav_radius_m);
    assert!(r.curve.arc_length() < r.raw.length_m);
}

#[test]
fn inserting_control_points_certifies_when_alpha_cannot_help() {
    let (scene, start, goal) = wall_scene();
    let mut config = corner_cutting_config();
    // w_high = w_low: every weight's numerator is the same whatever α is, so the ladder cannot
    // change the curve and only new control points can.
    config.smoothing.w_high = config.smoothing.w_low;
    let mut pipeline = Pipeline::from_scene(&scene, config).unwrap();
    let r = pipeline.run_without_speed_profile(start, goal).unwrap();
    assert!(r.refinements > 0);
    assert!(r.certificate.is_clear());
    assert_clear_of(&r.samples, scene.obstacles(), config.uav_radius_m);

    // Each round inserts at least one control point, and they are nodes of the raw path, in
    // order.
    let simplified = dastar::planner::simplify(&r.raw, pipeline.grid(), &config.simplify).unwrap();
    assert!(r.waypoints.len() >= simplified.len() + r.refinements);
    assert!(r.waypoints.source_index.windows(2).all(|w| w[0] < w[1]));
    for (p, &i) in r.waypoints.points.iter().zip(&r.waypoints.source_index) {
        assert_eq!(*p, r.raw.points[i]);
    }
    assert_eq!(r.curve.control_points(), r.waypoints.points.as_slice());
}

#[test]
fn a_curve_that_cannot_be_certified_is_an_error_without_straight_legs() {
    let (scene, start, goal) = wall_scene();
    let config = PipelineConfig {
        max_alpha: 0.0,
        max_refinements: 0,
        straight_legs: false,
        ..corner_cutting_config()
    };
    let mut pipeline = Pipeline::from_scene(&scene, config).unwrap();
    let err = pipeline.run(start, goal).unwrap_err();
    let Error::Uncertifiable {
        alpha_tried,
        refinements,
        point,
        obstacle,
        ..
    } = err
    else {
        panic!("expected Uncertifiable, got {err:?}");
    };
    approx::assert_relative_eq!(alpha_tried, 0.0);
    assert_eq!((refinements, obstacle), (0, 0));
    let d = scene.obstacles()[0].distance_to(&point);
    assert!(
        d < config.uav_radius_m + 0.05,
        "contact {point} is {d} m away"
    );
    let message = err.to_string();
    assert!(
        message.contains("no collision-free smooth curve"),
        "{message}"
    );
    assert!(message.contains("obstacle 0"), "{message}");
    assert!(
        message.contains("with refinement off (max_refinements = 0)"),
        "{message}"
    );
    assert!(
        message.contains("try the straight-legs fallback"),
        "{message}"
    );
}

#[test]
fn where_no_smooth_curve_certifies_the_straight_legs_fly_at_rest_at_every_corner() {
    let (scene, start, goal) = wall_scene();
    let config = PipelineConfig {
        max_alpha: 0.0,
        max_refinements: 0,
        ..corner_cutting_config()
    };
    let mut pipeline = Pipeline::from_scene(&scene, config).unwrap();
    let r = pipeline.run(start, goal).unwrap();
    assert_eq!(r.form, PathForm::StraightLegs);
    assert_eq!(r.curve.degree(), 1);
    assert!(r.certificate.is_clear());
    approx::assert_relative_eq!(r.certified_radius_m, config.uav_radius_m);
    // The legs run between nodes of the search path, and the samples lie on them: every point
    // of the polyline through the samples keeps the radius (checked against parry's boxes here
    // by the exact box distance at the samples and a dense walk between them).
    assert_eq!(r.curve.control_points(), r.waypoints.points.as_slice());
    for (p, &i) in r.waypoints.points.iter().zip(&r.waypoints.source_index) {
        assert_eq!(*p, r.raw.points[i]);
    }
    let dense: Vec<Point3<f64>> = r
        .samples
        .windows(2)
        .flat_map(|w| (0..10).map(move |k| w[0] + (w[1] - w[0]) * (f64::from(k) / 10.0)))
        .collect();
    assert_clear_of(&dense, scene.obstacles(), config.uav_radius_m);
    // At rest at both ends and at every corner; the limits hold along the resampled profile.
    let limits = pipeline.config().speed;
    let dense = r.trajectory.resample_along(&r.curve, 0.02).unwrap();
    assert!(dense.max_speed_mps() <= limits.v_max_mps * (1.0 + 1e-9));
    assert!(dense.max_acceleration_mps2() <= limits.a_max_mps2 * (1.0 + 1e-6));
    let corners: Vec<Point3<f64>> = r
        .curve
        .control_points()
        .windows(3)
        .filter(|w| {
            (w[1] - w[0])
                .normalize()
                .cross(&(w[2] - w[1]).normalize())
                .norm()
                > 1e-6
        })
        .map(|w| w[1])
        .collect();
    assert!(!corners.is_empty(), "the path turns round the wall");
    for corner in &corners {
        let (i, _) = r
            .trajectory
            .position
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (p - corner).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            r.trajectory.velocity[i].norm() < 1e-9,
            "moving at {} m/s through the corner {corner}",
            r.trajectory.velocity[i].norm()
        );
    }
    assert!(r.trajectory.velocity[0].norm() < 1e-9);
    assert!(r.trajectory.velocity.last().unwrap().norm() < 1e-9);
}

#[test]
fn from_grid_certifies_against_the_raw_cells() {
    let scene = dastar::grid::paper_scene(10, 1).unwrap();
    let raw = scene.voxelize(1.0).unwrap();
    let mut pipeline = Pipeline::from_grid(&raw, PipelineConfig::default()).unwrap();
    assert_eq!(pipeline.grid(), &raw.inflate(0.5).unwrap());
    assert!(!pipeline.world().is_empty());
    let ends = UrbanSceneConfig::default();
    let r = pipeline
        .run_without_speed_profile(ends.start, ends.goal)
        .unwrap();
    assert!(r.certificate.is_clear());
    // The voxel boxes contain the scene's boxes, so clear of them is clear of the buildings.
    assert_clear_of(&r.samples, pipeline.world().boxes(), 0.5);
    assert_clear_of(&r.samples, scene.obstacles(), 0.5);
}

#[test]
fn a_goal_in_the_safety_zone_is_a_plan_error() {
    let (scene, start, _) = wall_scene();
    let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default()).unwrap();
    let err = pipeline
        .run(start, Point3::new(15.0, 10.0, 1.5))
        .unwrap_err();
    assert!(
        matches!(err, Error::Plan(PlanError::Blocked { .. })),
        "{err}"
    );
}

/// `Pipeline::from_scene` rejects an invalid configuration, naming the field.
macro_rules! invalid_config_test {
    ($name:ident, $field:literal, $config:expr) => {
        #[test]
        fn $name() {
            let (scene, _, _) = wall_scene();
            let err = Pipeline::from_scene(&scene, $config).unwrap_err();
            assert!(err.to_string().contains($field), "{err}");
        }
    };
}

invalid_config_test!(
    rejects_negative_uav_radius,
    "uav_radius_m",
    PipelineConfig {
        uav_radius_m: -0.5,
        ..PipelineConfig::default()
    }
);
invalid_config_test!(
    rejects_zero_resolution,
    "resolution_m",
    PipelineConfig {
        resolution_m: 0.0,
        ..PipelineConfig::default()
    }
);
invalid_config_test!(
    rejects_nan_certify_spacing,
    "certify_spacing_m",
    PipelineConfig {
        certify_spacing_m: f64::NAN,
        ..PipelineConfig::default()
    }
);
invalid_config_test!(
    rejects_zero_alpha_step,
    "alpha_step",
    PipelineConfig {
        alpha_step: 0.0,
        ..PipelineConfig::default()
    }
);
invalid_config_test!(
    rejects_max_alpha_below_alpha,
    "max_alpha",
    PipelineConfig {
        max_alpha: 0.2,
        ..PipelineConfig::default()
    }
);
invalid_config_test!(
    rejects_max_alpha_above_one,
    "max_alpha",
    PipelineConfig {
        max_alpha: 1.5,
        ..PipelineConfig::default()
    }
);
invalid_config_test!(
    rejects_invalid_planner_weights,
    "w_alt",
    PipelineConfig {
        planner: PlannerConfig {
            w_alt: f64::INFINITY,
            ..PlannerConfig::paper_density()
        },
        ..PipelineConfig::default()
    }
);
invalid_config_test!(
    rejects_invalid_simplify_threshold,
    "density_threshold",
    PipelineConfig {
        simplify: SimplifyConfig {
            density_threshold: 2.0,
            ..SimplifyConfig::default()
        },
        ..PipelineConfig::default()
    }
);
invalid_config_test!(
    rejects_invalid_smoothing_alpha,
    "alpha",
    PipelineConfig {
        smoothing: SmoothingConfig {
            alpha: -1.0,
            ..SmoothingConfig::default()
        },
        ..PipelineConfig::default()
    }
);
invalid_config_test!(
    rejects_invalid_speed_limit,
    "a_max_mps2",
    PipelineConfig {
        speed: SpeedLimits {
            a_max_mps2: 0.0,
            ..SpeedLimits::default()
        },
        ..PipelineConfig::default()
    }
);

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dastar-it-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    dir
}

#[test]
fn reproduce_table2_writes_the_table_the_csv_and_the_figure() {
    let dir = temp_dir("table2");
    let out = Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args(["reproduce", "table2", "--maps", "3", "--seed", "5", "--out"])
        .arg(&dir)
        .output()
        .expect("dastar runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);

    let markdown = std::fs::read_to_string(dir.join("table2.md")).unwrap();
    assert_eq!(stdout, markdown, "stdout is the Markdown table");
    assert!(
        markdown.contains("3 maps per row (seeds 5..=7)"),
        "{markdown}"
    );
    for row in ["| 5 | ", "| 10 | ", "| 15 | "] {
        let ours = markdown.lines().find(|l| l.starts_with(row)).unwrap();
        let cells: Vec<f64> = ours
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().parse().unwrap())
            .collect();
        assert_eq!(cells.len(), 10, "{ours}");
        for triple in cells[1..].chunks(3) {
            let (min, max, avg) = (triple[0], triple[1], triple[2]);
            assert!(min <= avg && avg <= max, "{ours}");
        }
        // Times are positive milliseconds, reduction rates a few percent.
        assert!(cells[1] > 0.0 && cells[4] > 0.0, "{ours}");
        assert!(cells[7] > 0.0 && cells[9] < 50.0, "{ours}");
    }
    assert!(markdown.contains("| 5 | 2.00 | 55.00 | 20.00 | 3.4 | 9.8 | 7.2 |"));
    assert!(markdown.contains("certified 3 of 3 maps"), "{markdown}");

    let csv = std::fs::read_to_string(dir.join("table2.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines.len(),
        1 + 3 * 3 * 2,
        "header + maps × counts × algorithms"
    );
    assert!(lines[0].starts_with("obstacles,seed,algorithm,time_ms"));
    let columns = lines[0].split(',').count();
    for line in &lines[1..] {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), columns, "{line}");
        assert!(["astar", "dastar"].contains(&fields[2]), "{line}");
        let time_ms: f64 = fields[3].parse().unwrap();
        assert!(time_ms > 0.0, "{line}");
        if fields[2] == "dastar" {
            let reduction: f64 = fields[9].parse().unwrap();
            assert!(reduction > 0.0 && reduction < 50.0, "{line}");
        }
    }
    assert_eq!(lines.iter().filter(|l| l.contains(",dastar,")).count(), 9);

    let png = std::fs::read(dir.join("figure11.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((width, height), (900, 600));
    assert!(png.len() > 10_000, "a drawn figure, not a blank one");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn reproduce_table2_errors_are_one_clear_line() {
    let out = Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args(["reproduce", "table2", "--maps", "0"])
        .output()
        .expect("dastar runs");
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: invalid configuration: maps"),
        "{stderr}"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn pipelines_and_results_can_move_between_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Pipeline>();
    assert_send_sync::<dastar::pipeline::PipelineResult>();
    assert_send_sync::<dastar::pipeline::CertifiedPath>();
    assert_send_sync::<Error>();
}

/// Hausdorff distance between two curves, from dense arc-length samples.
fn curve_gap(a: &NurbsCurve, b: &NurbsCurve) -> f64 {
    let (sa, sb) = (
        a.sample_by_arc_length(2000)
            .expect("a curve samples by arc length"),
        b.sample_by_arc_length(2000)
            .expect("a curve samples by arc length"),
    );
    let one_way = |from: &[Point3<f64>], to: &[Point3<f64>]| {
        from.iter()
            .map(|p| {
                to.iter()
                    .map(|q| (p - q).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    };
    one_way(&sa, &sb).max(one_way(&sb, &sa))
}

/// The curvature bound keeps α's effect (`docs/design.md`, decisions 7 and 13). One contrast for
/// the whole curve would give the same curve at α = 0 and α = 1 on every Table-4 scene (a corner
/// too tight even for equal weights would flatten everything); per span, and with the legs' room
/// counted in the bound, α still moves the curve where the corners have room.
#[test]
fn alpha_still_moves_the_bounded_curve_on_table4_scenes() {
    let scenes = UrbanSceneConfig {
        obstacles: 10,
        ..UrbanSceneConfig::default()
    };
    let mut moved = Vec::new();
    for seed in 0..10 {
        let scene = Scene::random_urban(&scenes, seed).unwrap();
        let curve = |alpha| {
            let mut config = PipelineConfig::paper();
            config.smoothing.alpha = alpha;
            let mut pipeline = Pipeline::from_scene(&scene, config).unwrap();
            let r = pipeline.run(scenes.start, scenes.goal).unwrap();
            assert!(r.certificate.is_clear(), "seed {seed}, α = {alpha}");
            r.curve
        };
        let gap = curve_gap(&curve(0.0), &curve(1.0));
        if gap > 0.05 {
            moved.push((seed, gap));
        }
    }
    // Measured: on 6 of the 10 by more than 0.05 m (0.12–0.95 m), on 3 more by 2–5 cm.
    assert!(moved.len() >= 5, "α moved the curve on {moved:?} only");
}

#[test]
fn one_round_mends_every_place_the_curve_touches_on_a_long_city_path() {
    // Across the 1 km city the curve at the top of the mobility ladder touches at several
    // corners; each round puts a control point back at every one of them, so the smooth curve
    // certifies within the default budget of rounds.
    let scene = Scene::city(&CityConfig::default(), 0).unwrap();
    let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default()).unwrap();
    let r = pipeline
        .run_without_speed_profile(Point3::new(10.5, 10.5, 5.5), Point3::new(989.5, 989.5, 5.5))
        .unwrap();
    assert_eq!(r.form, PathForm::Smooth);
    assert!(r.refinements > 0);
    let config = pipeline.config();
    let simplified = dastar::planner::simplify(&r.raw, pipeline.grid(), &config.simplify).unwrap();
    let inserted = r.waypoints.len() - simplified.len();
    assert!(
        inserted > r.refinements,
        "{inserted} control points in {} rounds",
        r.refinements
    );
    assert!(r.certificate.is_clear());
    assert_clear_of(&r.samples, scene.obstacles(), config.uav_radius_m);
}
