//! Which free cells can reach which: connected components of the free space, labelled per run
//! of free cells along x, so a query between two components fails at once without a search.
//!
//! Memory grows with the number of runs (about one per row plus one per obstacle crossing), not
//! with the number of cells.
//!
//! **Labels are canonical**: a component's label is the smallest flat index of its cells. Any
//! two labellings of the same grid therefore agree run for run, however they were made, which
//! is what lets [`Reachability::update`] follow a changing grid and still equal a labelling made
//! from scratch bit for bit (docs/design.md, decision 19).
//!
//! **Storage follows updates**: each row `j + ny·k` owns a slot (start, length, capacity) in a
//! pool of runs, so rewriting a few rows moves nothing else; a row that outgrows its slot moves
//! to the pool's end, and the pool is compacted once dead slots outweigh live runs. Each run
//! names a component id; ids form a union-find forest whose roots carry the label, so a merge of
//! two components relabels no run.

use dastar_grid::{GridIndex, VoxelGrid};

mod update;

/// A maximal run `[x0, x1)` of free cells in one row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Run {
    x0: u32,
    x1: u32,
}

/// Where a row's runs lie in the pool.
#[derive(Clone, Copy, Debug, Default)]
struct Slot {
    start: u32,
    len: u32,
    cap: u32,
}

/// Connected components of the free cells under a move rule.
#[derive(Clone, Debug)]
pub(crate) struct Reachability {
    dims: [u32; 3],
    /// 1 without corner cutting (face connectivity), else the most axes a step changes.
    level: u32,
    /// Slot of row `r = j + ny·k`.
    rows: Vec<Slot>,
    /// The pool of runs; only the slots' first `len` entries are live.
    runs: Vec<Run>,
    /// Component id of each pool entry.
    comp: Vec<u32>,
    /// Live runs (the pool holds these and dead slots).
    live_runs: usize,
    /// Union-find forest over component ids.
    parent: Vec<u32>,
    /// Label of a root id: the smallest flat index of a cell of its component.
    label: Vec<u32>,
    /// Ids in use after the last compaction (later updates add ids).
    compact_ids: usize,
}

/// The largest row index a component labelling allocates up front (1 GiB).
const MAX_ROW_BYTES: u128 = 1 << 30;

/// Bytes of a row's slot.
const SLOT_BYTES: u128 = 12;

impl Reachability {
    /// Refuses grid shapes whose row index would be absurd ([`SLOT_BYTES`] per row of `ny·nz`
    /// rows).
    pub fn check_dims(dims: [u32; 3]) -> crate::Result<()> {
        let bytes = (u128::from(dims[1]) * u128::from(dims[2]) + 1) * SLOT_BYTES;
        if bytes > MAX_ROW_BYTES {
            return Err(crate::PlanError::MapTooLarge {
                dims,
                what: "the free-space component index",
                bytes,
            });
        }
        Ok(())
    }

    /// Labels the free space of `grid` for steps that change at most `max_axes` coordinates.
    /// Without corner cutting a diagonal step needs the whole box it spans free, so reachability
    /// is plain face connectivity whatever the connectivity.
    pub fn new(grid: &VoxelGrid, max_axes: u32, corner_cutting: bool) -> Self {
        let level = if corner_cutting { max_axes } else { 1 };
        let [_, ny, nz] = grid.dims();
        let row_count = ny as usize * nz as usize;
        let mut rows = Vec::with_capacity(row_count);
        let mut runs = Vec::new();
        for row in 0..row_count {
            let start = runs.len() as u32;
            scan_row(grid, row, &mut runs);
            let len = runs.len() as u32 - start;
            rows.push(Slot {
                start,
                len,
                cap: len,
            });
        }
        let mut out = Self {
            dims: grid.dims(),
            level,
            rows,
            comp: vec![0; runs.len()],
            live_runs: runs.len(),
            runs,
            parent: Vec::new(),
            label: Vec::new(),
            compact_ids: 0,
        };
        // Runs lie in flat order, so with the smaller index as root, each component's root run
        // holds its first cell.
        let mut forest: Vec<u32> = (0..out.runs.len() as u32).collect();
        for row in 0..row_count {
            for &(dj, dk) in out.forward_offsets() {
                if let Some(other) = out.offset_row(row, dj, dk) {
                    out.for_each_touching_pair(row, other, |a, b| {
                        union(&mut forest, a, b);
                    });
                }
            }
        }
        let mut id_of_root = vec![u32::MAX; out.runs.len()];
        for r in 0..row_count {
            let slot = out.rows[r];
            for p in slot.start..slot.start + slot.len {
                let root = find(&mut forest, p) as usize;
                if id_of_root[root] == u32::MAX {
                    id_of_root[root] = out.parent.len() as u32;
                    out.parent.push(out.parent.len() as u32);
                    out.label.push(out.flat(r, out.runs[root].x0));
                }
                out.comp[p as usize] = id_of_root[root];
            }
        }
        out.compact_ids = out.parent.len();
        out
    }

