//! Conservative voxelization of triangles, and solid fill by parity along grid rows.
//!
//! Everything here works in cell units: a vertex `p` becomes `(p - origin) / resolution`, so cell
//! `(i, j, k)` is the closed unit cube `[i, i+1] × [j, j+1] × [k, k+1]`.

// Geometric predicates compare coordinates exactly on purpose: ties are decided by rule
// (half-open rows, simulation of simplicity), never by a tolerance.
#![allow(clippy::float_cmp)]

use crate::VoxelGrid;

/// Slack, in cells, by which every cell is grown before a triangle is tested against it. It keeps
/// a triangle lying exactly on a cell face (a box face at a whole number of cells, computed as
/// `3.9999999999999996`) in the cells on both sides; it can only add cells, never drop one.
pub(crate) const SLACK_CELLS: f64 = 1e-7;

/// A convex polygon of at most 9 vertices (a triangle clipped by four planes has at most 7).
#[derive(Clone, Copy)]
struct Poly {
    pts: [[f64; 3]; 9],
    n: usize,
}

impl Poly {
    fn triangle(t: &[[f64; 3]; 3]) -> Self {
        let mut pts = [[0.0; 3]; 9];
        pts[..3].copy_from_slice(t);
        Self { pts, n: 3 }
    }

    /// The part of the polygon with `pts[axis] ≥ lo` (`keep_above`) or `≤ hi`, Sutherland–Hodgman
    /// against one plane. Points on the plane are kept.
    fn clip(&self, axis: usize, bound: f64, keep_above: bool) -> Self {
        let mut out = Self {
            pts: [[0.0; 3]; 9],
            n: 0,
        };
        let side = |p: &[f64; 3]| {
            if keep_above {
                p[axis] - bound
            } else {
                bound - p[axis]
            }
        };
        for idx in 0..self.n {
            let a = self.pts[idx];
            let b = self.pts[(idx + 1) % self.n];
            let (da, db) = (side(&a), side(&b));
            if da >= 0.0 {
                out.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                let t = da / (da - db);
                let mut p = [0.0; 3];
                for c in 0..3 {
                    p[c] = a[c] + t * (b[c] - a[c]);
                }
                // The crossing lies on the plane: pin it there against rounding.
                p[axis] = bound;
                out.push(p);
            }
        }
        out
    }

    fn push(&mut self, p: [f64; 3]) {
        if self.n < self.pts.len() {
            self.pts[self.n] = p;
            self.n += 1;
        }
    }

    /// The polygon within the slab `lo ≤ p[axis] ≤ hi`.
    fn clip_slab(&self, axis: usize, lo: f64, hi: f64) -> Self {
        self.clip(axis, lo, true).clip(axis, hi, false)
    }

    fn range(&self, axis: usize) -> (f64, f64) {
        self.pts[..self.n]
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[axis]), hi.max(p[axis]))
            })
    }
}

/// Cells `c` of an axis of `n` cells whose closed interval `[c, c+1]`, grown by
/// [`SLACK_CELLS`], meets `[lo, hi]`, or `None`.
fn touched(lo: f64, hi: f64, n: u32) -> Option<(u32, u32)> {
    let first = ((lo - SLACK_CELLS).ceil() - 1.0).max(0.0);
    let last = (hi + SLACK_CELLS).floor().min(f64::from(n) - 1.0);
    // NaN compares false, so a NaN bound touches nothing (vertices are checked finite earlier).
    (first <= last).then_some((first as u32, last as u32))
}

/// Marks occupied every cell of `grid` that the triangle `t` (cell units) touches, grown by
/// [`SLACK_CELLS`]: exact, by clipping the triangle to each row of cells along x in turn.
pub(crate) fn mark_triangle(grid: &mut VoxelGrid, t: &[[f64; 3]; 3]) {
    let [nx, ny, nz] = grid.dims();
    let tri = Poly::triangle(t);
    let (zlo, zhi) = tri.range(2);
    let Some((k0, k1)) = touched(zlo, zhi, nz) else {
        return;
    };
    for k in k0..=k1 {
        let kf = f64::from(k);
        let slab = tri.clip_slab(2, kf - SLACK_CELLS, kf + 1.0 + SLACK_CELLS);
        if slab.n == 0 {
            continue;
        }
        let (ylo, yhi) = slab.range(1);
        let Some((j0, j1)) = touched(ylo, yhi, ny) else {
            continue;
        };
        for j in j0..=j1 {
            let jf = f64::from(j);
            let row = slab.clip_slab(1, jf - SLACK_CELLS, jf + 1.0 + SLACK_CELLS);
            if row.n == 0 {
                continue;
            }
            let (xlo, xhi) = row.range(0);
            if let Some((i0, i1)) = touched(xlo, xhi, nx) {
                let start = i0 as usize + nx as usize * (j as usize + ny as usize * k as usize);
                grid.fill_flat_range(start, (i1 - i0) as usize + 1, true);
            }
        }
    }
}

