//! Guidance: from a reference and the vehicle's position to a velocity command.
//!
//! - [`TripletFollower`]: the paper's §3.2, Eq. 9–10 (previous / current / next waypoint).
//! - [`TrajectoryFollower`]: ours, for a [`TimedReference`]: position and velocity feed-forward.
use nalgebra::{Point3, Vector3};

use crate::check::{non_negative, positive};
use crate::reference::{validate_per_waypoint, validate_points, validate_reach};
use crate::{ReferenceSample, Result, TimedReference};

/// What a follower asks of the velocity controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowerCommand {
    /// Velocity command, ENU, m/s.
    pub velocity_mps: Vector3<f64>,
    /// Acceleration feed-forward, ENU, m/s² (zero for the triplet follower).
    pub acceleration_mps2: Vector3<f64>,
}

/// `v` shortened to norm `max` if it is longer (direction kept); the paper's `v_final`, whose
/// printed case split reads `≤` in both cases (DESIGN decision 9: clamp by norm).
pub fn clamp_norm(v: Vector3<f64>, max: f64) -> Vector3<f64> {
    let norm = v.norm();
    if norm > max && norm > 0.0 {
        v * (max / norm)
    } else {
        v
    }
}

/// Eq. 9 of the paper, literally: `w_cur = max(0.5, 1 − D_cur/r_reach)`, `w_next = 1 − w_cur`.
///
/// Read literally, `w_cur` is 1 at the waypoint, falls to 0.5 at `D_cur = r_reach/2` and stays
/// 0.5 beyond. Since the follower advances as soon as `D_cur < r_reach`, the current waypoint's
/// weight is 0.5 whenever it matters, and the command aims at the midpoint of the current and
/// next waypoints. (The paper's prose says the next waypoint's weight grows as the vehicle
/// approaches; the formula makes it shrink inside `r_reach/2`. We implement the formula.)
///
/// # Example
/// ```
/// use dastar_quadsim::triplet_weights;
///
/// assert_eq!(triplet_weights(0.0, 2.0), (1.0, 0.0));
/// assert_eq!(triplet_weights(0.5, 2.0), (0.75, 0.25));
/// assert_eq!(triplet_weights(1.0, 2.0), (0.5, 0.5));
/// assert_eq!(triplet_weights(10.0, 2.0), (0.5, 0.5));
/// ```
pub fn triplet_weights(distance_m: f64, r_reach_m: f64) -> (f64, f64) {
    let w_cur = (1.0 - distance_m / r_reach_m).max(0.5);
    (w_cur, 1.0 - w_cur)
}

/// Gains of the [`TripletFollower`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TripletConfig {
    /// Waypoint reach radius `r_reach`, m: the current waypoint counts as reached inside it.
    pub r_reach_m: f64,
    /// Speed limit `v_max` on the blended command, m/s.
    pub v_max_mps: f64,
    /// Position gain `Kp_pos`, 1/s: `v = Kp_pos·(p_waypoint − p)`.
    pub kp_pos: f64,
    /// Ours: also advance once the vehicle is within `r_reach` of its *aim point*
    /// `w_cur·cur + w_next·next`, where Eq. 10 (`v = Kp_pos·(aim − p)`) is taking it. Read
    /// literally, Eq. 9 puts the aim at the midpoint of the current and next waypoints whenever
    /// `D_cur ≥ r_reach/2`, so with waypoints more than `2·r_reach` apart the vehicle would
    /// settle at the midpoint, outside `r_reach` of both, forever. On a dense path (spacing
    /// under `r_reach`, like the raw A* path at 1 m) the `r_reach` rule fires first and this
    /// changes nothing.
    pub advance_near_aim: bool,
}

impl Default for TripletConfig {
    /// The paper's Table 3: `r_reach_m = 2`, `v_max_mps = 5`, `kp_pos = 0.7`; and
    /// `advance_near_aim = true` (ours, see the field).
    fn default() -> Self {
        Self {
            r_reach_m: 2.0,
            v_max_mps: 5.0,
            kp_pos: 0.7,
            advance_near_aim: true,
        }
    }
}