    /// The component of a free cell inside the grid, or `None` if it is occupied.
    pub fn component(&self, cell: GridIndex) -> Option<u32> {
        let row = cell.j as usize + self.dims[1] as usize * cell.k as usize;
        self.run_at(row, cell.i)
            .map(|p| self.label[self.root(self.comp[p as usize]) as usize])
    }

    /// Heap bytes held.
    pub fn bytes(&self) -> usize {
        self.rows.capacity() * SLOT_BYTES as usize
            + self.runs.capacity() * size_of::<Run>()
            + self.comp.capacity() * 4
            + self.parent.capacity() * 4
            + self.label.capacity() * 4
    }

    /// The pool index of the run of row `row` holding `x`, if `x` is free.
    fn run_at(&self, row: usize, x: u32) -> Option<u32> {
        let slot = self.rows[row];
        let runs = self.row_runs(row);
        let n = runs.partition_point(|r| r.x1 <= x);
        (n < runs.len() && runs[n].x0 <= x).then_some(slot.start + n as u32)
    }

    /// The runs of row `row`, in x order.
    fn row_runs(&self, row: usize) -> &[Run] {
        let s = self.rows[row];
        &self.runs[s.start as usize..(s.start + s.len) as usize]
    }

    /// The flat index of cell `x` of row `row`.
    fn flat(&self, row: usize, x: u32) -> u32 {
        (row * self.dims[0] as usize + x as usize) as u32
    }

    /// The root of component id `id` (no path compression: queries stay `&self`).
    fn root(&self, mut id: u32) -> u32 {
        while self.parent[id as usize] != id {
            id = self.parent[id as usize];
        }
        id
    }

