//! Exact nearest distances from flight states to a reference polyline, for the tracking error
//! of [`FlightMetrics`](crate::FlightMetrics).

use nalgebra::Point3;

/// Segments per leaf of the bounding-sphere tree.
const LEAF: usize = 8;
/// Segments either side of the previous nearest one searched first. Two at the 0.1 m spacing
/// tracking errors are measured at: a wider window costs every query more segments than the
/// sphere tree costs the queries whose bound runs out (at a 1 kHz log, ±8 took 2.3 times the
/// instructions of ±2; at 100 Hz both cost the same within 5 %).
const WINDOW: usize = 2;

/// A subtree the sphere-tree search has still to visit: its level, its index there and the
/// lower bound of its distance.
type Pending = (usize, usize, f64);

/// A bounding sphere.
#[derive(Debug, Clone, Copy)]
struct Sphere {
    centre: Point3<f64>,
    radius: f64,
}

impl Sphere {
    /// The smallest sphere containing both.
    fn merge(a: Sphere, b: Sphere) -> Sphere {
        let d = (b.centre - a.centre).norm();
        if d + b.radius <= a.radius {
            a
        } else if d + a.radius <= b.radius {
            b
        } else {
            let radius = 0.5 * (d + a.radius + b.radius);
            Sphere {
                centre: a.centre + (b.centre - a.centre) * ((radius - a.radius) / d),
                radius,
            }
        }
    }

    /// A lower bound of the distance from `p` to anything inside.
    fn lower_bound(&self, p: Point3<f64>) -> f64 {
        (p - self.centre).norm() - self.radius
    }
}

/// A polyline with a binary tree of bounding spheres over runs of consecutive segments (which
/// are spatially coherent, so index ranges make a good hierarchy), for exact nearest-point
/// distances in about O(log M) per query.
struct Polyline<'a> {
    points: &'a [Point3<f64>],
    /// `levels[0]`: one sphere per leaf of [`LEAF`] segments; `levels[k + 1][i]` encloses
    /// `levels[k][2i]` and `levels[k][2i + 1]`; the last level has one sphere.
    levels: Vec<Vec<Sphere>>,
}

impl<'a> Polyline<'a> {
    fn new(points: &'a [Point3<f64>]) -> Self {
        let segments = points.len().saturating_sub(1);
        let leaves: Vec<Sphere> = (0..segments)
            .step_by(LEAF)
            .map(|first| {
                // The leaf's segments lie in the convex hull of its points.
                let hull = &points[first..(first + LEAF + 1).min(points.len())];
                let (mut lo, mut hi) = (hull[0], hull[0]);
                for p in hull {
                    lo = lo.inf(p);
                    hi = hi.sup(p);
                }
                let centre = nalgebra::center(&lo, &hi);
                let radius = hull.iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
                Sphere { centre, radius }
            })
            .collect();
        let mut levels = vec![leaves];
        while levels.last().is_some_and(|l| l.len() > 1) {
            let below = levels.last().map_or(&[][..], Vec::as_slice);
            let above = below
                .chunks(2)
                .map(|pair| match *pair {
                    [a, b] => Sphere::merge(a, b),
                    [a] => a,
                    _ => unreachable!("chunks(2) yields one or two"),
                })
                .collect();
            levels.push(above);
        }
        Self { points, levels }
    }

    fn segments(&self) -> usize {
        self.points.len().saturating_sub(1)
    }

    fn segment_distance(&self, p: Point3<f64>, i: usize) -> f64 {
        self.segment_distance_sq(p, i).sqrt()
    }

    /// The square of [`segment_distance`](Self::segment_distance): the square root is
    /// monotonic and correctly rounded, so the root of a minimum of these is exactly the
    /// minimum of the distances, for one root instead of one per segment.
    fn segment_distance_sq(&self, p: Point3<f64>, i: usize) -> f64 {
        let a = self.points[i];
        let ab = self.points[i + 1] - a;
        let len_sq = ab.norm_squared();
        let t = if len_sq > 0.0 {
            ((p - a).dot(&ab) / len_sq).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + ab * t - p).norm_squared()
    }

