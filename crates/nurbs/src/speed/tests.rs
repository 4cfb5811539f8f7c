use super::grid::Grid;
use super::socp::{Layout, Program, Units};
use super::trapezoid::trapezoid_speeds;
use super::*;
use crate::NurbsError;
use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

/// Straight line from the origin along `dir` (unit).
struct Line {
    length: f64,
    dir: Vector3<f64>,
}
impl ArcLengthPath for Line {
    fn length(&self) -> f64 {
        self.length
    }
    fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        (Point3::from(self.dir * s), self.dir, Vector3::zeros())
    }
}

/// Horizontal circle arc of radius `r` about the origin, from angle 0 through `angle`.
struct Arc {
    r: f64,
    angle: f64,
}
impl ArcLengthPath for Arc {
    fn length(&self) -> f64 {
        self.r * self.angle
    }
    fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        let th = s / self.r;
        let (sin, cos) = th.sin_cos();
        (
            Point3::new(self.r * cos, self.r * sin, 0.0),
            Vector3::new(-sin, cos, 0.0),
            Vector3::new(-cos, -sin, 0.0) / self.r,
        )
    }
}

/// Helix of radius `r` rising `h` per radian, `turns` full turns.
struct Helix {
    r: f64,
    h: f64,
    turns: f64,
}
impl Helix {
    fn c(&self) -> f64 {
        self.r.hypot(self.h)
    }
}
impl ArcLengthPath for Helix {
    fn length(&self) -> f64 {
        self.c() * std::f64::consts::TAU * self.turns
    }
    fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        let c = self.c();
        let th = s / c;
        let (sin, cos) = th.sin_cos();
        (
            Point3::new(self.r * cos, self.r * sin, self.h * th),
            Vector3::new(-self.r * sin, self.r * cos, self.h) / c,
            Vector3::new(-self.r * cos, -self.r * sin, 0.0) / (c * c),
        )
    }
}

/// An S: a left quarter-turn of radius `r`, a straight of length `r`, a right quarter-turn,
/// tilted out of the horizontal plane to exercise all three axes.
struct SCurve {
    r: f64,
}
impl SCurve {
    fn rotate(v: Vector3<f64>) -> Vector3<f64> {
        nalgebra::Rotation3::from_euler_angles(0.3, 0.2, 0.5) * v
    }
    fn planar(&self, s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let r = self.r;
        let q = std::f64::consts::FRAC_PI_2 * r;
        if s <= q {
            // Left turn about (0, r): starts at the origin heading +x.
            let th = s / r;
            let (sin, cos) = th.sin_cos();
            (
                Vector3::new(r * sin, r - r * cos, 0.0),
                Vector3::new(cos, sin, 0.0),
                Vector3::new(-sin, cos, 0.0) / r,
            )
        } else if s <= q + r {
            // Straight heading +y from (r, r).
            let u = s - q;
            (Vector3::new(r, r + u, 0.0), Vector3::y(), Vector3::zeros())
        } else {
            // Right turn about (2r, 2r): from (r, 2r) heading +y to heading +x.
            let th = (s - q - r) / r;
            let (sin, cos) = th.sin_cos();
            (
                Vector3::new(2.0 * r - r * cos, 2.0 * r + r * sin, 0.0),
                Vector3::new(sin, cos, 0.0),
                Vector3::new(cos, -sin, 0.0) / r,
            )
        }
    }
}
impl ArcLengthPath for SCurve {
    fn length(&self) -> f64 {
        std::f64::consts::PI * self.r + self.r
    }
    fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        let (p, t, n) = self.planar(s);
        (
            Point3::from(Self::rotate(p)),
            Self::rotate(t),
            Self::rotate(n),
        )
    }
}

fn limits(bound: LimitNorm) -> SpeedLimits {
    SpeedLimits {
        bound,
        ..SpeedLimits::default()
    }
}

/// Bang-coast-bang (or bang-bang) time for a straight line from rest to rest.
fn line_time(length: f64, v: f64, a: f64) -> f64 {
    if length >= v * v / a {
        length / v + v / a
    } else {
        2.0 * (length / a).sqrt()
    }
}

/// Every sample within the limits (relative tolerance 1e-3) in the given norm.
fn assert_within(traj: &Trajectory, lim: &SpeedLimits, norm: LimitNorm) {
    assert_within_by(traj, lim, norm, 1e-3);
}

