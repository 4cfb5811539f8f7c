//! Conservative rasterisation of polygons with holes onto the cells of one grid row at a time,
//! and the ring checks that make it well defined.
//!
//! Coordinates are in cells: cell `(i, j)` is the square `(i, i+1) × (j, j+1)`. A cell is marked
//! when its open square meets the polygon's interior, which is the case exactly when a ring edge
//! passes through the open square or the cell's centre lies inside the polygon (even-odd over
//! the outer ring and its holes): a square that meets the interior but whose centre is outside
//! holds a boundary point. Edges are clipped to the closed row strip, which can only add cells.

// Geometric predicates compare coordinates exactly on purpose: ties are decided by rule
// (half-open rows, simulation of simplicity), never by a tolerance.
#![allow(clippy::float_cmp)]

/// A polygon in cell units: the outer ring, then its holes; each ring closed (first point
/// repeated last).
pub(crate) type Rings = [Vec<[f64; 2]>];

/// Calls `mark(j, i0, i1)` for every run `i0..=i1` of cells of row `j` (`0 ≤ j < ny`, clamped to
/// `0 ≤ i < nx`) that the polygon `rings` overlaps, in no particular order; runs may overlap.
pub(crate) fn rasterize(rings: &Rings, nx: u32, ny: u32, mut mark: impl FnMut(u32, u32, u32)) {
    let clamp_i = |lo: f64, hi: f64| -> Option<(u32, u32)> {
        let first = lo.max(0.0);
        let last = hi.min(f64::from(nx) - 1.0);
        (first <= last).then_some((first as u32, last as u32))
    };
    // Edges: cells of row j whose open square meets the edge clipped to y ∈ [j, j+1].
    for ring in rings {
        for e in ring.windows(2) {
            let (a, b) = (e[0], e[1]);
            let (ylo, yhi) = (a[1].min(b[1]), a[1].max(b[1]));
            // Rows j with (j, j+1) ∩ [ylo, yhi] non-empty, and a horizontal edge on a row
            // boundary in none of them.
            let j0 = ylo.floor().max(0.0);
            let j1 = (yhi.ceil() - 1.0).max(ylo.floor()).min(f64::from(ny) - 1.0);
            if ylo == yhi && ylo.fract() == 0.0 {
                continue;
            }
            let mut j = j0;
            while j <= j1 {
                let (lo, hi) = (j.max(ylo), (j + 1.0).min(yhi));
                let x_at = |y: f64| {
                    if b[1] == a[1] {
                        a[0]
                    } else {
                        a[0] + (b[0] - a[0]) * ((y - a[1]) / (b[1] - a[1]))
                    }
                };
                let (xa, xb) = if ylo == yhi {
                    (a[0].min(b[0]), a[0].max(b[0]))
                } else {
                    let (p, q) = (x_at(lo), x_at(hi));
                    (p.min(q), p.max(q))
                };
                // Cells i with (i, i+1) ∩ [xa, xb] non-empty: i + 1 > xa and i < xb.
                if let Some((i0, i1)) = clamp_i(xa.floor(), xb.ceil() - 1.0)
                    && (xa < xb || xa.fract() != 0.0)
                {
                    mark(j as u32, i0, i1);
                }
                j += 1.0;
            }
        }
    }
    // Interiors: cells whose centre lies inside, by crossings of the row's centre line.
    let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in rings.iter().flatten() {
        ylo = ylo.min(p[1]);
        yhi = yhi.max(p[1]);
    }
    let Some((j0, j1)) = centre_rows(ylo, yhi, ny) else {
        return;
    };
    let mut xs: Vec<f64> = Vec::new();
    for j in j0..=j1 {
        let yc = f64::from(j) + 0.5;
        xs.clear();
        for ring in rings {
            for e in ring.windows(2) {
                let (a, b) = (e[0], e[1]);
                // Half-open rule: an edge counts when it straddles the line, its lower end
                // included, so a vertex on the line is counted once.
                if (a[1] <= yc) != (b[1] <= yc) {
                    xs.push(a[0] + (b[0] - a[0]) * ((yc - a[1]) / (b[1] - a[1])));
                }
            }
        }
        xs.sort_unstable_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            // Centres i + 0.5 in [x_in, x_out].
            if let Some((i0, i1)) = clamp_i((pair[0] - 0.5).ceil(), (pair[1] - 0.5).floor()) {
                mark(j, i0, i1);
            }
        }
    }
}

/// Rows `j < ny` whose centre line `j + 0.5` lies within `[lo, hi]`.
fn centre_rows(lo: f64, hi: f64, ny: u32) -> Option<(u32, u32)> {
    let first = (lo - 0.5).ceil().max(0.0);
    let last = (hi - 0.5).floor().min(f64::from(ny) - 1.0);
    (first <= last).then_some((first as u32, last as u32))
}