/// Whether the triangle `t` meets the closed box `centre ± half`: the separating-axis test of
/// Akenine-Möller (2001) over the 3 box normals, the triangle normal and the 9 edge cross
/// products. Touching counts as overlap.
pub fn triangle_box_overlap(centre: [f64; 3], half: [f64; 3], t: &[[f64; 3]; 3]) -> bool {
    let v = t.map(|p| [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]]);
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let separated = |axis: [f64; 3]| {
        let p = v.map(|q| dot(q, axis));
        let r = half[0] * axis[0].abs() + half[1] * axis[1].abs() + half[2] * axis[2].abs();
        let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
        lo > r || hi < -r
    };
    // Box normals: the triangle's bounding box against the box.
    for a in 0..3 {
        let mut unit = [0.0; 3];
        unit[a] = 1.0;
        if separated(unit) {
            return false;
        }
    }
    let e = [sub(v[1], v[0]), sub(v[2], v[1]), sub(v[0], v[2])];
    if separated(cross(e[0], e[1])) {
        return false;
    }
    for edge in e {
        for a in 0..3 {
            let mut unit = [0.0; 3];
            unit[a] = 1.0;
            if separated(cross(unit, edge)) {
                return false;
            }
        }
    }
    true
}

/// Fills, row by row along x, every cell whose centre lies inside the closed mesh `triangles`
/// (cell units): a ray along x through the row's centre line crosses the surface an even number
/// of times, and the cells between the 1st and 2nd, 3rd and 4th… crossings are inside.
///
/// A ray through an edge or a vertex is decided by simulation of simplicity: the ray is moved by
/// `(ε, ε²)` in `(y, z)`, and every edge function is evaluated with its two end points in one
/// fixed order, so of the faces sharing an edge exactly one counts the crossing.
pub(crate) fn fill_solid(grid: &mut VoxelGrid, triangles: impl Iterator<Item = [[f64; 3]; 3]>) {
    let [nx, ny, nz] = grid.dims();
    // (row, x of the crossing): x in cells, f32 (cells whose centre lies within its rounding
    // of the surface are touched by the surface anyway).
    let mut crossings: Vec<(u32, f32)> = Vec::new();
    for t in triangles {
        let (ylo, yhi) = min_max(t.map(|p| p[1]));
        let (zlo, zhi) = min_max(t.map(|p| p[2]));
        let Some((j0, j1)) = centres_within(ylo, yhi, ny) else {
            continue;
        };
        let Some((k0, k1)) = centres_within(zlo, zhi, nz) else {
            continue;
        };
        for k in k0..=k1 {
            for j in j0..=j1 {
                let (py, pz) = (f64::from(j) + 0.5, f64::from(k) + 0.5);
                if let Some(x) = ray_crossing(&t, py, pz) {
                    crossings.push((j + ny * k, x as f32));
                }
            }
        }
    }
    crossings.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    for row in crossings.chunk_by(|a, b| a.0 == b.0) {
        let base = nx as usize * row[0].0 as usize;
        for pair in row.chunks_exact(2) {
            // Cells whose centre i + 0.5 lies in [x_in, x_out].
            let first = (f64::from(pair[0].1) - 0.5).ceil().max(0.0);
            let last = (f64::from(pair[1].1) - 0.5)
                .floor()
                .min(f64::from(nx) - 1.0);
            if first <= last {
                grid.fill_flat_range(base + first as usize, (last - first) as usize + 1, true);
            }
        }
    }
}

