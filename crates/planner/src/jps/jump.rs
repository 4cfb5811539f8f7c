//! Jumps: from a cell along one direction to the first cell worth expanding.

use dastar_grid::{GridIndex, VoxelGrid};

use super::rows::{Layouts, Stop, cross_axes};
use super::rules::{DIRS, ForcedCache, Rules};
use crate::moves::{DIRECTIONS, Neighbourhood};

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
    pub fn jump(&mut self, from: [u32; 3], dir: usize, occupied: u32) -> Option<([u32; 3], u32)> {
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
        let mut cell = from;
        let mut steps = 0;
        loop {
            cell = offset(cell, delta);
            steps += 1;
            if cell == self.goal || steps >= limit {
                return Some((cell, steps));
            }
            let occ = self.occupied(cell);
            if self.cache.forced(self.rules, dir, occ) != 0 {
                return Some((cell, steps));
            }
            let mut subs = self.rules.sub[dir];
            while subs != 0 {
                let e = subs.trailing_zeros() as usize;
                subs &= subs - 1;
                if self.jump(cell, e, occ).is_some() {
                    return Some((cell, steps));
                }
            }
            if occ & self.rules.required[dir] != 0 {
                return None;
            }
        }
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