/// Twice the signed area of triangle `a b c` (positive when counter-clockwise).
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether `p`, known collinear with `a b`, lies on the closed segment `a b`.
fn on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// A point where the closed segments `a b` and `c d` meet, if they do.
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Option<[f64; 2]> {
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        let t = d1 / (d1 - d2);
        return Some([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
    }
    for (p, s, e, o) in [(a, c, d, d1), (b, c, d, d2), (c, a, b, d3), (d, a, b, d4)] {
        if o == 0.0 && on_segment(s, e, p) {
            return Some(p);
        }
    }
    None
}

/// A point where the closed ring `ring` (first point repeated last, at least 4 points) touches
/// or crosses itself, if it does: two edges that are not neighbours meet, or two neighbouring
/// edges overlap (a spike back along itself). Edges whose bounding boxes are apart are skipped.
pub(crate) fn self_intersection(ring: &[[f64; 2]]) -> Option<[f64; 2]> {
    let n = ring.len() - 1; // edges
    for i in 0..n {
        let (a, b) = (ring[i], ring[i + 1]);
        // The next edge shares b: it only overlaps this one if it turns back along it.
        let c = if i + 2 <= n { ring[i + 2] } else { ring[1] };
        if n > 2 && orient(a, b, c) == 0.0 && {
            let back = [(b[0] - a[0]) * (c[0] - b[0]), (b[1] - a[1]) * (c[1] - b[1])];
            back[0] + back[1] < 0.0
        } {
            return Some(b);
        }
        for k in i + 2..n {
            if i == 0 && k == n - 1 {
                continue; // the first and last edges share the closing point
            }
            let (c, d) = (ring[k], ring[k + 1]);
            if a[0].max(b[0]) < c[0].min(d[0])
                || c[0].max(d[0]) < a[0].min(b[0])
                || a[1].max(b[1]) < c[1].min(d[1])
                || c[1].max(d[1]) < a[1].min(b[1])
            {
                continue;
            }
            if let Some(p) = segments_meet(a, b, c, d) {
                return Some(p);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn cells(rings: &Rings, nx: u32, ny: u32) -> BTreeSet<(u32, u32)> {
        let mut out = BTreeSet::new();
        rasterize(rings, nx, ny, |j, i0, i1| {
            for i in i0..=i1 {
                out.insert((i, j));
            }
        });
        out
    }

    /// Brute force: the open square of a cell meets the polygon's interior when some point of a
    /// fine lattice strictly inside the square is inside the polygon (even-odd).
    fn inside(rings: &Rings, p: [f64; 2]) -> bool {
        let mut c = false;
        for ring in rings {
            for e in ring.windows(2) {
                let (a, b) = (e[0], e[1]);
                if (a[1] > p[1]) != (b[1] > p[1])
                    && p[0] < a[0] + (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1])
                {
                    c = !c;
                }
            }
        }
        c
    }

    #[test]
    fn square_with_a_hole_matches_sampling() {
        // Outer 1.5..8.5, hole 3.2..6.8: rows of cells fully inside the hole stay free.
        let outer = vec![[1.5, 1.5], [8.5, 1.5], [8.5, 8.5], [1.5, 8.5], [1.5, 1.5]];
        let hole = vec![[3.2, 3.2], [3.2, 6.8], [6.8, 6.8], [6.8, 3.2], [3.2, 3.2]];
        let rings = vec![outer, hole];
        let got = cells(&rings, 10, 10);
        for j in 0..10u32 {
            for i in 0..10u32 {
                let sampled = (1..20).any(|a| {
                    (1..20).any(|b| {
                        inside(
                            &rings,
                            [
                                f64::from(i) + f64::from(a) / 20.0,
                                f64::from(j) + f64::from(b) / 20.0,
                            ],
                        )
                    })
                });
                assert_eq!(got.contains(&(i, j)), sampled, "cell ({i}, {j})");
            }
        }
        assert!(!got.contains(&(4, 4)) && !got.contains(&(5, 5)));
        assert!(got.contains(&(3, 4)) && got.contains(&(6, 5)));
    }

    #[test]
    fn edges_on_cell_boundaries_do_not_spill() {
        // The square [2, 5]²: exactly cells 2, 3, 4 on both axes.
        let rings = vec![vec![
            [2.0, 2.0],
            [5.0, 2.0],
            [5.0, 5.0],
            [2.0, 5.0],
            [2.0, 2.0],
        ]];
        let got = cells(&rings, 8, 8);
        let want: BTreeSet<_> = (2..5).flat_map(|j| (2..5).map(move |i| (i, j))).collect();
        assert_eq!(got, want);
    }

    #[test]
    fn thin_slanted_sliver_is_caught() {
        // A sliver far thinner than a cell, slanted: no cell centre lies inside it.
        let rings = vec![vec![[0.3, 0.3], [7.7, 5.2], [7.71, 5.2], [0.3, 0.3]]];
        let got = cells(&rings, 8, 8);
        for j in 0..8u32 {
            for i in 0..8u32 {
                let sampled = (1..200).any(|a| {
                    (1..200).any(|b| {
                        inside(
                            &rings,
                            [
                                f64::from(i) + f64::from(a) / 200.0,
                                f64::from(j) + f64::from(b) / 200.0,
                            ],
                        )
                    })
                });
                if sampled {
                    assert!(got.contains(&(i, j)), "cell ({i}, {j}) overlaps the sliver");
                }
            }
        }
        assert!(got.len() >= 8);
    }

    #[test]
    fn self_intersections() {
        let bowtie = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0], [0.0, 0.0]];
        assert_eq!(self_intersection(&bowtie), Some([1.0, 1.0]));
        let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]];
        assert_eq!(self_intersection(&square), None);
        let touching = [
            [0.0, 0.0],
            [4.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [0.0, 0.0],
        ];
        assert!(self_intersection(&touching).is_some());
        let figure_eight_vertex = [
            [0.0, 0.0],
            [2.0, 1.0],
            [4.0, 0.0],
            [4.0, 2.0],
            [2.0, 1.0],
            [0.0, 2.0],
            [0.0, 0.0],
        ];
        assert_eq!(self_intersection(&figure_eight_vertex), Some([2.0, 1.0]));
    }
}
