//! Jumps: from a cell along one direction to the first cell worth expanding.

use dastar_grid::{GridIndex, VoxelGrid};

use super::rows::{Layouts, Stop, cross_axes};
use super::rules::{DIRS, ForcedCache, Rules};
use crate::moves::{DIRECTIONS, Neighbourhood};
use crate::planner::Estimator;

/// What a jump needs to know: the grid, its layouts, the rules and the goal.
pub(crate) struct Jumper<'a> {
    pub grid: &'a VoxelGrid,
    pub layouts: &'a Layouts,
    pub rules: &'a Rules,
    pub cache: &'a mut ForcedCache,
    pub goal: [u32; 3],
    /// Word scans run (one per 64-cell chunk and per restart after a candidate).
    pub scans: u64,
    /// Most steps of a diagonal jump by its direction: the cell reached then is returned as a
    /// jump point, which is always safe.
    pub diagonal_limit: &'a [u32; DIRS],
    /// Jump points a diagonal jump found by its sub-jumps and went on past (cleared by the
    /// caller).
    pub found: Vec<Turn>,
}

/// What an unbounded diagonal jump needs to go on past jump points (see [`Jumper::jump`]).
pub(crate) struct Bound<'e> {
    /// Cost of the jump's start.
    pub g: f64,
    /// Length of one step along the diagonal.
    pub step_m: f64,
    /// The search's estimate.
    pub estimate: &'e Estimator,
    /// The expansion's `f` level (with the tie slack).
    pub f_limit: f64,
    /// Records the jump's passage through a cell it turns at, at that cost: false when the
    /// search already has an arrival there as good by the same direction, or a better one,
    /// whose own jumps cover everything from there on.
    pub pass: &'e mut dyn FnMut([u32; 3], f64) -> bool,
}

/// A jump point reached by a diagonal jump that turned into one of its sub-jumps: `diagonal`
/// steps along the diagonal, then `straight` steps along `dir`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Turn {
    /// The jump point.
    pub cell: [u32; 3],
    /// The sub-jump's direction.
    pub dir: u8,
    /// Steps along the diagonal to the turn.
    pub diagonal: u32,
    /// Steps along `dir` from the turn.
    pub straight: u32,
}

/// The single axis a straight direction moves along, with its sign.
#[inline]
fn straight_axis(dir: usize) -> Option<(usize, i32)> {
    let d = DIRECTIONS[dir];
    match d {
        [s, 0, 0] => Some((0, s)),
        [0, s, 0] => Some((1, s)),
        [0, 0, s] => Some((2, s)),
        _ => None,
    }
}

#[inline]
fn offset(c: [u32; 3], d: [i32; 3]) -> [u32; 3] {
    [
        c[0].wrapping_add_signed(d[0]),
        c[1].wrapping_add_signed(d[1]),
        c[2].wrapping_add_signed(d[2]),
    ]
}

