use super::*;
use proptest::prelude::*;

/// Sixteenths of a cell: coordinates on this lattice are exact in `f64`, so the brute force
/// below can decide every touch exactly in integers.
const S: i64 = 16;

/// A time `num / den` (den > 0) and whether the bound is attained.
#[derive(Clone, Copy, Debug)]
struct Bound {
    num: i128,
    den: i128,
    closed: bool,
}

impl Bound {
    fn cmp(self, other: Self) -> std::cmp::Ordering {
        (self.num * other.den).cmp(&(other.num * self.den))
    }
}

/// The cells whose half-open box holds a point of the segment `a → a + d` (sixteenths), in the
/// order the segment enters them, by testing every cell of the lattice.
fn brute_force(dims: [u32; 3], a: [i64; 3], d: [i64; 3]) -> Vec<GridIndex> {
    let mut hits = Vec::new();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let cell = [i64::from(i), i64::from(j), i64::from(k)];
                // t ∈ [0, 1] to start with.
                let mut lo = Bound {
                    num: 0,
                    den: 1,
                    closed: true,
                };
                let mut hi = Bound {
                    num: 1,
                    den: 1,
                    closed: true,
                };
                let mut empty = false;
                for axis in 0..3 {
                    let (lo_c, hi_c) = (S * cell[axis], S * (cell[axis] + 1));
                    let (aa, dd) = (i128::from(a[axis]), i128::from(d[axis]));
                    if dd == 0 {
                        empty |= !(i128::from(lo_c) <= aa && aa < i128::from(hi_c));
                        continue;
                    }
                    // lo_c ≤ a + t·d < hi_c.
                    let (enter, leave) = if dd > 0 {
                        (
                            Bound {
                                num: i128::from(lo_c) - aa,
                                den: dd,
                                closed: true,
                            },
                            Bound {
                                num: i128::from(hi_c) - aa,
                                den: dd,
                                closed: false,
                            },
                        )
                    } else {
                        (
                            Bound {
                                num: aa - i128::from(hi_c),
                                den: -dd,
                                closed: false,
                            },
                            Bound {
                                num: aa - i128::from(lo_c),
                                den: -dd,
                                closed: true,
                            },
                        )
                    };
                    match enter.cmp(lo) {
                        std::cmp::Ordering::Greater => lo = enter,
                        std::cmp::Ordering::Equal => lo.closed &= enter.closed,
                        std::cmp::Ordering::Less => {}
                    }
                    match leave.cmp(hi) {
                        std::cmp::Ordering::Less => hi = leave,
                        std::cmp::Ordering::Equal => hi.closed &= leave.closed,
                        std::cmp::Ordering::Greater => {}
                    }
                }
                let nonempty = match lo.cmp(hi) {
                    std::cmp::Ordering::Less => true,
                    std::cmp::Ordering::Equal => lo.closed && hi.closed,
                    std::cmp::Ordering::Greater => false,
                };
                if !empty && nonempty {
                    hits.push((lo, GridIndex::new(i, j, k)));
                }
            }
        }
    }
    // By entry time; at equal times the cell holding that instant (closed) comes first.
    hits.sort_by(|(x, _), (y, _)| x.cmp(*y).then(y.closed.cmp(&x.closed)));
    hits.into_iter().map(|(_, c)| c).collect()
}

fn traverse(dims: [u32; 3], a: [i64; 3], d: [i64; 3]) -> Vec<GridIndex> {
    let from = Point3::new(a[0] as f64, a[1] as f64, a[2] as f64) / S as f64;
    let to = Point3::new(
        (a[0] + d[0]) as f64,
        (a[1] + d[1]) as f64,
        (a[2] + d[2]) as f64,
    ) / S as f64;
    VoxelRay::new(dims, 1.0, Point3::origin(), from, to)
        .expect("non-zero ray")
        .collect()
}

fn check(dims: [u32; 3], a: [i64; 3], d: [i64; 3]) {
    assert_eq!(
        traverse(dims, a, d),
        brute_force(dims, a, d),
        "dims {dims:?}, start {a:?}/16, delta {d:?}/16"
    );
}

#[test]
fn a_segment_through_a_corner_steps_diagonally() {
    // (0.5, 0.5) → (1.5, 1.5) passes exactly through the corner (1, 1).
    let cells = traverse([3, 3, 1], [8, 8, 8], [16, 16, 0]);
    assert_eq!(
        cells,
        vec![GridIndex::new(0, 0, 0), GridIndex::new(1, 1, 0)]
    );
    check([3, 3, 1], [8, 8, 8], [16, 16, 0]);
}

