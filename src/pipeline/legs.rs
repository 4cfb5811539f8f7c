//! The straight-legs reference: the polyline through the waypoints, each leg certified for the
//! UAV sphere, flown at rest at every corner.
//!
//! A straight leg has no curvature, and a vehicle at rest can turn on the spot, so a speed
//! profile that stops at every corner keeps the speed and acceleration limits along the whole
//! path, corners included ([`legs_profile`]). The certification is the same sphere sweep as for
//! a smooth curve ([`ObstacleWorld::certify`]), on the legs themselves: no chord margin is
//! needed because the polyline is the path.

use dastar_grid::{Certificate, ObstacleWorld};
use dastar_nurbs::{NurbsCurve, SpeedLimits, Trajectory, trapezoidal};
use dastar_planner::{PlannedPath, Waypoints};
use nalgebra::{Point3, Vector3};

use crate::{Error, Result};

/// Two leg directions closer than this (the norm of the cross product of the unit directions,
/// about the sine of the angle between them) form no corner: the vehicle goes straight on.
const STRAIGHT_ON: f64 = 1e-9;

/// Room beyond the UAV radius the legs keep where the map allows, m: a follower tracking a leg
/// strays from it by a few centimetres (2.4 cm at most over the trajectory follower's flights
/// on the 1 km city), and a leg certified with the bare radius may graze a building.
pub const LEG_MARGIN_M: f64 = 0.1;

/// The vertices of certified straight legs from the first to the last of `waypoints`.
///
/// Each leg between consecutive waypoints is swept with a sphere of `radius_m` +
/// [`LEG_MARGIN_M`] through `world`. A leg that touches is replaced by the legs through the
/// nodes of `raw` between its two waypoints (the search path itself, collinear runs merged) if
/// they all keep that margin; otherwise the original leg is kept if it keeps the bare radius,
/// and the search path's legs are used if they do. The certificate is always the bare radius:
/// the margin only chooses between legs that all keep it.
///
/// # Errors
/// [`Error::PathTouches`] when a leg between two nodes of the search path touches an obstacle
/// with the bare radius: the grid lets the path closer than the radius there. [`Error::Grid`]
/// for bad certification input.
pub(super) fn certified_legs(
    world: &ObstacleWorld,
    raw: &PlannedPath,
    waypoints: &Waypoints,
    radius_m: f64,
) -> Result<Waypoints> {
    let mut legs = Waypoints {
        points: vec![waypoints.points[0]],
        d_obs: vec![waypoints.d_obs[0]],
        source_index: vec![waypoints.source_index[0]],
    };
    let wide = radius_m + LEG_MARGIN_M;
    for span in waypoints.source_index.windows(2) {
        let (a, b) = (span[0], span[1]);
        if leg_touches(world, raw.points[a], raw.points[b], wide)?.is_none() {
            push(&mut legs, raw, b);
            continue;
        }
        let path_legs = corners_between(raw, a, b);
        let keeps = |r: f64| -> Result<Option<(usize, Point3<f64>, usize)>> {
            let mut from = raw.points[a];
            for &node in &path_legs {
                if let Some((point, obstacle)) = leg_touches(world, from, raw.points[node], r)? {
                    return Ok(Some((node, point, obstacle)));
                }
                from = raw.points[node];
            }
            Ok(None)
        };
        if keeps(wide)?.is_none() {
            for &n in &path_legs {
                push(&mut legs, raw, n);
            }
        } else if leg_touches(world, raw.points[a], raw.points[b], radius_m)?.is_none() {
            push(&mut legs, raw, b);
        } else if let Some((node, point, obstacle)) = keeps(radius_m)? {
            return Err(Error::PathTouches {
                node,
                point,
                obstacle,
                uav_radius_m: radius_m,
            });
        } else {
            for &n in &path_legs {
                push(&mut legs, raw, n);
            }
        }
    }
    Ok(legs)
}

/// Appends node `node` of `raw` to `legs`.
fn push(legs: &mut Waypoints, raw: &PlannedPath, node: usize) {
    legs.points.push(raw.points[node]);
    legs.d_obs.push(raw.d_obs[node]);
    legs.source_index.push(node);
}