    /// The segments around segment `centre` that are searched first, `[lo, hi)`.
    fn window(&self, centre: usize) -> (usize, usize) {
        let segments = self.segments();
        (
            centre.saturating_sub(WINDOW),
            (centre + WINDOW + 1).min(segments),
        )
    }

    /// Exact distance from `p` to the polyline; `hint` is the nearest segment of the previous
    /// query on input and of this one on output; `stack` is the tree search's scratch.
    fn distance(&self, p: Point3<f64>, hint: &mut usize, stack: &mut Vec<Pending>) -> f64 {
        let segments = self.segments();
        if segments == 0 {
            return (self.points[0] - p).norm();
        }
        // A window around the previous answer gives a tight bound to prune with.
        let (lo, hi) = self.window((*hint).min(segments - 1));
        let mut best = f64::INFINITY;
        for i in lo..hi {
            let d = self.segment_distance(p, i);
            if d < best {
                best = d;
                *hint = i;
            }
        }
        self.tree_min(p, best, hint, 0..0, stack)
    }

    /// The smaller of `best` and the distance from `p` to the nearest segment outside `skip`
    /// (∞ when there is none), by the sphere tree; `nearest` becomes that segment's index when
    /// one beats `best`. `stack` is scratch, kept by the caller so that a search allocates
    /// nothing once it has grown to the tree's depth.
    fn tree_min(
        &self,
        p: Point3<f64>,
        mut best: f64,
        nearest: &mut usize,
        skip: std::ops::Range<usize>,
        stack: &mut Vec<Pending>,
    ) -> f64 {
        let segments = self.segments();
        // Depth-first through the tree, nearer child first: each level holds at most one
        // pending sibling.
        let top = self.levels.len() - 1;
        stack.clear();
        stack.push((top, 0, self.levels[top][0].lower_bound(p)));
        while let Some((level, index, bound)) = stack.pop() {
            if bound >= best {
                continue;
            }
            if level == 0 {
                let first = index * LEAF;
                for i in first..(first + LEAF).min(segments) {
                    if skip.contains(&i) {
                        continue;
                    }
                    let d = self.segment_distance(p, i);
                    if d < best {
                        best = d;
                        *nearest = i;
                    }
                }
                continue;
            }
            let below = &self.levels[level - 1];
            let mut children = [(2 * index, f64::INFINITY), (2 * index + 1, f64::INFINITY)];
            for child in &mut children {
                if let Some(sphere) = below.get(child.0) {
                    child.1 = sphere.lower_bound(p);
                }
            }
            if children[1].1 > children[0].1 {
                children.swap(0, 1);
            }
            // Farther first onto the stack, so the nearer is explored first.
            for (child, bound) in children {
                if bound < best {
                    stack.push((level - 1, child, bound));
                }
            }
        }
        best
    }
}

/// Exact distances from a point that moves in small steps (a flight's states, in order) to a
/// polyline, most of them without the tree.
///
/// Besides the nearest segment it keeps a lower bound on the distance to every segment outside
/// the window around it. Distance is 1-Lipschitz in the query point, so after a step of length
/// `s` that bound is still valid minus `s`; while the nearest segment of the window is no
/// farther than it, the window's answer is exact. The tree is searched only when the bound runs
/// out, and then the bound is renewed exactly. A state 5 mm from the last one (5 m/s at 1 kHz)
/// with the path 0.2 m of window away typically reuses it for dozens of steps.
pub(crate) struct Tracker<'a> {
    polyline: Polyline<'a>,
    /// The nearest segment of the last query.
    nearest: usize,
    /// The last query point, and a lower bound on its distance to every segment outside the
    /// window around `nearest` (`None` before the first query).
    last: Option<(Point3<f64>, f64)>,
    /// Scratch of the tree searches.
    stack: Vec<Pending>,
}

impl<'a> Tracker<'a> {
    /// A tracker for the polyline through `points` (at least one), before its first query.
    pub(crate) fn new(points: &'a [Point3<f64>]) -> Self {
        Self {
            polyline: Polyline::new(points),
            nearest: 0,
            last: None,
            stack: Vec::new(),
        }
    }

