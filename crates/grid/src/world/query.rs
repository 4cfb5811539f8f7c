//! Queries on an [`ObstacleWorld`]: clearance of a point, and certification of sampled curves by
//! swept spheres.

use nalgebra::Point3;
use parry3d_f64::bounding_volume::Aabb as ParryAabb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::partitioning::BvhNode;
use parry3d_f64::query::{ShapeCastOptions, cast_shapes};
use parry3d_f64::shape::Ball;

use super::box_math::{box_distance_sq, first_contact, segment_box_distance_sq};
use super::{Certificate, ObstacleWorld, TOUCH_TOLERANCE_M, to_parry, within_range};
use crate::{GridError, Result};

impl ObstacleWorld {
    /// The distance from `p` to the nearest box, metres, and that box's index; 0 for a point
    /// inside or on a box (boxes are solid).
    ///
    /// `None` when the world holds no boxes or `p` is not finite.
    pub fn distance_to_nearest(&self, p: &Point3<f64>) -> Option<(f64, usize)> {
        if !p.iter().all(|v| v.is_finite()) {
            return None;
        }
        self.nearest_sq(p).map(|(d2, i)| (d2.sqrt(), i))
    }

    /// Certifies the polyline through `samples` for a sphere of radius `radius_m` (metres).
    ///
    /// Each segment from `samples[i]` to `samples[i + 1]` is swept: the boxes whose bounding
    /// volumes meet the segment's bounds grown by the radius are taken from the hierarchy, and
    /// the sphere is shape-cast against each (parry's `cast_shapes`, ball against cuboid). Since
    /// GJK converges only to a relative tolerance of about 5e-8, every candidate is also checked
    /// with an exact closed form (the squared distance from a moving point to a box is a convex
    /// piecewise quadratic in the segment parameter, with pieces split where the point crosses a
    /// face plane); a contact either method finds is a collision, at the earlier of the two
    /// times (they agree to about 6e-8 in our tests). Touching counts: a sphere
    /// whose surface comes within [`TOUCH_TOLERANCE_M`] of a box collides. So a clear certificate
    /// is sound: every point of every segment is farther than `radius_m` from every box.
    ///
    /// The result is the first collision along the polyline (lowest segment, then earliest
    /// parameter, then lowest box index), or, when there is none, the minimum over the samples
    /// of the raw point–box distance (see [`Certificate::Clear`]; the margin is
    /// `min_clearance_m − radius_m`). A single sample is checked as a point.
    ///
    /// # Errors
    /// [`GridError::NoSamples`] for an empty slice; [`GridError::InvalidSweepRadius`] unless
    /// `radius_m` is finite and ≥ 0; [`GridError::NonFiniteSample`] naming the first sample with
    /// a NaN or infinite coordinate; [`GridError::CoordinateOutOfRange`] for a radius or sample
    /// coordinate beyond [`MAX_COORDINATE_M`]. Inputs are checked before any work.
    ///
    /// [`MAX_COORDINATE_M`]: super::MAX_COORDINATE_M
    pub fn certify(&self, samples: &[Point3<f64>], radius_m: f64) -> Result<Certificate> {
        check_sweep(samples, radius_m)?;
        if self.is_empty() {
            return Ok(Certificate::Clear {
                min_clearance_m: f64::INFINITY,
                at_index: 0,
                parameter: 0.0,
                point: samples[0],
                nearest_obstacle: None,
            });
        }

        let reach = radius_m + TOUCH_TOLERANCE_M;
        let reach_sq = reach * reach;
        if samples.len() == 1 {
            return Ok(self.point_certificate(&samples[0], reach_sq));
        }
        if let Some(collision) = self.first_sweep_contact(samples, radius_m) {
            return Ok(collision);
        }

        // Clear: the exact minimum distance along every segment. Each search is pruned at the
        // best distance so far: only a strictly nearer segment replaces it, and the search
        // finds that segment's nearest box exactly as an unpruned one would (the first in its
        // order, every box nearer than the bound being visited).
        let mut best = (f64::INFINITY, 0, 0.0, 0);
        for (segment, pair) in samples.windows(2).enumerate() {
            if let Some((d2, t, obstacle)) =
                self.nearest_to_segment_sq(&pair[0], &pair[1], best.0.min(f64::MAX))
                && d2 < best.0
            {
                best = (d2, segment, t, obstacle);
            }
        }
        let (d2, mut at_index, mut parameter, obstacle) = best;
        let point = samples[at_index] + (samples[at_index + 1] - samples[at_index]) * parameter;
        // A minimum at a sample belongs to the segment that leaves it.
        if parameter >= 1.0 && at_index + 2 < samples.len() {
            at_index += 1;
            parameter = 0.0;
        }
        if d2 <= reach_sq {
            // The sweep and the distance query round differently; side with the collision.
            return Ok(Certificate::Collision {
                segment_index: at_index,
                parameter,
                point,
                obstacle,
            });
        }
        Ok(Certificate::Clear {
            min_clearance_m: d2.sqrt(),
            at_index,
            parameter,
            point,
            nearest_obstacle: Some(obstacle),
        })
    }