impl TripletConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the field when one is not finite and positive.
    ///
    /// [`SimError::InvalidInput`]: crate::SimError::InvalidInput
    pub fn validate(&self) -> Result<()> {
        positive("r_reach_m", self.r_reach_m)?;
        positive("v_max_mps", self.v_max_mps)?;
        positive("kp_pos", self.kp_pos)
    }
}

/// The paper's triplet waypoint follower (§3.2, Eq. 9–10).
///
/// With `cur` and `next` the current and next waypoints (`next = cur` on the last one) and
/// `D_cur = |cur − p|`:
///
/// ```text
/// v_cur  = Kp_pos·(cur − p)          v_next = Kp_pos·(next − p)
/// w_cur  = max(0.5, 1 − D_cur/r_reach),   w_next = 1 − w_cur           (Eq. 9)
/// v      = w_cur·v_cur + w_next·v_next                                   (Eq. 10)
/// v_final = v, shortened to |v_final| = v_max if longer
/// ```
///
/// Before computing the command, the follower advances past every waypoint within `r_reach`
/// (and, with [`TripletConfig::advance_near_aim`], past a waypoint once the vehicle is within
/// `r_reach` of the point Eq. 10 steers it to), never beyond the last: there it converges on
/// the final point.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use dastar_quadsim::{TripletConfig, TripletFollower};
/// use nalgebra::{Point3, Vector3};
///
/// let waypoints = vec![Point3::origin(), Point3::new(10.0, 0.0, 0.0), Point3::new(10.0, 10.0, 0.0)];
/// let mut follower = TripletFollower::new(waypoints, TripletConfig::default())?;
/// // At the start, inside r_reach of waypoint 0: advance to waypoint 1. Far from it, the weights
/// // are 0.5 / 0.5: the blend 0.7·((10, 0, 0) + (10, 10, 0))/2 = (7, 3.5, 0) m/s is longer
/// // than 5 m/s and is clamped to 5 m/s, direction kept.
/// let v = follower.velocity_command(Point3::origin());
/// assert_eq!(follower.current_index(), 1);
/// assert_relative_eq!(v, Vector3::new(2.0, 1.0, 0.0).normalize() * 5.0, epsilon = 1e-12);
/// # Ok::<(), dastar_quadsim::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TripletFollower {
    waypoints: Vec<Point3<f64>>,
    /// Per-waypoint reach radii, each at most `config.r_reach_m` (`None`: `r_reach_m` for all).
    reach_m: Option<Vec<f64>>,
    /// Per-waypoint speed limits, each at most `config.v_max_mps` (`None`: `v_max_mps` for all).
    speed_mps: Option<Vec<f64>>,
    current: usize,
    config: TripletConfig,
}

impl TripletFollower {
    /// A follower on `waypoints` (ENU), starting with waypoint 0 as the current one.
    ///
    /// # Errors
    /// [`SimError::EmptyInput`] / [`SimError::NonFinite`] for no or non-finite waypoints;
    /// as [`TripletConfig::validate`].
    ///
    /// [`SimError::EmptyInput`]: crate::SimError::EmptyInput
    /// [`SimError::NonFinite`]: crate::SimError::NonFinite
    pub fn new(waypoints: Vec<Point3<f64>>, config: TripletConfig) -> Result<Self> {
        validate_points("waypoints", &waypoints)?;
        config.validate()?;
        Ok(Self {
            waypoints,
            reach_m: None,
            speed_mps: None,
            current: 0,
            config,
        })
    }