fn min_max(v: [f64; 3]) -> (f64, f64) {
    (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
}

/// Cells `c` of an axis of `n` cells whose centre `c + 0.5` lies in `[lo, hi]`.
fn centres_within(lo: f64, hi: f64, n: u32) -> Option<(u32, u32)> {
    let first = (lo - 0.5).ceil().max(0.0);
    let last = (hi - 0.5).floor().min(f64::from(n) - 1.0);
    (first <= last).then_some((first as u32, last as u32))
}

/// The sign of the edge function of the directed edge `a → b` at `(py, pz)` in the `(y, z)`
/// plane, the point moved by `(ε, ε²)`: never zero for a proper edge. The points are taken in
/// lexicographic order and the sign flipped back, so `(a, b)` and `(b, a)` give opposite signs
/// bit for bit.
fn edge_sign(a: [f64; 2], b: [f64; 2], py: f64, pz: f64) -> (f64, i8) {
    let (p, q, flip) = if (a[0], a[1]) <= (b[0], b[1]) {
        (a, b, 1.0)
    } else {
        (b, a, -1.0)
    };
    let w = (q[0] - p[0]) * (pz - p[1]) - (q[1] - p[1]) * (py - p[0]);
    let sign = if w != 0.0 {
        w.signum()
    } else if q[1] != p[1] {
        // d w / d(py) = -(q.z - p.z).
        -(q[1] - p[1]).signum()
    } else {
        // d w / d(pz) = q.y - p.y (ε² term).
        (q[0] - p[0]).signum()
    };
    let s = sign * flip;
    (w * flip, if s > 0.0 { 1 } else { -1 })
}

/// Where the line `y = py, z = pz` along x crosses triangle `t`, or `None`.
fn ray_crossing(t: &[[f64; 3]; 3], py: f64, pz: f64) -> Option<f64> {
    let yz = t.map(|p| [p[1], p[2]]);
    if yz[0] == yz[1] || yz[1] == yz[2] || yz[2] == yz[0] {
        // A face seen edge-on in the projection: the moved ray misses it.
        return None;
    }
    // w0 is opposite vertex 0 (edge 1 → 2), and so on: the barycentric weights, unnormalised.
    let (w0, s0) = edge_sign(yz[1], yz[2], py, pz);
    let (w1, s1) = edge_sign(yz[2], yz[0], py, pz);
    let (w2, s2) = edge_sign(yz[0], yz[1], py, pz);
    if !(s0 == s1 && s1 == s2) {
        return None;
    }
    let sum = w0 + w1 + w2;
    let x = if sum == 0.0 {
        (t[0][0] + t[1][0] + t[2][0]) / 3.0
    } else {
        (w0 * t[0][0] + w1 * t[1][0] + w2 * t[2][0]) / sum
    };
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Exact overlap by another route: clip the triangle to the box's six planes.
    fn overlap_by_clipping(lo: [f64; 3], hi: [f64; 3], t: &[[f64; 3]; 3]) -> bool {
        let mut p = Poly::triangle(t);
        for a in 0..3 {
            p = p.clip_slab(a, lo[a], hi[a]);
        }
        p.n > 0
    }

    fn random_triangle(rng: &mut ChaCha8Rng, span: f64) -> [[f64; 3]; 3] {
        let mut t = [[0.0; 3]; 3];
        for p in &mut t {
            for c in p.iter_mut() {
                *c = rng.random_range(-span..span);
            }
        }
        t
    }

    #[test]
    fn separating_axis_agrees_with_clipping_and_sampling() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..20_000 {
            let t = random_triangle(&mut rng, 2.0);
            let centre = [0.0; 3].map(|_| rng.random_range(-1.0..1.0));
            let half = [0.0; 3].map(|_| rng.random_range(0.05..1.0));
            let lo = [0, 1, 2].map(|a| centre[a] - half[a]);
            let hi = [0, 1, 2].map(|a| centre[a] + half[a]);
            let sat = triangle_box_overlap(centre, half, &t);
            assert_eq!(
                sat,
                overlap_by_clipping(lo, hi, &t),
                "{t:?} {centre:?} {half:?}"
            );
            // Brute force: any sampled point of the triangle inside the box is an overlap.
            for _ in 0..50 {
                let (mut u, mut v) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                let p =
                    [0, 1, 2].map(|c| t[0][c] + u * (t[1][c] - t[0][c]) + v * (t[2][c] - t[0][c]));
                if (0..3).all(|a| lo[a] <= p[a] && p[a] <= hi[a]) {
                    assert!(
                        sat,
                        "sample {p:?} of {t:?} lies in the box but SAT says apart"
                    );
                }
            }
            if sat {
                hits += 1;
            } else {
                misses += 1;
            }
        }
        assert!(hits > 2000 && misses > 2000, "{hits} hits, {misses} misses");
    }

    #[test]
    fn touching_counts_as_overlap() {
        // A triangle in the plane z = 1 touches the unit cube [0,1]^3 on its top face.
        let t = [[0.2, 0.2, 1.0], [0.8, 0.2, 1.0], [0.5, 0.8, 1.0]];
        assert!(triangle_box_overlap([0.5; 3], [0.5; 3], &t));
        assert!(triangle_box_overlap([0.5, 0.5, 1.5], [0.5; 3], &t));
        assert!(!triangle_box_overlap([0.5, 0.5, 2.5], [0.5; 3], &t));
    }

    #[test]
    fn row_voxelizer_matches_brute_force_over_every_cell() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let dims = [9u32, 7, 8];
        for _ in 0..300 {
            let mut t = random_triangle(&mut rng, 5.0);
            for p in &mut t {
                for (c, d) in p.iter_mut().zip(dims) {
                    *c += f64::from(d) / 2.0;
                }
            }
            let mut grid = VoxelGrid::new(dims, 1.0, Point3::origin()).unwrap();
            mark_triangle(&mut grid, &t);
            for cell in 0..grid.cell_count() {
                let c = grid.cell_of_flat(cell);
                let centre = [c.i, c.j, c.k].map(|v| f64::from(v) + 0.5);
                let exact = triangle_box_overlap(centre, [0.5; 3], &t);
                let grown = triangle_box_overlap(centre, [0.5 + 2.0 * SLACK_CELLS; 3], &t);
                let marked = grid.is_occupied_flat(cell);
                assert!(!exact || marked, "cell {c} touched by {t:?} not marked");
                assert!(!marked || grown, "cell {c} marked but {t:?} misses it");
            }
        }
    }

    #[test]
    fn triangle_on_a_cell_face_marks_both_sides() {
        let mut grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin()).unwrap();
        mark_triangle(
            &mut grid,
            &[[1.2, 1.2, 2.0], [1.8, 1.2, 2.0], [1.5, 1.8, 2.0]],
        );
        let cells: Vec<_> = grid
            .occupied_cells()
            .map(crate::GridIndex::to_array)
            .collect();
        assert_eq!(cells, vec![[1, 1, 1], [1, 1, 2]]);
    }

    fn cube_triangles(lo: f64, hi: f64) -> Vec<[[f64; 3]; 3]> {
        let c = |x: usize, y: usize, z: usize| [x, y, z].map(|b| if b == 0 { lo } else { hi });
        let quads = [
            [c(0, 0, 0), c(1, 0, 0), c(1, 1, 0), c(0, 1, 0)],
            [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
            [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],
            [c(0, 1, 0), c(1, 1, 0), c(1, 1, 1), c(0, 1, 1)],
            [c(0, 0, 0), c(0, 1, 0), c(0, 1, 1), c(0, 0, 1)],
            [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
        ];
        quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect()
    }

    #[test]
    fn solid_fill_of_a_cube_whose_diagonals_pass_through_cell_centres() {
        // Faces at 1 and 7 cells: the quads' shared diagonal edges (y = z on the x faces) pass
        // through the centres of rows j = k, and must be counted once, not twice.
        let tris = cube_triangles(1.0, 7.0);
        let mut grid = VoxelGrid::new([8, 8, 8], 1.0, Point3::origin()).unwrap();
        fill_solid(&mut grid, tris.iter().copied());
        for cell in grid.occupied_cells() {
            assert!(
                [cell.i, cell.j, cell.k]
                    .iter()
                    .all(|&v| (1..=6).contains(&v)),
                "{cell}"
            );
        }
        assert_eq!(grid.occupied_count(), 6 * 6 * 6);
    }
}