    /// The first contact of the sphere of `radius_m` swept along the polyline through
    /// `samples`, as a [`Certificate::Collision`], or `None` when nothing touches: the sweep of
    /// [`certify`](Self::certify) alone, without the clearance a clear certificate reports. A
    /// contact found here is the one [`certify`](Self::certify) reports.
    ///
    /// # Errors
    /// As [`certify`](Self::certify).
    pub fn first_contact(
        &self,
        samples: &[Point3<f64>],
        radius_m: f64,
    ) -> Result<Option<Certificate>> {
        check_sweep(samples, radius_m)?;
        if self.is_empty() {
            return Ok(None);
        }
        if samples.len() == 1 {
            let reach = radius_m + TOUCH_TOLERANCE_M;
            let certificate = self.point_certificate(&samples[0], reach * reach);
            return Ok((!certificate.is_clear()).then_some(certificate));
        }
        Ok(self.first_sweep_contact(samples, radius_m))
    }

    /// Whether the sphere of `radius_m` swept along the polyline through `samples` touches a
    /// box: the sweep of [`certify`](Self::certify) alone, without the clearance a clear
    /// certificate reports, so much cheaper when nothing touches. When this is true,
    /// [`certify`](Self::certify) reports a collision with this radius or any larger one (a
    /// sphere that touches touches when grown); when false, it may still report one found by
    /// its distance check, which rounds differently.
    ///
    /// # Errors
    /// As [`certify`](Self::certify).
    pub fn sweep_touches(&self, samples: &[Point3<f64>], radius_m: f64) -> Result<bool> {
        Ok(self.first_contact(samples, radius_m)?.is_some())
    }

    /// The first contact of the sphere swept along two or more samples, as a collision
    /// certificate.
    fn first_sweep_contact(&self, samples: &[Point3<f64>], radius_m: f64) -> Option<Certificate> {
        let reach = radius_m + TOUCH_TOLERANCE_M;
        let ball = Ball::new(radius_m);
        samples
            .windows(2)
            .enumerate()
            .find_map(|(segment_index, pair)| {
                let (parameter, obstacle) = self.sweep(&pair[0], &pair[1], ball, reach)?;
                Some(Certificate::Collision {
                    segment_index,
                    parameter,
                    point: pair[0] + (pair[1] - pair[0]) * parameter,
                    obstacle,
                })
            })
    }

    fn point_certificate(&self, p: &Point3<f64>, reach_sq: f64) -> Certificate {
        match self.nearest_sq(p) {
            Some((d2, obstacle)) if d2 <= reach_sq => Certificate::Collision {
                segment_index: 0,
                parameter: 0.0,
                point: *p,
                obstacle,
            },
            Some((d2, obstacle)) => Certificate::Clear {
                min_clearance_m: d2.sqrt(),
                at_index: 0,
                parameter: 0.0,
                point: *p,
                nearest_obstacle: Some(obstacle),
            },
            None => Certificate::Clear {
                min_clearance_m: f64::INFINITY,
                at_index: 0,
                parameter: 0.0,
                point: *p,
                nearest_obstacle: None,
            },
        }
    }

    /// The squared distance from `p` to the nearest box and its index (best-first search).
    fn nearest_sq(&self, p: &Point3<f64>) -> Option<(f64, usize)> {
        if self.is_empty() {
            return None;
        }
        let q = [p.x, p.y, p.z];
        self.bvh
            .find_best(
                f64::MAX,
                |node: &BvhNode, _| {
                    box_distance_sq(&q, &node.mins().to_array(), &node.maxs().to_array())
                },
                |leaf, _| {
                    let b = &self.boxes[leaf as usize];
                    Some(box_distance_sq(&q, &b.min.into(), &b.max.into()))
                },
            )
            .map(|(leaf, d2)| (d2, leaf as usize))
    }