/// Every sample within the limits, up to the relative excess `excess`, in the given norm.
fn assert_within_by(traj: &Trajectory, lim: &SpeedLimits, norm: LimitNorm, excess: f64) {
    let size = |v: &Vector3<f64>| match norm {
        LimitNorm::Euclidean => v.norm(),
        LimitNorm::PerAxis => v.amax(),
    };
    for k in 0..traj.len() {
        let v = size(&traj.velocity[k]);
        let a = size(&traj.acceleration[k]);
        assert!(v <= lim.v_max_mps * (1.0 + excess), "sample {k}: |v| = {v}");
        assert!(
            a <= lim.a_max_mps2 * (1.0 + excess),
            "sample {k}: |a| = {a}"
        );
    }
}

fn assert_rest_to_rest(traj: &Trajectory) {
    assert!(traj.velocity[0].norm() < 1e-9);
    assert!(traj.velocity[traj.len() - 1].norm() < 1e-9);
    assert_relative_eq!(traj.t_s[0], 0.0);
    assert!(traj.t_s.windows(2).all(|w| w[1] > w[0]), "time increases");
}

#[test]
fn absurd_sample_counts_are_refused_before_allocating() {
    // `samples = 2**40` would ask for 8 TiB: with or without a spacing the count is checked
    // before anything is allocated.
    let line = Line {
        length: 5.0,
        dir: Vector3::x(),
    };
    for max_spacing_m in [None, Some(0.75)] {
        for samples in [MAX_GRID_POINTS + 1, 1 << 40, usize::MAX] {
            let limits = SpeedLimits {
                samples,
                max_spacing_m,
                ..SpeedLimits::default()
            };
            for result in [time_optimal(&line, &limits), trapezoidal(&line, &limits)] {
                assert!(
                    matches!(
                        result,
                        Err(NurbsError::InvalidInput {
                            name: "samples",
                            ..
                        })
                    ),
                    "{samples}: {result:?}"
                );
            }
        }
    }
    let at_limit = SpeedLimits {
        samples: 3,
        max_spacing_m: None,
        ..SpeedLimits::default()
    };
    assert!(time_optimal(&line, &at_limit).is_ok());
}

#[test]
fn line_matches_bang_coast_bang() {
    let line = Line {
        length: 20.0,
        dir: Vector3::new(1.0, 2.0, 2.0) / 3.0,
    };
    for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
        let lim = limits(bound);
        // Per axis, the speed along this direction may reach v_max / (2/3).
        let scale = match bound {
            LimitNorm::Euclidean => 1.0,
            LimitNorm::PerAxis => 1.5,
        };
        let expected = line_time(20.0, 5.0 * scale, 2.0 * scale);
        let opt = time_optimal(&line, &lim).unwrap();
        let trap = trapezoidal(&line, &lim).unwrap();
        assert_relative_eq!(opt.duration_s(), expected, max_relative = 0.01);
        assert_rest_to_rest(&opt);
        assert_rest_to_rest(&trap);
        assert_within(&opt, &lim, bound);
        assert_within(&trap, &lim, bound);
        // The line's trapezoid uses the whole budget (κ = 0) in the Euclidean norm.
        if bound == LimitNorm::Euclidean {
            assert_relative_eq!(trap.duration_s(), expected, max_relative = 0.01);
        }
    }
}

#[test]
fn short_line_is_bang_bang() {
    let line = Line {
        length: 4.0,
        dir: Vector3::z(),
    };
    let fine = SpeedLimits {
        samples: 200,
        ..SpeedLimits::default()
    };
    let opt = time_optimal(&line, &fine).unwrap();
    // 2√(L/a) = 2√2 s, peak speed √(L a) = 2√2 m/s < v_max.
    assert_relative_eq!(
        opt.duration_s(),
        line_time(4.0, 5.0, 2.0),
        max_relative = 0.01
    );
    assert_relative_eq!(opt.max_speed_mps(), 8.0_f64.sqrt(), max_relative = 0.01);
}