impl Jumper<'_> {
    /// The occupancy of `cell`'s neighbourhood.
    #[inline]
    pub fn occupied(&self, cell: [u32; 3]) -> u32 {
        Neighbourhood::read(self.grid, cell).occupied
    }

    /// Jumps from `from` (whose neighbourhood is `occupied`) along `dir`: the first cell that is
    /// the goal, has a forced successor, or (along a diagonal) starts a sub-jump that finds one;
    /// with the number of steps. `None` when the jump runs into an obstacle first.
    ///
    /// With a `bound`, a diagonal without a step limit keeps to the expansion's `f` level. It
    /// stops at the first cell above it, a jump point expanded in its turn, as a one-cell step
    /// would be. Cells at the level would be expanded next anyway, so there, where it may turn
    /// ([`Self::can_turn`]), the jump does not stop where a straight sub-jump finds a jump point:
    /// it records that point in [`Self::found`] and goes on (Harabor and Grastien's
    /// intermediate pruning, ICAPS 2014), unless the search has passed there as cheaply before
    /// ([`Bound::pass`]).
    pub fn jump(
        &mut self,
        from: [u32; 3],
        dir: usize,
        occupied: u32,
        bound: Option<Bound>,
    ) -> Option<([u32; 3], u32)> {
        if occupied & self.rules.required[dir] != 0 {
            return None;
        }
        if self.rules.sub[dir] == 0
            && let Some((axis, sign)) = straight_axis(dir)
        {
            return self.scan(from, dir, axis, sign);
        }
        let delta = DIRECTIONS[dir];
        let limit = self.diagonal_limit[dir];
        let horizontal = delta[2] == 0;
        let mut bound = bound.filter(|_| limit == u32::MAX);
        let turns = bound.is_some() && self.can_turn(dir);
        let mut cell = from;
        let mut steps = 0;
        let mut occ = 0;
        loop {
            cell = offset(cell, delta);
            steps += 1;
            if cell == self.goal || steps >= limit {
                return Some((cell, steps));
            }
            if let Some(b) = &bound
                && b.g + f64::from(steps) * b.step_m + b.estimate.get(cell, 0.0) > b.f_limit
            {
                return Some((cell, steps));
            }
            // A cell whose neighbourhood repeats the previous one's (which was passed) has
            // nothing forced and the same `occ`: only the sub-jumps run.
            if steps == 1 || !horizontal || !self.same_neighbourhood(cell, delta) {
                occ = self.occupied(cell);
                if self.cache.forced(self.rules, dir, occ) != 0 {
                    return Some((cell, steps));
                }
            }
            let mut subs = self.rules.sub[dir];
            let mut passed = false;
            while subs != 0 {
                let e = subs.trailing_zeros() as usize;
                subs &= subs - 1;
                if let Some((point, straight)) = self.jump(cell, e, occ, None) {
                    let Some(b) = bound.as_mut().filter(|_| turns) else {
                        return Some((cell, steps));
                    };
                    if !passed {
                        if !(b.pass)(cell, b.g + f64::from(steps) * b.step_m) {
                            return None;
                        }
                        passed = true;
                    }
                    self.found.push(Turn {
                        cell: point,
                        dir: e as u8,
                        diagonal: steps,
                        straight,
                    });
                }
            }
            if occ & self.rules.required[dir] != 0 {
                return None;
            }
        }
    }

    /// Whether a jump along `dir` may turn into its sub-jumps: when every one is straight along
    /// one of its axes, so that a path that turned stays diagonal first (see `Jps::trace`), and
    /// the turn cell needs no other successor. So with 26 neighbours (either corner rule), not
    /// with 18, where a horizontal diagonal may also go on up.
    fn can_turn(&self, dir: usize) -> bool {
        let delta = DIRECTIONS[dir];
        let mut subs = self.rules.sub[dir];
        while subs != 0 {
            let e = subs.trailing_zeros() as usize;
            subs &= subs - 1;
            if straight_axis(e).is_none_or(|(axis, _)| delta[axis] == 0) {
                return false;
            }
        }
        true
    }

    /// Whether the 3×3×3 neighbourhood of `cell` is that of `cell − delta` moved along, for a
    /// horizontal diagonal `delta`: it is when both moves, along x and then along y, keep every
    /// cross-section they pass (three event bits of one x-line and of one y-line, which the
    /// sub-jumps read anyway).
    #[inline]
    fn same_neighbourhood(&self, cell: [u32; 3], delta: [i32; 3]) -> bool {
        let [x, y, z] = cell;
        // Cross-sections at x − 1..=x + 1 against those one step back along the move.
        let first = |v: u32, s: i32| i64::from(v) - 1 + i64::from(s < 0);
        self.layouts.axes[0].unchanged3(y.wrapping_add_signed(-delta[1]), z, first(x, delta[0]))
            && self.layouts.axes[1].unchanged3(x, z, first(y, delta[1]))
    }

    /// A straight jump by word scans; the exact rules run only where the surroundings change.
    fn scan(
        &mut self,
        from: [u32; 3],
        dir: usize,
        axis: usize,
        sign: i32,
    ) -> Option<([u32; 3], u32)> {
        let (b, c) = cross_axes(axis);
        let rows = &self.layouts.axes[axis];
        let len = i64::from(self.grid.dims()[axis]);
        let goal = self.goal;
        let on_line = goal[b] == from[b] && goal[c] == from[c];
        let limit = if on_line && (sign > 0) == (goal[axis] > from[axis]) {
            i64::from(goal[axis])
        } else if sign > 0 {
            len
        } else {
            -1
        };
        let mut at = from;
        loop {
            match rows.scan(
                [at[axis], at[b], at[c]],
                sign,
                self.rules.stops,
                limit,
                &mut self.scans,
            ) {
                Stop::Limit => {
                    debug_assert!(on_line, "a scan without the goal ends blocked");
                    return Some((goal, goal[axis].abs_diff(from[axis])));
                }
                Stop::Event(t) => {
                    if t < 0 || t >= len {
                        return None; // the map's edge
                    }
                    at[axis] = t as u32;
                    // Blocked: the cell before was passed, so nothing is forced there.
                    if self.grid.is_occupied(GridIndex::from(at)) {
                        return None;
                    }
                    let occ = self.occupied(at);
                    let steps = at[axis].abs_diff(from[axis]);
                    if at == goal {
                        return Some((at, steps));
                    }
                    if self.cache.forced(self.rules, dir, occ) != 0 {
                        return Some((at, steps));
                    }
                    if occ & self.rules.required[dir] != 0 {
                        return None;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dastar_grid::GridIndex;
    use nalgebra::Point3;
    use proptest::prelude::*;

    /// `same_neighbourhood` from the event bits, against both neighbourhoods read cell by
    /// cell: whenever it says so, they are equal, on random maps and every horizontal diagonal
    /// (the maps are sparse, so it often says so).
    fn check(grid: &VoxelGrid, cells: impl Iterator<Item = [u32; 3]>) -> usize {
        let layouts = Layouts::new(grid);
        let limits = [1; DIRS];
        let jumper = Jumper {
            grid,
            layouts: &layouts,
            rules: Rules::get(3, false),
            cache: &mut ForcedCache::new(),
            goal: [0; 3],
            scans: 0,
            diagonal_limit: &limits,
            found: Vec::new(),
        };
        let mut same = 0;
        let [nx, ny, nz] = grid.dims();
        for cell in cells {
            for delta in [[1, 1, 0], [1, -1, 0], [-1, 1, 0], [-1, -1, 0]] {
                let back = offset(cell, delta.map(|v| -v));
                if back[0] >= nx || back[1] >= ny || back[2] >= nz {
                    continue;
                }
                if jumper.same_neighbourhood(cell, delta) {
                    same += 1;
                    assert_eq!(
                        jumper.occupied(cell),
                        jumper.occupied(back),
                        "{cell:?} after {delta:?}"
                    );
                }
            }
        }
        same
    }

    #[test]
    fn open_space_repeats_its_neighbourhood() {
        let mut grid =
            VoxelGrid::from_occupancy([6, 6, 3], 1.0, Point3::origin(), &[false; 108]).unwrap();
        // Inside, every step repeats (the floor below repeats too); from a cell beside the
        // map's edge only the step away from it does.
        assert_eq!(check(&grid, std::iter::once([2, 2, 1])), 4);
        assert_eq!(check(&grid, std::iter::once([2, 2, 0])), 4);
        assert_eq!(check(&grid, std::iter::once([1, 1, 1])), 1);
        // An obstacle in the cell's neighbourhood and in no neighbourhood behind it where it
        // lies the same way.
        grid.set(GridIndex::new(4, 4, 2), true).unwrap();
        assert_eq!(check(&grid, std::iter::once([3, 3, 1])), 0);
        // A ceiling is the same everywhere.
        for (i, j) in (0..6).flat_map(|i| (0..6).map(move |j| (i, j))) {
            grid.set(GridIndex::new(i, j, 2), true).unwrap();
        }
        assert_eq!(check(&grid, std::iter::once([3, 3, 1])), 4);
    }

    proptest! {
        #[test]
        fn repeated_neighbourhoods_are_equal(nx in 1u32..20, ny in 1u32..20, nz in 1u32..5,
                                              seed in any::<u64>(), density in 0.0f64..0.05) {
            use rand::{RngExt, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = (nx * ny * nz) as usize;
            let occ: Vec<bool> = (0..n).map(|_| rng.random_bool(density)).collect();
            let grid = VoxelGrid::from_occupancy([nx, ny, nz], 1.0, Point3::origin(), &occ).unwrap();
            check(&grid, (0..n).map(|f| grid.cell_of_flat(f).to_array()));
        }
    }
}