    /// A follower whose reach radius `r_reach` is `reach_m[i]` (capped at
    /// `config.r_reach_m`) while waypoint `i` is the current one: Eq. 9–10 unchanged, with a
    /// radius per waypoint. A smaller radius makes the follower advance later and aim closer, so
    /// it cuts corners less (and flies slower) where the caller shrinks it, for example near
    /// obstacles.
    ///
    /// # Errors
    /// As [`new`](Self::new); [`SimError::LengthMismatch`] when `reach_m` and `waypoints`
    /// differ in length; [`SimError::InvalidInput`] (`reach_m`) for a radius that is not
    /// finite and positive.
    ///
    /// [`SimError::LengthMismatch`]: crate::SimError::LengthMismatch
    /// [`SimError::InvalidInput`]: crate::SimError::InvalidInput
    pub fn with_reach(
        waypoints: Vec<Point3<f64>>,
        reach_m: Vec<f64>,
        config: TripletConfig,
    ) -> Result<Self> {
        validate_reach(&waypoints, &reach_m)?;
        let cap = config.r_reach_m;
        let mut follower = Self::new(waypoints, config)?;
        follower.reach_m = Some(reach_m.into_iter().map(|r| r.min(cap)).collect());
        Ok(follower)
    }

    /// The follower with a speed limit per waypoint (ours, not the paper's: the `dastar`
    /// facade's slack supervisor slows the vehicle where its swing off the path would not fit
    /// in the room it has). While waypoint `i` is current, the Eq. 10 command's component
    /// *along the path* (towards the next waypoint) is shortened to `speed_mps[i]`; its
    /// component across the path, the pull back towards it, is kept; then `v_final` is clamped
    /// at `v_max` as before. Eq. 9–10 are unchanged. Limiting the whole command by norm instead
    /// would shorten that pull as well and let the vehicle drift further off the path the
    /// slower it is asked to go (measured: a strong norm limit flew 17 cm closer to a
    /// building on a paper scene). A limit of `v_max` or more changes nothing.
    ///
    /// # Errors
    /// [`SimError::LengthMismatch`] when `speed_mps` and the waypoints differ in length;
    /// [`SimError::InvalidInput`] (`speed_mps`) for a limit that is not positive (infinity:
    /// no limit but `v_max`).
    ///
    /// [`SimError::LengthMismatch`]: crate::SimError::LengthMismatch
    /// [`SimError::InvalidInput`]: crate::SimError::InvalidInput
    pub fn with_speed_limits(mut self, speed_mps: Vec<f64>) -> Result<Self> {
        validate_per_waypoint("speed_mps", &self.waypoints, &speed_mps, true)?;
        let cap = self.config.v_max_mps;
        self.speed_mps = Some(speed_mps.into_iter().map(|v| v.min(cap)).collect());
        Ok(self)
    }

    /// The speed limit while waypoint `i` is current, m/s.
    pub fn speed_limit(&self, i: usize) -> f64 {
        self.speed_mps
            .as_ref()
            .and_then(|v| v.get(i).copied())
            .unwrap_or(self.config.v_max_mps)
    }

    /// The reach radius while waypoint `i` is current, m.
    pub fn reach_radius(&self, i: usize) -> f64 {
        self.reach_m
            .as_ref()
            .and_then(|r| r.get(i).copied())
            .unwrap_or(self.config.r_reach_m)
    }

    /// The waypoints.
    pub fn waypoints(&self) -> &[Point3<f64>] {
        &self.waypoints
    }

    /// The configuration.
    pub fn config(&self) -> &TripletConfig {
        &self.config
    }

    /// Index of the current waypoint.
    pub fn current_index(&self) -> usize {
        self.current
    }

    /// Whether the current waypoint is the last one.
    pub fn on_last_waypoint(&self) -> bool {
        self.current + 1 >= self.waypoints.len()
    }

    /// The previous, current and next waypoints (the previous is the current at the start, the
    /// next is the current at the end).
    pub fn triplet(&self) -> [Point3<f64>; 3] {
        let last = self.waypoints.len() - 1;
        [
            self.waypoints[self.current.saturating_sub(1)],
            self.waypoints[self.current],
            self.waypoints[(self.current + 1).min(last)],
        ]
    }