#[test]
fn opposite_crossings_at_one_instant_list_the_cell_between() {
    // x rises through 1 while y falls through 1 at the same time: the point there is (1, 1),
    // in cell (1, 1), between (0, 1) before and (1, 0) after.
    let cells = traverse([3, 3, 1], [8, 24, 8], [16, -16, 0]);
    assert_eq!(
        cells,
        vec![
            GridIndex::new(0, 1, 0),
            GridIndex::new(1, 1, 0),
            GridIndex::new(1, 0, 0)
        ]
    );
    check([3, 3, 1], [8, 24, 8], [16, -16, 0]);
}

#[test]
fn a_segment_along_a_face_lies_in_the_cells_above_it() {
    // Along y = 1 exactly: the cells with j = 1.
    let cells = traverse([3, 3, 1], [8, 16, 8], [32, 0, 0]);
    assert_eq!(
        cells,
        vec![
            GridIndex::new(0, 1, 0),
            GridIndex::new(1, 1, 0),
            GridIndex::new(2, 1, 0)
        ]
    );
}

#[test]
fn segments_are_clipped_to_the_lattice_at_both_ends() {
    let grid = VoxelGrid::new([4, 1, 1], 0.5, Point3::new(10.0, 0.0, 0.0)).expect("grid");
    let cells: Vec<_> = VoxelRay::through(
        &grid,
        Point3::new(0.0, 0.25, 0.25),
        Point3::new(50.0, 0.25, 0.25),
    )
    .expect("ray")
    .collect();
    assert_eq!(cells.len(), 4);
    assert_eq!(cells[0], GridIndex::new(0, 0, 0));
    assert_eq!(cells[3], GridIndex::new(3, 0, 0));
    // Backwards, from beyond the max corner.
    let back: Vec<_> = VoxelRay::through(
        &grid,
        Point3::new(50.0, 0.25, 0.25),
        Point3::new(0.0, 0.25, 0.25),
    )
    .expect("ray")
    .collect();
    assert_eq!(back, cells.iter().rev().copied().collect::<Vec<_>>());
    // Missing the lattice entirely lists nothing.
    let missed = VoxelRay::through(
        &grid,
        Point3::new(0.0, 5.0, 0.25),
        Point3::new(50.0, 5.0, 0.25),
    )
    .expect("ray");
    assert_eq!(missed.count(), 0);
}

#[test]
fn a_zero_length_ray_is_refused_with_its_point() {
    let grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin()).expect("grid");
    let p = Point3::new(1.5, 2.5, 3.5);
    let err = VoxelRay::through(&grid, p, p).unwrap_err();
    assert!(
        matches!(err, GridError::ZeroLengthRay { x, y, z } if (x, y, z) == (1.5, 2.5, 3.5)),
        "{err}"
    );
    assert!(err.to_string().contains("(1.5, 2.5, 3.5)"), "{err}");
    let err = grid
        .cast_ray(p, Point3::new(f64::NAN, 0.0, 0.0))
        .unwrap_err();
    assert!(matches!(err, GridError::NonFinitePoint { .. }), "{err}");
}