#[test]
fn arc_respects_limits_in_both_norms() {
    let arc = Arc {
        r: 3.0,
        angle: std::f64::consts::PI,
    };
    for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
        let lim = limits(bound);
        for traj in [
            time_optimal(&arc, &lim).unwrap(),
            trapezoidal(&arc, &lim).unwrap(),
        ] {
            assert_rest_to_rest(&traj);
            assert_within(&traj, &lim, bound);
        }
    }
    // The Euclidean optimum cruises near the curvature speed √(a_max r) = √6 m/s and uses
    // the whole acceleration budget.
    let opt = time_optimal(&arc, &limits(LimitNorm::Euclidean)).unwrap();
    assert_relative_eq!(opt.max_speed_mps(), 6.0_f64.sqrt(), max_relative = 0.02);
    assert_relative_eq!(opt.max_acceleration_mps2(), 2.0, max_relative = 1e-3);
}

#[test]
fn per_axis_is_never_slower_than_euclidean() {
    // The per-axis box contains the Euclidean ball, so its optimum is at least as fast.
    let path = SCurve { r: 4.0 };
    let euclid = time_optimal(&path, &limits(LimitNorm::Euclidean)).unwrap();
    let box_ = time_optimal(&path, &limits(LimitNorm::PerAxis)).unwrap();
    assert!(box_.duration_s() <= euclid.duration_s() * (1.0 + 1e-6));
    assert!(
        box_.duration_s() < euclid.duration_s() * 0.99,
        "strictly, on a tilted S"
    );
}

fn check_never_slower<P: ArcLengthPath>(path: &P) {
    for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
        let lim = limits(bound);
        let opt = time_optimal(path, &lim).unwrap();
        let trap = trapezoidal(path, &lim).unwrap();
        assert!(
            opt.duration_s() <= trap.duration_s() * (1.0 + 1e-6),
            "{bound:?}: optimum {} s, trapezoid {} s",
            opt.duration_s(),
            trap.duration_s()
        );
        assert_rest_to_rest(&opt);
        assert_rest_to_rest(&trap);
        assert_within(&opt, &lim, bound);
        assert_within(&trap, &lim, bound);
    }
}

/// Two 10 m legs joined by a 90° arc of radius 1 cm: a corner far narrower than the grid.
struct Corner;

impl Corner {
    const LEG: f64 = 10.0;
    const R: f64 = 0.01;
    fn arc() -> f64 {
        Self::R * std::f64::consts::FRAC_PI_2
    }
}

impl ArcLengthPath for Corner {
    fn length(&self) -> f64 {
        2.0 * Self::LEG + Self::arc()
    }
    fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        let (leg, r) = (Self::LEG, Self::R);
        if s <= leg {
            (Point3::new(s, 0.0, 0.0), Vector3::x(), Vector3::zeros())
        } else if s <= leg + Self::arc() {
            let a = (s - leg) / r;
            let (sin, cos) = a.sin_cos();
            (
                Point3::new(leg + r * sin, r * (1.0 - cos), 0.0),
                Vector3::new(cos, sin, 0.0),
                Vector3::new(-sin, cos, 0.0) / r,
            )
        } else {
            let y = r + s - leg - Self::arc();
            (Point3::new(leg + r, y, 0.0), Vector3::y(), Vector3::zeros())
        }
    }
    /// Exact: 1/R where the interval meets the arc (sampling could step over it).
    fn max_curvature_over(&self, s0: f64, s1: f64) -> f64 {
        let meets = s1 >= Self::LEG && s0 <= Self::LEG + Self::arc();
        if meets { 1.0 / Self::R } else { 0.0 }
    }
}