    /// Advances past reached waypoints, then returns the velocity command (ENU, m/s) at
    /// `position` (Eq. 9–10, norm-clamped at `v_max`).
    pub fn velocity_command(&mut self, position: Point3<f64>) -> Vector3<f64> {
        let c = self.config;
        let last = self.waypoints.len() - 1;
        let (waypoints, reach_m) = (&self.waypoints, self.reach_m.as_deref());
        let reach = |i: usize| reach_m.map_or(c.r_reach_m, |r| r[i]);
        let aim = |current: usize| {
            let cur = waypoints[current];
            let next = waypoints[(current + 1).min(last)];
            let (_, w_next) = triplet_weights((cur - position).norm(), reach(current));
            // w_cur·cur + w_next·next, with w_cur + w_next = 1.
            cur + (next - cur) * w_next
        };
        while self.current < last {
            let r_reach = reach(self.current);
            let reached = (waypoints[self.current] - position).norm() < r_reach;
            let near_aim = c.advance_near_aim && (aim(self.current) - position).norm() < r_reach;
            if reached || near_aim {
                self.current += 1;
            } else {
                break;
            }
        }
        // Eq. 10: w_cur·Kp·(cur − p) + w_next·Kp·(next − p) = Kp·(aim − p).
        let v = (aim(self.current) - position) * c.kp_pos;
        // A limit at `v_max` (none, capped) leaves the paper's clamp alone.
        let v = match self.speed_mps.as_deref() {
            Some(limits) if limits[self.current] < c.v_max_mps => {
                limit_along(v, self.path_direction(), limits[self.current])
            }
            _ => v,
        };
        clamp_norm(v, c.v_max_mps)
    }

    /// The path's direction at the current waypoint: towards the next one (from the previous
    /// one on the last waypoint); zero where the waypoints coincide.
    fn path_direction(&self) -> Vector3<f64> {
        let [prev, cur, next] = self.triplet();
        let d = if next == cur { cur - prev } else { next - cur };
        d.try_normalize(0.0).unwrap_or_else(Vector3::zeros)
    }

    /// [`velocity_command`](Self::velocity_command) as a [`FollowerCommand`] (no acceleration
    /// feed-forward).
    pub fn command(&mut self, position: Point3<f64>) -> FollowerCommand {
        FollowerCommand {
            velocity_mps: self.velocity_command(position),
            acceleration_mps2: Vector3::zeros(),
        }
    }
}

/// `v` with its component along the unit `direction` shortened to `limit` if longer; the rest
/// of `v` (the pull back towards the path) is kept. With a zero `direction`, `v` shortened to
/// `limit` by norm.
fn limit_along(v: Vector3<f64>, direction: Vector3<f64>, limit: f64) -> Vector3<f64> {
    if direction == Vector3::zeros() {
        return clamp_norm(v, limit);
    }
    let along = v.dot(&direction);
    if along > limit {
        v - direction * (along - limit)
    } else {
        v
    }
}

/// The acceleration feed-forward for a velocity command `unclamped` that the speed limit
/// shortened to `clamped` (unchanged when it was not shortened).
///
/// Shortened by `λ = |clamped| / |unclamped|`, the command follows the reference slowed down by
/// `λ`, whose turning (perpendicular) acceleration is `λ²` times the reference's. Its tangential
/// part is kept only where it slows the vehicle down: at the limit, speeding up further is what
/// the clamp forbids, and feeding it forward would push the vehicle past `v_max`.
fn clamped_feedforward(
    acceleration: Vector3<f64>,
    unclamped: Vector3<f64>,
    clamped: Vector3<f64>,
) -> Vector3<f64> {
    let (full, short) = (unclamped.norm(), clamped.norm());
    if short >= full || short <= 0.0 || full.is_nan() {
        return acceleration;
    }
    let lambda = short / full;
    let direction = clamped / short;
    let along = acceleration.dot(&direction);
    let across = acceleration - direction * along;
    (across + direction * along.min(0.0)) * (lambda * lambda)
}

/// Gains of the [`TrajectoryFollower`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryConfig {
    /// Position gain, 1/s: `v_cmd = v_ref + kp_pos·(p_ref − p)`.
    pub kp_pos: f64,
    /// Speed limit on the velocity command, m/s.
    pub v_max_mps: f64,
    /// Whether to pass the reference's acceleration to the velocity PID as feed-forward.
    pub acceleration_feedforward: bool,
}