#[test]
fn cast_ray_finds_the_first_occupied_cell_past_empty_words() {
    let mut grid = VoxelGrid::new([300, 3, 2], 0.25, Point3::origin()).expect("grid");
    grid.set(GridIndex::new(250, 1, 1), true).expect("inside");
    grid.set(GridIndex::new(270, 1, 1), true).expect("inside");
    let from = Point3::new(0.1, 0.3, 0.3);
    let to = Point3::new(74.9, 0.4, 0.4);
    let hit = grid.cast_ray(from, to).expect("ray").expect("hit");
    assert_eq!(hit.cell, GridIndex::new(250, 1, 1));
    let slow = VoxelRay::through(&grid, from, to)
        .expect("ray")
        .find(|&c| grid.is_occupied(c));
    assert_eq!(Some(hit.cell), slow);
    approx::assert_relative_eq!(hit.point.x, 62.5, epsilon = 1e-9);
    approx::assert_relative_eq!(hit.distance_m, (hit.point - from).norm());
    // Backwards it meets the other one first.
    let back = grid.cast_ray(to, from).expect("ray").expect("hit");
    assert_eq!(back.cell, GridIndex::new(270, 1, 1));
    assert_eq!(
        grid.cast_ray(from, Point3::new(50.0, 0.3, 0.3))
            .expect("ray"),
        None
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Every cell the segment touches, once, in order, and no other: against the brute force
    /// on sixteenth-cell coordinates, which hit faces, edges and corners exactly.
    #[test]
    fn traversal_equals_the_brute_force(
        dims in (1u32..6, 1u32..6, 1u32..5),
        a in (-40i64..130, -40i64..130, -40i64..110),
        d in (-160i64..160, -160i64..160, -160i64..160),
        snap in 0u8..4,
    ) {
        let dims = [dims.0, dims.1, dims.2];
        // Snap some coordinates onto cell boundaries so exact touches are common.
        let mut a = [a.0, a.1, a.2];
        let mut d = [d.0, d.1, d.2];
        if snap & 1 == 1 { a = a.map(|v| v - v.rem_euclid(S)); }
        if snap & 2 == 2 { d = d.map(|v| v - v.rem_euclid(S / 2)); }
        prop_assume!(d != [0, 0, 0]);
        check(dims, a, d);
    }

    /// On arbitrary floats the traversal still lists distinct neighbouring cells, starting in
    /// the start's cell and ending in the end's when those are inside.
    #[test]
    fn arbitrary_segments_list_a_connected_chain(
        from in prop::array::uniform3(-3.0f64..13.0),
        to in prop::array::uniform3(-3.0f64..13.0),
        res in 0.1f64..2.0,
    ) {
        let grid = VoxelGrid::new([17, 9, 5], res, Point3::new(-0.3, 0.2, 0.1)).expect("grid");
        let (from, to) = (Point3::from(from), Point3::from(to));
        prop_assume!(from != to);
        let cells: Vec<_> = VoxelRay::through(&grid, from, to).expect("ray").collect();
        for w in cells.windows(2) {
            let (p, q) = (w[0].to_array(), w[1].to_array());
            prop_assert!(p != q);
            prop_assert!((0..3).all(|a| p[a].abs_diff(q[a]) <= 1), "{p:?} → {q:?}");
        }
        let mut sorted = cells.clone();
        sorted.sort();
        sorted.dedup();
        prop_assert_eq!(sorted.len(), cells.len());
        if let Ok(c) = grid.world_to_cell(from) {
            prop_assert_eq!(cells.first(), Some(&c));
        }
        if let Ok(c) = grid.world_to_cell(to) {
            let last = cells.last().expect("end inside").to_array();
            prop_assert!((0..3).all(|a| last[a].abs_diff(c.to_array()[a]) <= 1));
        }
    }

    /// `cast_ray` with its word skipping finds what a plain walk finds.
    #[test]
    fn cast_ray_agrees_with_a_plain_walk(
        seed in any::<u64>(),
        from in prop::array::uniform3(-5.0f64..140.0),
        to in prop::array::uniform3(-5.0f64..140.0),
    ) {
        let mut grid = VoxelGrid::new([130, 7, 5], 1.0, Point3::origin()).expect("grid");
        let mut s = seed | 1;
        for _ in 0..6 {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            let flat = (s % grid.cell_count() as u64) as usize;
            grid.set_flat(flat, true);
        }
        let (from, to) = (Point3::new(from[0], from[1] / 20.0, from[2] / 28.0),
                          Point3::new(to[0], to[1] / 20.0, to[2] / 28.0));
        prop_assume!(from != to);
        let fast = grid.cast_ray(from, to).expect("ray").map(|h| h.cell);
        let slow = VoxelRay::through(&grid, from, to).expect("ray").find(|&c| grid.is_occupied(c));
        prop_assert_eq!(fast, slow);
    }
}

#[test]
fn a_ray_whose_cell_coordinates_overflow_is_refused_not_walked_forever() {
    let far = Point3::new(1e308, 1e308, 1e308);
    let err = VoxelRay::new([8, 8, 8], 0.1, Point3::origin(), far, Point3::origin()).unwrap_err();
    assert!(
        matches!(err, GridError::NonFinitePoint { .. }),
        "got {err:?}"
    );
}

#[test]
fn a_nan_crossing_time_ends_the_traversal() {
    // Cell units out of range for f64 arithmetic, as only the crate-private path can pass them.
    let ray = VoxelRay::in_cell_units([8, 8, 8], [f64::INFINITY; 3], [0.0; 3]);
    assert_eq!(ray.map_or(0, Iterator::count), 0);
}
