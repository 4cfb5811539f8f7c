//! Sparse cell storage: blocks of 16³ cells under a dense table, and the per-scan marks.

use super::model::LogOdds;
use crate::GridIndex;

/// Cells per block edge, as a shift.
const SHIFT: u32 = 4;
/// Cells per block.
pub(super) const BLOCK_CELLS: usize = 1 << (3 * SHIFT);
const WORDS: usize = BLOCK_CELLS / 64;

/// One block: log-odds and last-update times of its cells, which ones are known, and the free
/// and hit marks of the scan being inserted.
#[derive(Clone, Debug)]
struct Block {
    /// Block coordinates (cells / 16).
    key: [u32; 3],
    log_odds: Box<[f32]>,
    /// Seconds of each cell's last update; empty without decay.
    stamp_s: Box<[f32]>,
    known: [u64; WORDS],
    free_mark: [u64; WORDS],
    hit_mark: [u64; WORDS],
    touched: bool,
}

/// The map's cells.
#[derive(Clone, Debug)]
pub(super) struct Store {
    block_dims: [u32; 3],
    /// Block number + 1 per block of the map, 0 for none yet.
    table: Vec<u32>,
    blocks: Vec<Block>,
    /// Blocks marked in the scan being inserted.
    touched: Vec<u32>,
    decay: bool,
    known: u64,
    /// Table slot and block number of the block marked last, already in `touched`: rays
    /// mark runs of cells in one block.
    last: Option<(usize, u32)>,
}

#[inline]
fn local(cell: GridIndex) -> usize {
    let m = (1 << SHIFT) - 1;
    ((cell.i & m) | ((cell.j & m) << SHIFT) | ((cell.k & m) << (2 * SHIFT))) as usize
}

impl Store {
    pub fn new(dims: [u32; 3], decay: bool) -> Self {
        let block_dims = dims.map(|d| d.div_ceil(1 << SHIFT));
        let count = block_dims.iter().map(|&b| b as usize).product();
        Self {
            block_dims,
            table: vec![0; count],
            blocks: Vec::new(),
            touched: Vec::new(),
            decay,
            known: 0,
            last: None,
        }
    }

    #[inline]
    fn slot(&self, key: [u32; 3]) -> usize {
        let [bx, by, _] = self.block_dims.map(|b| b as usize);
        key[0] as usize + bx * (key[1] as usize + by * key[2] as usize)
    }

    fn block(&self, cell: GridIndex) -> Option<&Block> {
        let key = cell.to_array().map(|c| c >> SHIFT);
        let id = self.table[self.slot(key)];
        (id != 0).then(|| &self.blocks[id as usize - 1])
    }

    /// The block holding `cell`, allocated on first use.
    #[inline]
    fn block_mut(&mut self, cell: GridIndex) -> (u32, &mut Block) {
        let key = cell.to_array().map(|c| c >> SHIFT);
        let slot = self.slot(key);
        if self.table[slot] == 0 {
            self.blocks.push(Block {
                key,
                log_odds: vec![0.0; BLOCK_CELLS].into_boxed_slice(),
                stamp_s: vec![0.0; if self.decay { BLOCK_CELLS } else { 0 }].into_boxed_slice(),
                known: [0; WORDS],
                free_mark: [0; WORDS],
                hit_mark: [0; WORDS],
                touched: false,
            });
            self.table[slot] = self.blocks.len() as u32;
        }
        let id = self.table[slot] - 1;
        (id, &mut self.blocks[id as usize])
    }