#[test]
fn a_corner_narrower_than_the_grid_keeps_the_limits_inside_it() {
    // 22 samples, 0.95 m apart: no grid point falls on the 1.6 cm arc (the nearest are
    // 0.47 m before and after it), where the curvature is 100 m⁻¹.
    let limits = SpeedLimits {
        samples: 22,
        ..SpeedLimits::default()
    };
    let traj = time_optimal(&Corner, &limits).unwrap();
    assert!(
        traj.s_m
            .iter()
            .all(|&s| !(Corner::LEG..=Corner::LEG + Corner::arc()).contains(&s))
    );
    // Sampled densely with the exact timing's speeds (b linear in s), the acceleration on
    // the arc itself stays within the limit.
    let mut on_arc = 0;
    for k in 0..traj.len() - 1 {
        let ds = traj.s_m[k + 1] - traj.s_m[k];
        let (b0, b1) = (
            traj.velocity[k].norm_squared(),
            traj.velocity[k + 1].norm_squared(),
        );
        for j in 0..=400 {
            let sigma = ds * f64::from(j) / 400.0;
            let b = b0 + (b1 - b0) * sigma / ds;
            let (_, t, n) = Corner.frame_at(traj.s_m[k] + sigma);
            let a = n * b + t * ((b1 - b0) / (2.0 * ds));
            on_arc += usize::from(n.norm() > 0.0);
            assert!(
                a.norm() <= limits.a_max_mps2 * (1.0 + 1e-6),
                "|a| = {} at s = {}",
                a.norm(),
                traj.s_m[k] + sigma
            );
            assert!(b.sqrt() <= limits.v_max_mps * (1.0 + 1e-9));
        }
    }
    assert!(on_arc > 0, "the dense samples reach the arc");
    // The profile crawls through the corner, far slower than a straight 20 m.
    let line = Line {
        length: Corner.length(),
        dir: Vector3::x(),
    };
    let straight = time_optimal(&line, &limits).unwrap();
    assert!(traj.duration_s() > straight.duration_s() + 1.0);
}

#[test]
fn default_interval_curvature_finds_an_interior_peak() {
    // A bump of curvature inside the interval, between samples: κ(s) = 1/(1 + 100 (s − c)²).
    struct Bump;
    impl ArcLengthPath for Bump {
        fn length(&self) -> f64 {
            1.0
        }
        fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
            let k = 1.0 / (1.0 + 100.0 * (s - 0.537).powi(2));
            (Point3::new(s, 0.0, 0.0), Vector3::x(), Vector3::y() * k)
        }
    }
    // On an arc of radius 2 followed by a straight, the interval's maximum is 1/2 and lies
    // at its start; on the helix it is constant.
    let arc = Arc { r: 2.0, angle: 1.0 };
    assert_relative_eq!(arc.max_curvature_over(0.5, 1.5), 0.5, max_relative = 1e-12);
    let helix = Helix {
        r: 3.0,
        h: 0.5,
        turns: 1.0,
    };
    let expected = 3.0 / (9.0 + 0.25);
    assert_relative_eq!(
        helix.max_curvature_over(1.0, 2.0),
        expected,
        max_relative = 1e-12
    );
    assert_relative_eq!(Bump.max_curvature_over(0.0, 1.0), 1.0, max_relative = 1e-9);
}

#[test]
fn optimum_never_slower_than_trapezoid() {
    check_never_slower(&Line {
        length: 30.0,
        dir: Vector3::x(),
    });
    check_never_slower(&Arc { r: 3.0, angle: 2.0 });
    check_never_slower(&Helix {
        r: 2.0,
        h: 0.5,
        turns: 1.5,
    });
    check_never_slower(&SCurve { r: 4.0 });
}

#[test]
fn optimum_meets_the_limits_to_rounding() {
    // clarabel stops at a 1e-6 tolerance; the optimum must still not exceed a limit by
    // more than rounding, where the limits bind (the arc and S cruise at full acceleration).
    let helix = Helix {
        r: 2.0,
        h: 0.5,
        turns: 1.5,
    };
    let paths: [&dyn ArcLengthPath; 3] = [&SCurve { r: 4.0 }, &helix, &Arc { r: 3.0, angle: 2.0 }];
    for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
        let lim = limits(bound);
        for path in paths {
            let opt = time_optimal(&path, &lim).unwrap();
            assert_within_by(&opt, &lim, bound, 1e-12);
            assert!(
                opt.max_acceleration_mps2() > 0.99 * lim.a_max_mps2,
                "a limit binds"
            );
        }
    }
}