    /// Exact distance from `p` to the polyline (the same value as a full search).
    pub(crate) fn distance(&mut self, p: Point3<f64>) -> f64 {
        let polyline = &self.polyline;
        let segments = polyline.segments();
        if segments == 0 {
            return (polyline.points[0] - p).norm();
        }
        if let Some((q, outside)) = self.last {
            let bound = outside - (p - q).norm();
            let (lo, hi) = polyline.window(self.nearest);
            // Squared distances: one square root for the window's minimum, one for the
            // segments that leave it.
            let mut near_sq = [f64::INFINITY; 2 * WINDOW + 1];
            let (mut best_sq, mut nearest) = (f64::INFINITY, self.nearest);
            for (d_sq, i) in near_sq.iter_mut().zip(lo..hi) {
                *d_sq = polyline.segment_distance_sq(p, i);
                if *d_sq < best_sq {
                    (best_sq, nearest) = (*d_sq, i);
                }
            }
            let best = best_sq.sqrt();
            if best <= bound {
                // Exact. Segments that leave the window join the outside, at their distances.
                let (new_lo, new_hi) = polyline.window(nearest);
                let leaving_sq = near_sq
                    .iter()
                    .zip(lo..hi)
                    .filter(|&(_, i)| i < new_lo || i >= new_hi)
                    .fold(f64::INFINITY, |m, (&d_sq, _)| m.min(d_sq));
                self.nearest = nearest;
                self.last = Some((p, bound.min(leaving_sq.sqrt())));
                return best;
            }
        }
        let best = polyline.distance(p, &mut self.nearest, &mut self.stack);
        let (lo, hi) = polyline.window(self.nearest);
        let outside = polyline.tree_min(p, f64::INFINITY, &mut 0, lo..hi, &mut self.stack);
        self.last = Some((p, outside));
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The pruned search is exact: it agrees with brute force on random polylines.
        #[test]
        fn nearest_distance_matches_brute_force(
            points in proptest::collection::vec((-20.0..20.0f64, -20.0..20.0f64, -5.0..5.0f64), 1..150),
            queries in proptest::collection::vec((-25.0..25.0f64, -25.0..25.0f64, -6.0..6.0f64), 1..40),
        ) {
            let points: Vec<Point3<f64>> = points.into_iter().map(|(x, y, z)| Point3::new(x, y, z)).collect();
            let polyline = Polyline::new(&points);
            let (mut hint, mut stack) = (0, Vec::new());
            for (x, y, z) in queries {
                let q = Point3::new(x, y, z);
                let fast = polyline.distance(q, &mut hint, &mut stack);
                let brute = if points.len() == 1 {
                    (points[0] - q).norm()
                } else {
                    (0..points.len() - 1).map(|i| polyline.segment_distance(q, i)).fold(f64::INFINITY, f64::min)
                };
                prop_assert!((fast - brute).abs() < 1e-12, "{fast} vs {brute}");
            }
        }

        /// The tracker is exact too, along random walks of small and large steps.
        #[test]
        fn tracker_matches_brute_force_along_a_walk(
            points in proptest::collection::vec((-20.0..20.0f64, -20.0..20.0f64, -5.0..5.0f64), 1..150),
            start in (-25.0..25.0f64, -25.0..25.0f64, -6.0..6.0f64),
            steps in proptest::collection::vec(((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), prop_oneof![Just(0.005), Just(0.1), Just(3.0)]), 1..300),
        ) {
            let points: Vec<Point3<f64>> = points.into_iter().map(|(x, y, z)| Point3::new(x, y, z)).collect();
            let brute_force = Polyline::new(&points);
            let mut tracker = Tracker::new(&points);
            let mut q = Point3::new(start.0, start.1, start.2);
            for ((dx, dy, dz), scale) in steps {
                q += nalgebra::Vector3::new(dx, dy, dz) * scale;
                let fast = tracker.distance(q);
                let brute = if points.len() == 1 {
                    (points[0] - q).norm()
                } else {
                    (0..points.len() - 1).map(|i| brute_force.segment_distance(q, i)).fold(f64::INFINITY, f64::min)
                };
                prop_assert!((fast - brute).abs() < 1e-12, "{fast} vs {brute}");
            }
        }
    }
}