    /// Marks `cell` (inside the map) hit or free in the scan being inserted.
    #[expect(
        clippy::inline_always,
        reason = "marking is the inner loop of a scan update; left out of line it costs a call per cell"
    )]
    #[inline(always)]
    pub fn mark(&mut self, cell: GridIndex, hit: bool) {
        let slot = self.slot(cell.to_array().map(|c| c >> SHIFT));
        let id = match self.last {
            Some((s, id)) if s == slot => id,
            _ => self.touch(cell, slot),
        };
        let block = &mut self.blocks[id as usize];
        let l = local(cell);
        let marks = if hit {
            &mut block.hit_mark
        } else {
            &mut block.free_mark
        };
        marks[l >> 6] |= 1 << (l & 63);
    }

    /// Marks free the cells of one block row given as `bits` from `row_start` (its first cell
    /// along x, at a multiple of the block edge) in the scan being inserted.
    pub fn mark_free_row(&mut self, row_start: GridIndex, bits: u16) {
        let slot = self.slot(row_start.to_array().map(|c| c >> SHIFT));
        let id = match self.last {
            Some((s, id)) if s == slot => id,
            _ => self.touch(row_start, slot),
        };
        let l = local(row_start);
        self.blocks[id as usize].free_mark[l >> 6] |= u64::from(bits) << (l & 63);
    }

    /// The block of `cell` (table slot `slot`), allocated on first use and listed as touched
    /// in this scan: the step off the hot path of [`Store::mark`].
    #[inline(never)]
    fn touch(&mut self, cell: GridIndex, slot: usize) -> u32 {
        let (id, block) = self.block_mut(cell);
        let first = !block.touched;
        block.touched = true;
        if first {
            self.touched.push(id);
        }
        self.last = Some((slot, id));
        id
    }

    /// Updates every marked cell once (hit over free) and clears the marks.
    pub fn apply_marks(&mut self, logs: &LogOdds, decay_per_s: f64, now_s: f64) {
        let mut newly_known = 0u64;
        for &id in &self.touched {
            let block = &mut self.blocks[id as usize];
            block.touched = false;
            for w in 0..WORDS {
                let hits = std::mem::take(&mut block.hit_mark[w]);
                let frees = std::mem::take(&mut block.free_mark[w]) & !hits;
                for (mut bits, delta) in [(hits, logs.hit), (frees, logs.miss)] {
                    while bits != 0 {
                        let l = w * 64 + bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        newly_known += u64::from(block.update(l, delta, logs, decay_per_s, now_s));
                    }
                }
            }
        }
        self.touched.clear();
        self.last = None;
        self.known += newly_known;
    }

    /// Sets `cell` known with log-odds `l` at `now_s`.
    pub fn set(&mut self, cell: GridIndex, l: f32, now_s: f64) {
        let (_, block) = self.block_mut(cell);
        let i = local(cell);
        let was = block.known[i >> 6] >> (i & 63) & 1 == 1;
        block.known[i >> 6] |= 1 << (i & 63);
        block.log_odds[i] = l;
        if let Some(s) = block.stamp_s.get_mut(i) {
            *s = now_s as f32;
        }
        self.known += u64::from(!was);
    }

    /// The log-odds of `cell` (inside the map) now, `None` when unknown.
    pub fn log_odds(
        &self,
        cell: GridIndex,
        logs: &LogOdds,
        decay_per_s: f64,
        now_s: f64,
    ) -> Option<f32> {
        let block = self.block(cell)?;
        let i = local(cell);
        if block.known[i >> 6] >> (i & 63) & 1 == 0 {
            return None;
        }
        let stamp = block.stamp_s.get(i).copied().unwrap_or(0.0);
        logs.decayed(block.log_odds[i], stamp, decay_per_s, now_s)
    }

    /// Known cells not forgotten by decay.
    pub fn known_count(&self, logs: &LogOdds, decay_per_s: f64, now_s: f64) -> u64 {
        if !self.decay || decay_per_s <= 0.0 {
            return self.known;
        }
        let mut n = 0;
        for block in &self.blocks {
            for (w, &word) in block.known.iter().enumerate() {
                let mut bits = word;
                while bits != 0 {
                    let i = w * 64 + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let l = logs.decayed(block.log_odds[i], block.stamp_s[i], decay_per_s, now_s);
                    n += u64::from(l.is_some());
                }
            }
        }
        n
    }

    /// Calls `visit(block)` on every allocated block that holds a cell of the box `lo..hi`
    /// (cell coordinates, end exclusive, every side at least one cell).
    fn for_each_block_in(&self, lo: [u32; 3], hi: [u32; 3], mut visit: impl FnMut(&Block)) {
        let (blo, bhi) = (lo.map(|c| c >> SHIFT), hi.map(|c| (c - 1) >> SHIFT));
        for bz in blo[2]..=bhi[2] {
            for by in blo[1]..=bhi[1] {
                for bx in blo[0]..=bhi[0] {
                    let id = self.table[self.slot([bx, by, bz])];
                    if id != 0 {
                        visit(&self.blocks[id as usize - 1]);
                    }
                }
            }
        }
    }

    /// Calls `visit(cell, (log_odds, stamp_s))` on every known cell in the `dims` cells from
    /// `first`, as stored (decay not applied), block by block.
    pub fn for_each_known(
        &self,
        first: GridIndex,
        dims: [u32; 3],
        mut visit: impl FnMut(GridIndex, (f32, f32)),
    ) {
        let lo = first.to_array();
        let hi = [0, 1, 2].map(|a| lo[a] + dims[a]);
        if (0..3).any(|a| dims[a] == 0) {
            return;
        }
        self.for_each_block_in(lo, hi, |block| {
            for (w, &word) in block.known.iter().enumerate() {
                let mut bits = word;
                while bits != 0 {
                    let i = w * 64 + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let m = (1 << SHIFT) - 1;
                    let c = [0, 1, 2]
                        .map(|a| (block.key[a] << SHIFT) + ((i as u32 >> (a as u32 * SHIFT)) & m));
                    if (0..3).all(|a| c[a] >= lo[a] && c[a] < hi[a]) {
                        let stamp = block.stamp_s.get(i).copied().unwrap_or(0.0);
                        visit(GridIndex::from(c), (block.log_odds[i], stamp));
                    }
                }
            }
        });
    }

    /// Calls `visit(row_start, mask)` for every row of the `dims` cells from `first` that holds a
    /// known cell whose stored log-odds is above `threshold` (decay not applied): `row_start` is
    /// the row's first cell inside the box along x, and bit `b` of `mask` is the cell `b` further
    /// along x. A row lies in one block, so its mask has at most 16 bits.
    pub fn for_each_occupied_row(
        &self,
        first: GridIndex,
        dims: [u32; 3],
        threshold: f32,
        mut visit: impl FnMut(GridIndex, u64),
    ) {
        const EDGE: u32 = 1 << SHIFT;
        let lo = first.to_array();
        let hi = [0, 1, 2].map(|a| lo[a] + dims[a]);
        if (0..3).any(|a| dims[a] == 0) {
            return;
        }
        self.for_each_block_in(lo, hi, |block| {
            let base = block.key.map(|b| b << SHIFT);
            // The block's cells inside the box along each axis; along x as a 16-bit window.
            let (x0, x1) = (lo[0].saturating_sub(base[0]), (hi[0] - base[0]).min(EDGE));
            let window = ((1u64 << x1) - 1) & !((1u64 << x0) - 1);
            let (y0, y1) = (lo[1].saturating_sub(base[1]), (hi[1] - base[1]).min(EDGE));
            let (z0, z1) = (lo[2].saturating_sub(base[2]), (hi[2] - base[2]).min(EDGE));
            for z in z0..z1 {
                for y in y0..y1 {
                    let row = ((z << SHIFT | y) << SHIFT) as usize;
                    let known = (block.known[row / 64] >> (row % 64)) & window;
                    if known == 0 {
                        continue;
                    }
                    let mut mask = 0u64;
                    for (x, &l) in block.log_odds[row..row + EDGE as usize].iter().enumerate() {
                        mask |= u64::from(l > threshold) << x;
                    }
                    let mask = (mask & known) >> x0;
                    if mask != 0 {
                        visit(GridIndex::new(base[0] + x0, base[1] + y, base[2] + z), mask);
                    }
                }
            }
        });
    }

    /// Bytes of the table, the blocks and the scratch list.
    pub fn memory_bytes(&self) -> usize {
        let per_block = std::mem::size_of::<Block>()
            + BLOCK_CELLS * std::mem::size_of::<f32>() * (1 + usize::from(self.decay));
        self.table.capacity() * std::mem::size_of::<u32>()
            + self.blocks.capacity() * std::mem::size_of::<Block>()
            + self.blocks.len() * (per_block - std::mem::size_of::<Block>())
            + self.touched.capacity() * std::mem::size_of::<u32>()
    }
}

impl Block {
    /// One update of local cell `i`; returns whether the cell was unknown before.
    #[inline]
    fn update(
        &mut self,
        i: usize,
        delta: f32,
        logs: &LogOdds,
        decay_per_s: f64,
        now_s: f64,
    ) -> bool {
        let bit = 1u64 << (i & 63);
        let known = self.known[i >> 6] & bit != 0;
        let before = if known {
            let stamp = self.stamp_s.get(i).copied().unwrap_or(0.0);
            // Forgotten by decay: starts again from 0, as a new cell.
            logs.decayed(self.log_odds[i], stamp, decay_per_s, now_s)
                .unwrap_or(0.0)
        } else {
            0.0
        };
        self.log_odds[i] = logs.updated(before, delta);
        if let Some(s) = self.stamp_s.get_mut(i) {
            *s = now_s as f32;
        }
        self.known[i >> 6] |= bit;
        !known
    }
}