#[test]
fn enforce_acceleration_scales_only_an_excess_away() {
    let path = SCurve { r: 4.0 };
    for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
        let lim = limits(bound);
        let grid = Grid::new(&path, &lim).unwrap();
        // The trapezoid is on the limits (to rounding); 90 % of it is strictly inside.
        let feasible = trapezoid_speeds(&grid, &lim);
        let inside: Vec<f64> = feasible.iter().map(|b| 0.9 * b).collect();
        let mut same = inside.clone();
        grid.enforce_acceleration(&mut same, &lim);
        assert_eq!(same, inside, "{bound:?}: a feasible profile is left alone");
        // 30 % too fast everywhere: the accelerations exceed a_max by up to 30 %.
        let mut fast: Vec<f64> = feasible.iter().map(|b| 1.3 * b).collect();
        grid.enforce_acceleration(&mut fast, &lim);
        let ratio = fast[1] / feasible[1];
        assert!(ratio < 1.0 + 1e-12, "{bound:?}: scaled back, ratio {ratio}");
        for (f, b) in fast.iter().zip(&feasible) {
            assert_relative_eq!(*f, ratio * b, max_relative = 1e-12);
        }
        let traj = grid.trajectory(&fast).unwrap();
        assert_within_by(&traj, &lim, bound, 1e-12);
        // Scaled back exactly onto the limit, not below it: the worst interval-end
        // acceleration is a_max.
        let size = |g: Vector3<f64>| match bound {
            LimitNorm::Euclidean => g.norm(),
            LimitNorm::PerAxis => g.amax(),
        };
        let worst = (0..grid.intervals())
            .flat_map(|k| {
                let a = (fast[k + 1] - fast[k]) / (2.0 * grid.ds);
                [k, k + 1].map(|j| size(grid.d2[j] * fast[j] + grid.d1[j] * a))
            })
            .fold(0.0, f64::max);
        assert_relative_eq!(worst, lim.a_max_mps2, max_relative = 1e-9);
    }
}

#[test]
fn euclidean_cone_rows_are_the_acceleration_norm() {
    // The 3-row cone ‖R (a, b_j)‖ must equal ‖q'' b_j + q' a‖ for any q', q'' (here not
    // unit, not orthogonal, one tangent zero), at both ends of every interval.
    let d1 = [
        Vector3::new(0.6, 0.0, 0.8),
        Vector3::new(1.0, 2.0, -0.5),
        Vector3::zeros(),
        Vector3::new(-0.3, 0.1, 0.2),
        Vector3::new(0.0, 1.0, 0.0),
    ];
    let d2 = [
        Vector3::new(0.5, -1.0, 0.2),
        Vector3::new(2.0, 4.0, -1.0),
        Vector3::new(0.0, 3.0, 1.0),
        Vector3::new(0.4, 0.7, -2.0),
        Vector3::zeros(),
    ];
    let n = d1.len();
    let grid = Grid {
        ds: 0.7,
        s: (0..n).map(|k| 0.7 * k as f64).collect(),
        p: vec![Point3::origin(); n],
        d1: d1.to_vec(),
        d2: d2.to_vec(),
        b_cap: vec![f64::INFINITY; n],
    };
    let lim = SpeedLimits {
        samples: n,
        ..SpeedLimits::default()
    };
    let layout = Layout { n_int: n - 1 };
    let units = Units::of(&lim);
    let program = Program::build(&grid, &lim, layout, units);
    // Interior b_1..b_3 (in units), arbitrary; c and d play no part in these rows.
    let b = [0.0, 0.9, 0.35, 1.7, 0.0];
    let mut x = vec![0.0; layout.n_var()];
    for k in 1..n - 1 {
        x[layout.b(k).unwrap()] = b[k];
    }
    let mut slack = program.rhs.clone();
    for ((&r, &c), &v) in program.rows.iter().zip(&program.cols).zip(&program.vals) {
        slack[r] -= v * x[c];
    }
    // The velocity cone is empty (infinite caps), so the acceleration cones come first.
    let mut row = 0;
    for k in 0..n - 1 {
        let a = (b[k + 1] - b[k]) / (2.0 * program.ds);
        for j in [k, k + 1] {
            let direct = (program.d2[j] * b[j] + d1[j] * a).norm();
            assert_relative_eq!(slack[row], 1.0);
            let cone = slack[row + 1].hypot(slack[row + 2]);
            assert_relative_eq!(cone, direct, max_relative = 1e-12, epsilon = 1e-12);
            row += 3;
        }
    }
}