impl Default for TrajectoryConfig {
    /// Ours:
    /// - `kp_pos = 2.0` 1/s: position-error time constant 0.5 s, below the velocity loop's
    ///   bandwidth (3 rad/s, [`PidGains::default`](crate::PidGains::default)).
    /// - `v_max_mps = 8.0`: above the paper's 5 m/s cruise so feed-forward plus correction is
    ///   not clipped while catching up.
    /// - `acceleration_feedforward = true`.
    fn default() -> Self {
        Self {
            kp_pos: 2.0,
            v_max_mps: 8.0,
            acceleration_feedforward: true,
        }
    }
}

impl TrajectoryConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the field when `kp_pos` is negative or not finite, or
    /// `v_max_mps` not finite and positive.
    ///
    /// [`SimError::InvalidInput`]: crate::SimError::InvalidInput
    pub fn validate(&self) -> Result<()> {
        non_negative("kp_pos", self.kp_pos)?;
        positive("v_max_mps", self.v_max_mps)
    }
}

/// Tracks a [`TimedReference`]: `v_cmd = v_ref(t) + kp_pos·(p_ref(t) − p)`, norm-clamped at
/// `v_max`, with `a_ref(t)` as acceleration feed-forward (when the clamp shortens the command by
/// `λ`: its turning part scaled by `λ²` and no tangential speeding up, so the feed-forward does
/// not undo the speed limit).
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use dastar_quadsim::{TimedReference, TrajectoryConfig, TrajectoryFollower};
/// use nalgebra::{Point3, Vector3};
///
/// let reference = TimedReference::new(
///     vec![0.0, 10.0],
///     vec![Point3::origin(), Point3::new(10.0, 0.0, 0.0)],
///     vec![Vector3::x(), Vector3::x()],
/// )?;
/// let mut follower = TrajectoryFollower::new(&reference, TrajectoryConfig::default())?;
/// // At t = 5 s the reference is at x = 5 moving at 1 m/s; the vehicle is 0.1 m behind.
/// let command = follower.command(5.0, Point3::new(4.9, 0.0, 0.0));
/// assert_relative_eq!(command.velocity_mps, Vector3::new(1.2, 0.0, 0.0), epsilon = 1e-12);
/// # Ok::<(), dastar_quadsim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct TrajectoryFollower<'a> {
    reference: &'a TimedReference,
    cursor: usize,
    config: TrajectoryConfig,
}