    /// Neighbour rows "ahead" of a row, as `(dj, dk)` (the others are covered from the far side).
    fn forward_offsets(&self) -> &'static [(i64, i64)] {
        if self.level >= 2 {
            &[(1, 0), (0, 1), (1, 1), (-1, 1)]
        } else {
            &[(1, 0), (0, 1)]
        }
    }

    /// Every neighbour row of a row, as `(dj, dk)`.
    fn all_offsets(&self) -> &'static [(i64, i64)] {
        if self.level >= 2 {
            &[
                (1, 0),
                (0, 1),
                (1, 1),
                (-1, 1),
                (-1, 0),
                (0, -1),
                (-1, -1),
                (1, -1),
            ]
        } else {
            &[(1, 0), (0, 1), (-1, 0), (0, -1)]
        }
    }

    /// The row `(dj, dk)` away from `row`, if inside the grid.
    fn offset_row(&self, row: usize, dj: i64, dk: i64) -> Option<usize> {
        let ny = self.dims[1] as usize;
        let (j, k) = ((row % ny) as i64 + dj, (row / ny) as i64 + dk);
        ((0..ny as i64).contains(&j) && (0..i64::from(self.dims[2])).contains(&k))
            .then(|| (j + ny as i64 * k) as usize)
    }

    /// How far along x a step to a neighbour row may also move: one cell if the rule allows one
    /// more changed axis.
    fn reach_x(&self, a: usize, b: usize) -> i64 {
        let ny = self.dims[1] as usize;
        let axes = u32::from(a % ny != b % ny) + u32::from(a / ny != b / ny);
        i64::from(axes < self.level)
    }

    /// Calls `f` on the pool indices of every pair of runs of neighbour rows `a` and `b` that a
    /// step connects.
    fn for_each_touching_pair(&self, a: usize, b: usize, mut f: impl FnMut(u32, u32)) {
        let reach_x = self.reach_x(a, b);
        let (sa, sb) = (self.rows[a], self.rows[b]);
        let (ra, rb) = (self.row_runs(a), self.row_runs(b));
        let (mut p, mut q) = (0, 0);
        while p < ra.len() && q < rb.len() {
            let (u, v) = (ra[p], rb[q]);
            if touches(u, v, reach_x) {
                f(sa.start + p as u32, sb.start + q as u32);
            }
            if u.x1 < v.x1 {
                p += 1;
            } else {
                q += 1;
            }
        }
    }

    /// Calls `f` on the pool index of every run a step from `run` (of row `row`) reaches.
    fn for_each_neighbour(&self, row: usize, run: Run, mut f: impl FnMut(usize, u32)) {
        for &(dj, dk) in self.all_offsets() {
            let Some(other) = self.offset_row(row, dj, dk) else {
                continue;
            };
            let reach_x = self.reach_x(row, other);
            let start = self.rows[other].start;
            let runs = self.row_runs(other);
            let from = runs.partition_point(|v| i64::from(v.x1) + reach_x <= i64::from(run.x0));
            for (n, &v) in runs.iter().enumerate().skip(from) {
                if !touches(run, v, reach_x) {
                    break;
                }
                f(other, start + n as u32);
            }
        }
    }

    /// Every row's runs with their labels, in flat order: what two labellings of one grid must
    /// agree on.
    #[cfg(test)]
    pub fn canonical(&self) -> RunLabels {
        let mut out = Vec::with_capacity(self.live_runs);
        for r in 0..self.rows.len() {
            let start = self.rows[r].start;
            for (n, run) in self.row_runs(r).iter().enumerate() {
                let id = self.comp[start as usize + n];
                out.push((r, run.x0, run.x1, self.label[self.root(id) as usize]));
            }
        }
        out
    }
}

/// Row, run start, run end and label of every run, in flat order.
#[cfg(test)]
pub(crate) type RunLabels = Vec<(usize, u32, u32, u32)>;

/// Whether a step joins run `u` to run `v` of a neighbour row (x offsets up to `reach_x`).
fn touches(u: Run, v: Run, reach_x: i64) -> bool {
    i64::from(u.x0) < i64::from(v.x1) + reach_x && i64::from(v.x0) < i64::from(u.x1) + reach_x
}

/// Appends the free runs of row `row` of `grid` to `out`.
fn scan_row(grid: &VoxelGrid, row: usize, out: &mut Vec<Run>) {
    let nx = grid.nx();
    let base = row * nx as usize;
    let mut x = 0u32;
    while x < nx {
        // Skip occupied cells, then take free cells, a word at a time.
        x = scan(grid, base, x, nx, true);
        if x >= nx {
            break;
        }
        let x1 = scan(grid, base, x, nx, false);
        out.push(Run { x0: x, x1 });
        x = x1;
    }
}

/// The first x ≥ `x` in the row starting at flat index `base` whose occupancy differs from
/// `occupied`, or `nx`.
fn scan(grid: &VoxelGrid, base: usize, mut x: u32, nx: u32, occupied: bool) -> u32 {
    while x < nx {
        let count = (nx - x).min(57);
        let mut bits = grid.bits_at(base + x as usize, count);
        if !occupied {
            bits = !bits & ((1u64 << count) - 1);
        }
        // `bits` has a 1 where the cell is still of the kind we skip.
        let skip = (!bits).trailing_zeros().min(count);
        x += skip;
        if skip < count {
            break;
        }
    }
    x
}

/// The root of `x`, halving paths on the way.
fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// Joins the sets of `a` and `b`; the smaller root index becomes the root.
fn union(parent: &mut [u32], a: u32, b: u32) -> u32 {
    let (ra, rb) = (find(parent, a), find(parent, b));
    let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
    parent[hi as usize] = lo;
    lo
}

#[cfg(test)]
mod tests;