    /// The squared distance from the segment `a`–`b` to the nearest box, the first segment
    /// parameter where it is attained, and the box's index, when that distance is below
    /// `below_sq` (branch and bound; a node's cost is the exact segment distance to its
    /// bounding box, a lower bound for its leaves, and nodes at `below_sq` or beyond are pruned).
    fn nearest_to_segment_sq(
        &self,
        a: &Point3<f64>,
        b: &Point3<f64>,
        below_sq: f64,
    ) -> Option<(f64, f64, usize)> {
        let start = [a.x, a.y, a.z];
        let delta = [b.x - a.x, b.y - a.y, b.z - a.z];
        // The segment's bounds from its end as the exact distance computes it (`a + delta`,
        // which may differ from `b` in the last bit): every point that distance evaluates lies
        // within them, since rounding is monotone.
        let end: [f64; 3] = std::array::from_fn(|k| start[k] + delta[k]);
        let lo: [f64; 3] = std::array::from_fn(|k| start[k].min(end[k]));
        let hi: [f64; 3] = std::array::from_fn(|k| start[k].max(end[k]));
        // The gap between those bounds and a box, squared and summed in the exact distance's
        // order, is then at most the exact distance as computed, to the bit: a box it puts at
        // the search's best so far (`below_sq` at first) or beyond is one the exact distance
        // prunes too, so the search visits and returns what it would without it.
        let cost = |min: &[f64; 3], max: &[f64; 3], best_sq: f64| {
            let mut gap_sq = 0.0;
            for k in 0..3 {
                let gap = (min[k] - hi[k]).max(lo[k] - max[k]).max(0.0);
                gap_sq += gap * gap;
            }
            if gap_sq >= best_sq {
                gap_sq
            } else {
                segment_box_distance_sq(&start, &delta, min, max).0
            }
        };
        let (leaf, d2) = self.bvh.find_best(
            below_sq,
            |node: &BvhNode, best_sq| {
                cost(&node.mins().to_array(), &node.maxs().to_array(), best_sq)
            },
            |leaf, best_sq| {
                let bx = &self.boxes[leaf as usize];
                Some(cost(&bx.min.into(), &bx.max.into(), best_sq))
            },
        )?;
        let bx = &self.boxes[leaf as usize];
        let (_, t) = segment_box_distance_sq(&start, &delta, &bx.min.into(), &bx.max.into());
        Some((d2, t, leaf as usize))
    }

    /// The first contact of the sphere swept from `a` to `b`: `(parameter, box index)`.
    fn sweep(
        &self,
        a: &Point3<f64>,
        b: &Point3<f64>,
        ball: Ball,
        reach: f64,
    ) -> Option<(f64, usize)> {
        let reach_sq = reach * reach;
        let grow = Vector::splat(reach);
        let (pa, pb) = (to_parry(a), to_parry(b));
        let query = ParryAabb::new(pa.min(pb) - grow, pa.max(pb) + grow);
        let start = [a.x, a.y, a.z];
        let delta = [b.x - a.x, b.y - a.y, b.z - a.z];
        let pose = Pose::from_translation(pa);
        let velocity = pb - pa;
        let options = ShapeCastOptions {
            max_time_of_impact: 1.0,
            target_distance: TOUCH_TOLERANCE_M,
            stop_at_penetration: true,
            compute_impact_geometry_on_penetration: false,
        };

        let mut best: Option<(f64, usize)> = None;
        for leaf in self.bvh.intersect_aabb(&query) {
            let i = leaf as usize;
            let bx = &self.boxes[i];
            let exact = first_contact(&start, &delta, &bx.min.into(), &bx.max.into(), reach_sq);
            let cast = cast_shapes(
                &pose,
                velocity,
                &ball,
                &Pose::from_translation(self.centres[i]),
                Vector::ZERO,
                &self.cuboids[i],
                options,
            )
            .ok()
            .flatten()
            .map(|hit| hit.time_of_impact)
            .filter(|t| t.is_finite() && (0.0..=1.0).contains(t));
            let t = match (exact, cast) {
                (Some(e), Some(c)) => e.min(c),
                (Some(t), None) | (None, Some(t)) => t,
                (None, None) => continue,
            };
            let earlier = match best {
                None => true,
                Some((bt, bi)) => t.total_cmp(&bt).then(i.cmp(&bi)).is_lt(),
            };
            if earlier {
                best = Some((t, i));
            }
        }
        best
    }
}

/// The input checks of [`ObstacleWorld::certify`], before any work.
fn check_sweep(samples: &[Point3<f64>], radius_m: f64) -> Result<()> {
    if samples.is_empty() {
        return Err(GridError::NoSamples);
    }
    if !(radius_m.is_finite() && radius_m >= 0.0) {
        return Err(GridError::InvalidSweepRadius { value: radius_m });
    }
    within_range(|| "sweep radius".to_owned(), [&radius_m])?;
    crate::error::check_finite_samples(samples)?;
    for (index, p) in samples.iter().enumerate() {
        within_range(|| format!("sample {index}"), p.iter())?;
    }
    Ok(())
}
