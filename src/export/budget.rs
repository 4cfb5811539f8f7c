//! The waypoint budget: a certified curve reduced to few straight legs, each certified like the
//! curve, none farther than a tolerance from it.

use dastar_grid::{Certificate, ObstacleWorld};
use dastar_nurbs::NurbsCurve;
use nalgebra::Point3;

use super::ExportError;
use crate::Result;

/// Straight legs that stand in for a curve.
#[derive(Clone, Debug)]
pub struct Legs {
    /// The vertices, metres: the curve's first point, its last, and points of the curve between.
    pub vertices: Vec<Point3<f64>>,
    /// The arc length along the curve of each vertex, metres.
    pub s_m: Vec<f64>,
    /// The largest distance from any point of the curve to the legs, metres (measured at samples
    /// `sample_spacing_m` apart, plus half that spacing: a bound for the whole curve).
    pub max_deviation_m: f64,
    /// The smallest raw clearance of the legs from the obstacles, metres.
    pub min_clearance_m: f64,
    /// The sphere radius every leg was certified with, metres.
    pub certified_radius_m: f64,
}

/// Reduces `curve` to straight legs: every leg certified against `world` with a sphere of
/// `radius_m`, and no point of the curve farther than `tolerance_m` from the legs.
///
/// The curve is sampled every `tolerance_m / 10` of arc length (so a point between samples lies
/// within half that of one). From each vertex the next is the farthest sample the leg can reach
/// with both properties, found by doubling and bisection, every chosen leg checked. Between two
/// consecutive samples a leg always exists when the curve itself is certified for `radius_m`.
///
/// # Errors
/// [`ExportError::LegTouches`] when even the chord between two consecutive samples touches an
/// obstacle with `radius_m` (the curve is closer than that there); [`ExportError::Setting`] for a
/// tolerance that is not positive and finite.
pub fn reduce(
    curve: &NurbsCurve,
    world: &ObstacleWorld,
    radius_m: f64,
    tolerance_m: f64,
) -> Result<Legs> {
    if !(tolerance_m.is_finite() && tolerance_m > 0.0) {
        return Err(ExportError::Setting {
            name: "tolerance_m",
            value: tolerance_m,
            reason: "must be positive and finite",
        }
        .into());
    }
    let length = curve.arc_length();
    let spacing = tolerance_m / 10.0;
    let n = ((length / spacing).ceil() as usize).max(1) + 1;
    let samples = curve.sample_by_arc_length(n)?;
    let ds = length / (n - 1) as f64;
    // Samples must lie within this of the leg so that the curve between them does too.
    let within = tolerance_m - ds / 2.0;
    let last = samples.len() - 1;
    let fits = |i: usize, j: usize| -> Result<bool> {
        let (a, b) = (samples[i], samples[j]);
        if samples[i + 1..j]
            .iter()
            .any(|&p| distance_to_segment(p, a, b) > within)
        {
            return Ok(false);
        }
        Ok(world.certify(&[a, b], radius_m)?.is_clear())
    };
    let mut chosen = vec![0usize];
    let mut i = 0;
    while i < last {
        if !fits(i, i + 1)? {
            let p = samples[i];
            return Err(ExportError::LegTouches {
                x: p.x,
                y: p.y,
                z: p.z,
                radius_m,
            }
            .into());
        }
        // Doubling, then bisection between the last step that fit and the first that did not.
        let (mut good, mut step) = (i + 1, 2);
        let mut bad = None;
        while good < last {
            let j = (i + step).min(last);
            if fits(i, j)? {
                good = j;
                step *= 2;
            } else {
                bad = Some(j);
                break;
            }
        }
        if let Some(mut hi) = bad {
            while hi - good > 1 {
                let mid = good + (hi - good) / 2;
                if fits(i, mid)? {
                    good = mid;
                } else {
                    hi = mid;
                }
            }
        }
        chosen.push(good);
        i = good;
    }
    let vertices: Vec<Point3<f64>> = chosen.iter().map(|&k| samples[k]).collect();
    let mut max_deviation: f64 = 0.0;
    for w in chosen.windows(2) {
        let (a, b) = (samples[w[0]], samples[w[1]]);
        for &p in &samples[w[0]..=w[1]] {
            max_deviation = max_deviation.max(distance_to_segment(p, a, b));
        }
    }
    let min_clearance_m = match world.certify(&vertices, radius_m)? {
        Certificate::Clear {
            min_clearance_m, ..
        } => min_clearance_m,
        Certificate::Collision { point, .. } => {
            return Err(ExportError::LegTouches {
                x: point.x,
                y: point.y,
                z: point.z,
                radius_m,
            }
            .into());
        }
    };
    Ok(Legs {
        s_m: chosen.iter().map(|&k| k as f64 * ds).collect(),
        vertices,
        max_deviation_m: max_deviation + ds / 2.0,
        min_clearance_m,
        certified_radius_m: radius_m,
    })
}

/// The distance from `p` to the segment from `a` to `b`.
fn distance_to_segment(p: Point3<f64>, a: Point3<f64>, b: Point3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}