/// The nodes of `raw` after `a` up to `b` where the search path turns, and `b`.
fn corners_between(raw: &PlannedPath, a: usize, b: usize) -> Vec<usize> {
    (a + 1..=b)
        .filter(|&node| {
            node == b || {
                let (p, q, r) = (raw.points[node - 1], raw.points[node], raw.points[node + 1]);
                (q - p).normalize().cross(&(r - q).normalize()).norm() > STRAIGHT_ON
            }
        })
        .collect()
}

/// Where the sphere of `radius_m` swept from `a` to `b` first touches `world`, and which box.
fn leg_touches(
    world: &ObstacleWorld,
    a: Point3<f64>,
    b: Point3<f64>,
    radius_m: f64,
) -> Result<Option<(Point3<f64>, usize)>> {
    Ok(match world.certify(&[a, b], radius_m)? {
        Certificate::Clear { .. } => None,
        Certificate::Collision {
            point, obstacle, ..
        } => Some((point, obstacle)),
    })
}

/// Points along the polyline through `vertices`, at most `spacing_m` apart, every vertex
/// included: the polyline through them is the polyline through the vertices.
pub(super) fn sample_legs(vertices: &[Point3<f64>], spacing_m: f64) -> Vec<Point3<f64>> {
    let mut out = Vec::with_capacity(vertices.len());
    out.extend(vertices.first().copied());
    for w in vertices.windows(2) {
        let steps = ((w[1] - w[0]).norm() / spacing_m).ceil().max(1.0) as usize;
        out.extend((1..=steps).map(|k| w[0] + (w[1] - w[0]) * (k as f64 / steps as f64)));
    }
    out
}

/// The degree-1 NURBS through `vertices` (knots at the cumulative leg lengths, so the parameter
/// is the arc length): the straight legs as a curve.
///
/// # Errors
/// [`Error::Nurbs`] for fewer than two vertices or two that coincide.
pub(super) fn legs_curve(vertices: &[Point3<f64>]) -> Result<NurbsCurve> {
    let mut knots = vec![0.0, 0.0];
    let mut s = 0.0;
    for w in vertices.windows(2) {
        s += (w[1] - w[0]).norm();
        knots.push(s);
    }
    knots.push(s);
    Ok(NurbsCurve::new(
        1,
        vertices.to_vec(),
        vec![1.0; vertices.len()],
        knots,
    )?)
}

/// The fastest profile along the straight legs through the control points of the degree-1
/// `curve` that comes to rest at every corner: one rest-to-rest profile per run of collinear
/// legs ([`trapezoidal`], exactly time-optimal on a straight line), joined end to start.
///
/// Within each run the limits hold everywhere (the path is straight); at a corner the speed is
/// 0 and the direction changes at rest.
///
/// # Errors
/// [`Error::Nurbs`] as [`trapezoidal`].
pub(super) fn legs_profile(curve: &NurbsCurve, limits: &SpeedLimits) -> Result<Trajectory> {
    let points = curve.control_points();
    let mut corners = vec![0];
    for i in 1..points.len().saturating_sub(1) {
        let (u, v) = (points[i] - points[i - 1], points[i + 1] - points[i]);
        if u.normalize().cross(&v.normalize()).norm() > STRAIGHT_ON || u.dot(&v) <= 0.0 {
            corners.push(i);
        }
    }
    corners.push(points.len() - 1);
    let mut out = Trajectory::default();
    let (mut t0, mut s0) = (0.0, 0.0);
    for run in corners.windows(2) {
        let line = legs_curve(&[points[run[0]], points[run[1]]])?;
        let leg = trapezoidal(&line, limits)?;
        // The first sample repeats the previous run's last (the corner, at rest).
        let skip = usize::from(!out.t_s.is_empty());
        out.t_s.extend(leg.t_s[skip..].iter().map(|t| t0 + t));
        out.s_m.extend(leg.s_m[skip..].iter().map(|s| s0 + s));
        out.position.extend_from_slice(&leg.position[skip..]);
        out.velocity.extend_from_slice(&leg.velocity[skip..]);
        out.acceleration
            .extend_from_slice(&leg.acceleration[skip..]);
        t0 += leg.duration_s();
        s0 += line.arc_length();
    }
    if let Some(last) = out.velocity.last_mut() {
        *last = Vector3::zeros();
    }
    Ok(out)
}