#[test]
fn trajectory_is_consistent() {
    // Velocity is the time derivative of position (central differences on a fine grid).
    let path = Helix {
        r: 2.0,
        h: 0.5,
        turns: 1.0,
    };
    let lim = SpeedLimits {
        samples: 400,
        ..SpeedLimits::default()
    };
    let traj = time_optimal(&path, &lim).unwrap();
    let n = traj.len();
    for k in 0..n - 1 {
        // Constant s̈ on an interval: Δs = mean speed × Δt, exactly.
        let mean_speed = 0.5 * (traj.velocity[k].norm() + traj.velocity[k + 1].norm());
        let ds = traj.s_m[k + 1] - traj.s_m[k];
        assert_relative_eq!(
            mean_speed * (traj.t_s[k + 1] - traj.t_s[k]),
            ds,
            max_relative = 1e-9
        );
    }
    // Away from the ends (where speed grows like √s), central differences of position
    // match the velocity.
    for k in 10..n - 10 {
        let dt = traj.t_s[k + 1] - traj.t_s[k - 1];
        let fd = (traj.position[k + 1] - traj.position[k - 1]) / dt;
        let err = (fd - traj.velocity[k]).norm();
        assert!(err < 1e-2 * traj.velocity[k].norm(), "sample {k}: {err}");
    }
    assert_relative_eq!(traj.s_m[traj.len() - 1], path.length());
}

#[test]
fn sample_at_interpolates_and_clamps() {
    let traj = Trajectory {
        t_s: vec![0.0, 1.0, 3.0],
        s_m: vec![0.0, 1.0, 2.0],
        position: vec![
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 2.0, 0.0),
        ],
        velocity: vec![Vector3::zeros(), Vector3::x(), Vector3::y()],
        acceleration: vec![Vector3::x(), Vector3::zeros(), -Vector3::y()],
    };
    assert_eq!(traj.len(), 3);
    assert_relative_eq!(traj.duration_s(), 3.0);
    let (p, v, a) = traj.sample_at(2.0);
    assert_relative_eq!(p, Point3::new(1.0, 1.0, 0.0));
    assert_relative_eq!(v, Vector3::new(0.5, 0.5, 0.0));
    assert_relative_eq!(a, Vector3::new(0.0, -0.5, 0.0));
    let (p, _, _) = traj.sample_at(0.25);
    assert_relative_eq!(p, Point3::new(0.25, 0.0, 0.0));
    // Exactly on a sample.
    assert_relative_eq!(traj.sample_at(1.0).0, Point3::new(1.0, 0.0, 0.0));
    // Clamped.
    assert_eq!(traj.sample_at(-1.0), traj.sample_at(0.0));
    assert_eq!(traj.sample_at(f64::NAN), traj.sample_at(0.0));
    assert_relative_eq!(traj.sample_at(10.0).0, Point3::new(1.0, 2.0, 0.0));
    // Empty.
    let empty = Trajectory::default();
    assert!(empty.is_empty());
    assert_relative_eq!(empty.duration_s(), 0.0);
    assert_eq!(
        empty.sample_at(1.0),
        (Point3::origin(), Vector3::zeros(), Vector3::zeros())
    );
}