impl<'a> TrajectoryFollower<'a> {
    /// A follower on `reference`.
    ///
    /// # Errors
    /// As [`TimedReference::validate`] and [`TrajectoryConfig::validate`].
    pub fn new(reference: &'a TimedReference, config: TrajectoryConfig) -> Result<Self> {
        reference.validate()?;
        config.validate()?;
        Ok(Self {
            reference,
            cursor: 0,
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TrajectoryConfig {
        &self.config
    }

    /// The command at time `t_s` (seconds on the reference's clock) for the vehicle at
    /// `position`. O(1) amortised for non-decreasing times.
    pub fn command(&mut self, t_s: f64, position: Point3<f64>) -> FollowerCommand {
        self.command_and_sample(t_s, position).0
    }

    /// The reference followed.
    pub fn reference(&self) -> &'a TimedReference {
        self.reference
    }

    /// The command, the reference sample it came from, and the interval index of the sample.
    pub(crate) fn command_and_sample(
        &mut self,
        t_s: f64,
        position: Point3<f64>,
    ) -> (FollowerCommand, ReferenceSample, usize) {
        let sample = self.reference.sample(t_s, &mut self.cursor);
        let velocity = sample.velocity + (sample.position - position) * self.config.kp_pos;
        let clamped = clamp_norm(velocity, self.config.v_max_mps);
        let command = FollowerCommand {
            velocity_mps: clamped,
            acceleration_mps2: if self.config.acceleration_feedforward {
                clamped_feedforward(sample.acceleration, velocity, clamped)
            } else {
                Vector3::zeros()
            },
        };
        (command, sample, self.cursor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SimError;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn weights_follow_eq_9_literally() {
        let r = 2.0;
        // At the waypoint: all weight on it.
        assert_eq!(triplet_weights(0.0, r), (1.0, 0.0));
        // Linear in between…
        let (w_cur, w_next) = triplet_weights(0.4, r);
        assert_relative_eq!(w_cur, 0.8);
        assert_relative_eq!(w_next, 0.2);
        // …0.5 from r_reach/2 on, whatever the distance.
        for d in [1.0, 1.5, 2.0, 3.0, 100.0] {
            assert_eq!(triplet_weights(d, r), (0.5, 0.5));
        }
    }

    proptest! {
        #[test]
        fn weights_sum_to_one_and_w_cur_at_least_half(d in 0.0..50.0f64, r in 0.1..10.0f64) {
            let (w_cur, w_next) = triplet_weights(d, r);
            prop_assert!((w_cur + w_next - 1.0).abs() < 1e-15);
            prop_assert!((0.5..=1.0).contains(&w_cur));
        }

        #[test]
        fn clamp_keeps_direction_and_bounds_norm(x in -20.0..20.0f64, y in -20.0..20.0f64, z in -20.0..20.0f64, max in 0.1..10.0f64) {
            let v = Vector3::new(x, y, z);
            let c = clamp_norm(v, max);
            prop_assert!(c.norm() <= max + 1e-12);
            if v.norm() <= max {
                prop_assert_eq!(c, v);
            } else {
                prop_assert!((c.normalize() - v.normalize()).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn norm_clamp_not_per_axis() {
        // A per-axis clamp would give (5, 5, 0), 7.07 m/s.
        let c = clamp_norm(Vector3::new(10.0, 10.0, 0.0), 5.0);
        assert_relative_eq!(c.norm(), 5.0);
        assert_relative_eq!(c.x, c.y);
    }

    #[test]
    fn follower_blends_current_and_next() {
        let waypoints = vec![
            Point3::origin(),
            Point3::new(3.0, 0.0, 0.0),
            Point3::new(3.0, 3.0, 0.0),
        ];
        let mut f = TripletFollower::new(waypoints, TripletConfig::default()).unwrap();
        let p = Point3::new(0.0, 0.0, 0.0);
        let v = f.velocity_command(p);
        assert_eq!(f.current_index(), 1);
        // D_cur = 3 ≥ r/2: 0.5/0.5, aim at the midpoint (3, 1.5, 0), gain 0.7.
        assert_relative_eq!(v, Vector3::new(2.1, 1.05, 0.0), epsilon = 1e-12);
        // Close to waypoint 1 but outside r_reach… is impossible here (r_reach = 2, D < 1 inside):
        // inside r_reach it advances to the last waypoint and converges on it.
        let v = f.velocity_command(Point3::new(2.5, 0.0, 0.0));
        assert_eq!(f.current_index(), 2);
        assert!(f.on_last_waypoint());
        assert_relative_eq!(v, Vector3::new(0.5, 3.0, 0.0) * 0.7, epsilon = 1e-12);
        // At the last waypoint the command vanishes.
        assert_relative_eq!(
            f.velocity_command(Point3::new(3.0, 3.0, 0.0)),
            Vector3::zeros()
        );
        assert_eq!(
            f.triplet(),
            [
                Point3::new(3.0, 0.0, 0.0),
                Point3::new(3.0, 3.0, 0.0),
                Point3::new(3.0, 3.0, 0.0)
            ]
        );
    }

    #[test]
    fn aim_rule_only_matters_for_sparse_waypoints() {
        let sparse = vec![
            Point3::origin(),
            Point3::new(20.0, 0.0, 0.0),
            Point3::new(20.0, 20.0, 0.0),
        ];
        // At the midpoint of waypoints 1 and 2, 10 m from each: the literal rule stays on 1.
        let at_mid = Point3::new(20.0, 10.0, 0.0);
        let literal = TripletConfig {
            advance_near_aim: false,
            ..TripletConfig::default()
        };
        let mut f = TripletFollower::new(sparse.clone(), literal).unwrap();
        f.velocity_command(Point3::new(1.0, 0.0, 0.0));
        assert_relative_eq!(
            f.velocity_command(at_mid),
            Vector3::zeros(),
            epsilon = 1e-12
        );
        assert_eq!(f.current_index(), 1, "stuck at the midpoint");
        let mut f = TripletFollower::new(sparse.clone(), TripletConfig::default()).unwrap();
        f.velocity_command(Point3::new(1.0, 0.0, 0.0));
        f.velocity_command(Point3::new(20.0, 7.0, 0.0));
        assert_eq!(f.current_index(), 1, "3 m from the aim point");
        f.velocity_command(Point3::new(20.0, 8.5, 0.0));
        assert_eq!(f.current_index(), 2, "1.5 m from the aim point");
        // A dense path: the aim rule never fires before the r_reach rule.
        let dense: Vec<Point3<f64>> = (0..50)
            .map(|i| Point3::new(f64::from(i), 0.0, 0.0))
            .collect();
        let mut with = TripletFollower::new(dense.clone(), TripletConfig::default()).unwrap();
        let mut without = TripletFollower::new(dense, literal).unwrap();
        for k in 0..400 {
            let p = Point3::new(0.1 * f64::from(k), 0.3, 0.0);
            assert_eq!(with.velocity_command(p), without.velocity_command(p));
            assert_eq!(with.current_index(), without.current_index());
        }
    }

    #[test]
    fn clamped_command_scales_the_feedforward() {
        // 10 m/s along x, accelerating at 2 m/s² sideways; the follower is limited to 5 m/s.
        let reference = TimedReference::new(
            vec![0.0, 1.0, 2.0],
            vec![
                Point3::origin(),
                Point3::new(10.0, 1.0, 0.0),
                Point3::new(20.0, 4.0, 0.0),
            ],
            vec![
                Vector3::new(10.0, 0.0, 0.0),
                Vector3::new(10.0, 2.0, 0.0),
                Vector3::new(10.0, 4.0, 0.0),
            ],
        )
        .unwrap();
        let config = TrajectoryConfig {
            kp_pos: 0.0,
            v_max_mps: 5.0,
            acceleration_feedforward: true,
        };
        let mut follower = TrajectoryFollower::new(&reference, config).unwrap();
        let (command, sample, _) = follower.command_and_sample(1.0, Point3::new(10.0, 1.0, 0.0));
        let lambda = 5.0 / sample.velocity.norm();
        assert_relative_eq!(command.velocity_mps.norm(), 5.0, epsilon = 1e-12);
        // The turning part scaled by λ², the speeding-up part (along the command) removed.
        let u = command.velocity_mps.normalize();
        let across = sample.acceleration - u * sample.acceleration.dot(&u);
        assert!(
            sample.acceleration.dot(&u) > 0.0,
            "the reference speeds up here"
        );
        assert_relative_eq!(
            command.acceleration_mps2,
            across * (lambda * lambda),
            epsilon = 1e-12
        );
        assert!(command.acceleration_mps2.dot(&u).abs() < 1e-12);
        // Within the limit the feed-forward passes unchanged.
        let mut free = TrajectoryFollower::new(
            &reference,
            TrajectoryConfig {
                v_max_mps: 50.0,
                ..config
            },
        )
        .unwrap();
        let (command, sample, _) = free.command_and_sample(1.0, Point3::new(10.0, 1.0, 0.0));
        assert_relative_eq!(
            command.acceleration_mps2,
            sample.acceleration,
            epsilon = 1e-12
        );
        assert!(
            sample.acceleration.norm() > 1.0,
            "the reference accelerates"
        );
    }

    #[test]
    fn speed_limits_slow_only_the_progress_along_the_path() {
        let waypoints = vec![
            Point3::origin(),
            Point3::new(10.0, 0.0, 0.0),
            Point3::new(20.0, 0.0, 0.0),
        ];
        let config = TripletConfig::default();
        let mut plain = TripletFollower::new(waypoints.clone(), config).unwrap();
        let mut slow = TripletFollower::new(waypoints.clone(), config)
            .unwrap()
            .with_speed_limits(vec![f64::INFINITY, 1.5, 9.0])
            .unwrap();
        assert_relative_eq!(slow.speed_limit(0), 5.0); // infinity: v_max
        assert_relative_eq!(slow.speed_limit(2), 5.0); // capped at v_max
        // Far from waypoint 1 (its limit 1.5 m/s): Eq. 10 asks for 0.7·((15, 0) − (1, 0.5)) =
        // (9.8, −0.35) m/s. Plain: that clamped to 5 m/s by norm. Limited: 1.5 m/s along the
        // path (+x), the pull back towards it (−0.35 m/s) kept.
        let p = Point3::new(1.0, 0.5, 0.0);
        let (a, b) = (plain.velocity_command(p), slow.velocity_command(p));
        assert_eq!((plain.current_index(), slow.current_index()), (1, 1));
        assert_relative_eq!(
            a,
            Vector3::new(9.8, -0.35, 0.0).normalize() * 5.0,
            epsilon = 1e-12
        );
        assert_relative_eq!(b, Vector3::new(1.5, -0.35, 0.0), epsilon = 1e-12);
        // Further off the path: the whole pull back, 0.7 · 1.5 m/s, where the norm clamp of
        // the plain follower shortens it.
        let p = Point3::new(1.0, 1.5, 0.0);
        let (a, b) = (plain.velocity_command(p), slow.velocity_command(p));
        assert_relative_eq!(b, Vector3::new(1.5, -1.05, 0.0), epsilon = 1e-12);
        assert!(a.y.abs() < 0.6);
        // Past waypoint 1, on the last one (its limit capped at v_max): identical commands.
        let p = Point3::new(11.0, 0.1, 0.0);
        let (a, b) = (plain.velocity_command(p), slow.velocity_command(p));
        assert_eq!(slow.current_index(), 2);
        assert_eq!(a, b);
        assert_relative_eq!(b.norm(), 5.0, epsilon = 1e-12);
    }

    #[test]
    fn rejects_bad_speed_limits() {
        let w = vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)];
        let f = TripletFollower::new(w, TripletConfig::default()).unwrap();
        assert!(matches!(
            f.clone().with_speed_limits(vec![1.0]),
            Err(SimError::LengthMismatch {
                name: "speed_mps",
                expected: 2,
                found: 1
            })
        ));
        for bad in [0.0, -1.0, f64::NAN, f64::NEG_INFINITY] {
            assert!(matches!(
                f.clone().with_speed_limits(vec![1.0, bad]),
                Err(SimError::InvalidInput {
                    name: "speed_mps",
                    ..
                })
            ));
        }
    }

    #[test]
    fn rejects_empty_waypoints() {
        assert!(matches!(
            TripletFollower::new(vec![], TripletConfig::default()),
            Err(SimError::EmptyInput { name: "waypoints" })
        ));
    }

    #[test]
    fn rejects_bad_triplet_config() {
        let w = vec![Point3::origin()];
        for config in [
            TripletConfig {
                r_reach_m: 0.0,
                ..TripletConfig::default()
            },
            TripletConfig {
                v_max_mps: f64::NAN,
                ..TripletConfig::default()
            },
            TripletConfig {
                kp_pos: f64::NAN,
                ..TripletConfig::default()
            },
            TripletConfig {
                kp_pos: -1.0,
                ..TripletConfig::default()
            },
        ] {
            assert!(matches!(
                TripletFollower::new(w.clone(), config),
                Err(SimError::InvalidInput { .. })
            ));
        }
    }

    #[test]
    fn rejects_bad_trajectory_config() {
        let reference =
            TimedReference::new(vec![0.0], vec![Point3::origin()], vec![Vector3::zeros()]).unwrap();
        for config in [
            TrajectoryConfig {
                kp_pos: f64::NAN,
                ..TrajectoryConfig::default()
            },
            TrajectoryConfig {
                v_max_mps: 0.0,
                ..TrajectoryConfig::default()
            },
        ] {
            assert!(matches!(
                TrajectoryFollower::new(&reference, config),
                Err(SimError::InvalidInput { .. })
            ));
        }
    }
}