fn invalid_name(err: &NurbsError) -> &'static str {
    match err {
        NurbsError::InvalidInput { name, .. } => name,
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

fn both_reject(lim: &SpeedLimits, path: &dyn ArcLengthPath, field: &str) {
    let e1 = time_optimal(&path, lim).unwrap_err();
    let e2 = trapezoidal(&path, lim).unwrap_err();
    assert_eq!(invalid_name(&e1), field);
    assert_eq!(invalid_name(&e2), field);
}

fn unit_line() -> Line {
    Line {
        length: 10.0,
        dir: Vector3::x(),
    }
}

#[test]
fn default_limits_are_valid() {
    let lim = SpeedLimits::default();
    lim.validate().unwrap();
    assert_relative_eq!(lim.v_max_mps, 5.0);
    assert_eq!(lim.bound, LimitNorm::Euclidean);
}

#[test]
fn rejects_non_positive_v_max() {
    for v in [0.0, -1.0] {
        let lim = SpeedLimits {
            v_max_mps: v,
            ..SpeedLimits::default()
        };
        both_reject(&lim, &unit_line(), "v_max_mps");
    }
}

#[test]
fn rejects_non_positive_a_max() {
    for a in [0.0, -2.0] {
        let lim = SpeedLimits {
            a_max_mps2: a,
            ..SpeedLimits::default()
        };
        both_reject(&lim, &unit_line(), "a_max_mps2");
    }
}

#[test]
fn rejects_non_finite_limits() {
    for x in [f64::NAN, f64::INFINITY] {
        let lim = SpeedLimits {
            v_max_mps: x,
            ..SpeedLimits::default()
        };
        both_reject(&lim, &unit_line(), "v_max_mps");
        let lim = SpeedLimits {
            a_max_mps2: x,
            ..SpeedLimits::default()
        };
        both_reject(&lim, &unit_line(), "a_max_mps2");
    }
}

#[test]
fn rejects_too_few_samples() {
    for samples in [0, 1, 2] {
        let lim = SpeedLimits {
            samples,
            ..SpeedLimits::default()
        };
        both_reject(&lim, &unit_line(), "samples");
        let msg = lim.validate().unwrap_err().to_string();
        assert!(msg.contains(&samples.to_string()), "{msg}");
    }
    // Three is enough.
    let lim = SpeedLimits {
        samples: 3,
        ..SpeedLimits::default()
    };
    assert!(time_optimal(&unit_line(), &lim).unwrap().duration_s() > 0.0);
}

#[test]
fn long_paths_get_grid_points_at_most_max_spacing_apart() {
    let lim = SpeedLimits {
        max_spacing_m: Some(1.0),
        ..SpeedLimits::default()
    }; // 80 samples, at most 1 m apart
    assert_eq!(lim.grid_points(20.0).unwrap(), 80);
    assert_eq!(lim.grid_points(79.0).unwrap(), 80);
    assert_eq!(lim.grid_points(500.0).unwrap(), 501);
    assert_eq!(lim.grid_points(500.5).unwrap(), 502);
    let fixed = SpeedLimits {
        max_spacing_m: None,
        ..lim
    };
    assert_eq!(fixed.grid_points(500.0).unwrap(), 80);
    // The profile's samples really are that far apart.
    let line = Line {
        length: 300.0,
        dir: Vector3::x(),
    };
    let traj = time_optimal(&line, &lim).unwrap();
    assert_eq!(traj.len(), 301);
    assert!(traj.s_m.windows(2).all(|w| w[1] - w[0] <= 1.0 + 1e-9));
}

#[test]
fn rejects_bad_max_spacing() {
    for spacing in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let lim = SpeedLimits {
            max_spacing_m: Some(spacing),
            ..SpeedLimits::default()
        };
        both_reject(&lim, &unit_line(), "max_spacing_m");
    }
    // So fine that the grid would be absurd: refused before anything is allocated.
    let lim = SpeedLimits {
        max_spacing_m: Some(1e-9),
        ..SpeedLimits::default()
    };
    let err = time_optimal(&unit_line(), &lim).unwrap_err();
    assert_eq!(invalid_name(&err), "max_spacing_m");
    assert!(err.to_string().contains("1000000"), "{err}");
}

#[test]
fn rejects_zero_length_path() {
    for length in [0.0, -1.0, f64::NAN] {
        let line = Line {
            length,
            dir: Vector3::x(),
        };
        both_reject(&SpeedLimits::default(), &line, "path");
    }
}

#[test]
fn rejects_non_finite_frame() {
    let line = Line {
        length: 1.0,
        dir: Vector3::new(f64::NAN, 0.0, 0.0),
    };
    both_reject(&SpeedLimits::default(), &line, "path");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn line_time_matches_analytic(
        length in 0.5..100.0_f64, v in 0.5..10.0_f64, a in 0.5..5.0_f64,
    ) {
        let lim = SpeedLimits { v_max_mps: v, a_max_mps2: a, samples: 200, ..SpeedLimits::default() };
        let line = Line { length, dir: Vector3::y() };
        let opt = time_optimal(&line, &lim).unwrap();
        let expected = line_time(length, v, a);
        prop_assert!((opt.duration_s() - expected).abs() <= 0.02 * expected);
    }

    #[test]
    fn arcs_respect_limits_and_beat_trapezoid(
        r in 0.5..20.0_f64, angle in 0.1..6.0_f64, per_axis in any::<bool>(),
    ) {
        let bound = if per_axis { LimitNorm::PerAxis } else { LimitNorm::Euclidean };
        let lim = limits(bound);
        let arc = Arc { r, angle };
        let opt = time_optimal(&arc, &lim).unwrap();
        let trap = trapezoidal(&arc, &lim).unwrap();
        prop_assert!(opt.duration_s() <= trap.duration_s() * (1.0 + 1e-6));
        assert_within(&opt, &lim, bound);
        assert_within(&trap, &lim, bound);
    }
}
