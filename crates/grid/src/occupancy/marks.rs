//! The free marks of one scan as a dense bit set over the box of cells its rays reach.
//!
//! A scan's rays share most of their cells near the sensor (at 1 m cells and 1024 azimuths,
//! neighbouring rays are less than a cell apart for the first 160 m), so most marks land on cells
//! already marked. A dense bit per cell of the scan's box makes each mark one shift and one `or`
//! in a small, cache-resident array, where the per-block marks look the block up first. The box
//! is flushed into the blocks' marks row by row (16 cells, one block row, at a time) before they
//! are applied, so the update itself is unchanged.

use crate::GridIndex;

/// Cells per block edge, as in the store.
const EDGE: u32 = 16;

/// The free marks of the scan being inserted, one bit per cell of a box.
#[derive(Clone, Debug, Default)]
pub(super) struct BoxMarks {
    /// First cell of the box; its x is a multiple of the block edge.
    lo: [u32; 3],
    /// Cells of the box per axis; x a multiple of 64, so a word is 4 block rows.
    n: [u32; 3],
    /// One bit per cell, x fastest.
    words: Vec<u64>,
    /// Cells marked outside the box, to be marked in the blocks (none when the box holds
    /// every ray, as [`super::OccupancyMap`] sizes it).
    pub stray: Vec<GridIndex>,
}

impl BoxMarks {
    /// Starts a scan whose rays stay in the cells `lo..hi` (end exclusive, inside a map of
    /// `dims`): clears the marks and sizes the box to hold them.
    pub fn begin(&mut self, lo: [u32; 3], hi: [u32; 3]) {
        let x0 = lo[0] / EDGE * EDGE;
        let nx = (hi[0] - x0).div_ceil(64) * 64;
        self.lo = [x0, lo[1], lo[2]];
        self.n = [nx, hi[1] - lo[1], hi[2] - lo[2]];
        let words = self.cells() / 64;
        self.words.clear();
        self.words.resize(words, 0);
        self.stray.clear();
    }

    /// Moves the marks of `other` (a box begun alike) into these.
    pub fn absorb(&mut self, other: &mut Self) {
        debug_assert_eq!((self.lo, self.n), (other.lo, other.n));
        for (w, o) in self.words.iter_mut().zip(&mut other.words) {
            *w |= std::mem::take(o);
        }
        self.stray.append(&mut other.stray);
    }

    /// Cells of the box.
    pub fn cells(&self) -> usize {
        self.n.iter().map(|&n| n as usize).product()
    }

    /// Cells a box from `lo` to `hi` would have, as [`BoxMarks::begin`] sizes it.
    pub fn cells_of(lo: [u32; 3], hi: [u32; 3]) -> u64 {
        let x0 = lo[0] / EDGE * EDGE;
        u64::from(hi[0] - x0).div_ceil(64)
            * 64
            * u64::from(hi[1] - lo[1])
            * u64::from(hi[2] - lo[2])
    }

    /// Marks `cell` free, in the box or, outside it, in the stray cells.
    #[expect(
        clippy::inline_always,
        reason = "marking is the inner loop of a scan update; left out of line it costs a call per cell"
    )]
    #[inline(always)]
    pub fn mark_or_stray(&mut self, cell: GridIndex) {
        if !self.mark(cell) {
            self.stray.push(cell);
        }
    }

    /// Marks `cell` free; false (nothing marked) when it lies outside the box.
    #[expect(
        clippy::inline_always,
        reason = "marking is the inner loop of a scan update; left out of line it costs a call per cell"
    )]
    #[inline(always)]
    pub fn mark(&mut self, cell: GridIndex) -> bool {
        let x = cell.i.wrapping_sub(self.lo[0]);
        let y = cell.j.wrapping_sub(self.lo[1]);
        let z = cell.k.wrapping_sub(self.lo[2]);
        if x >= self.n[0] || y >= self.n[1] || z >= self.n[2] {
            return false;
        }
        let flat = x as usize + self.n[0] as usize * (y as usize + self.n[1] as usize * z as usize);
        self.words[flat >> 6] |= 1 << (flat & 63);
        true
    }

    /// Calls `visit(row_start, bits)` for every block row (16 cells along x in one block) with a
    /// mark, `row_start` its first cell and bit `b` of `bits` the cell `b` further along x, and
    /// clears the marks.
    pub fn drain_rows(&mut self, mut visit: impl FnMut(GridIndex, u16)) {
        let row_words = self.n[0] as usize / 64;
        let ny = self.n[1] as usize;
        for (w, word) in self.words.iter_mut().enumerate() {
            let bits = std::mem::take(word);
            if bits == 0 {
                continue;
            }
            let (x_word, row) = (w % row_words, w / row_words);
            let (y, z) = (row % ny, row / ny);
            for q in 0..4 {
                let chunk = (bits >> (16 * q)) as u16;
                if chunk != 0 {
                    let x = self.lo[0] + (x_word * 64 + q * 16) as u32;
                    visit(
                        GridIndex::new(x, self.lo[1] + y as u32, self.lo[2] + z as u32),
                        chunk,
                    );
                }
            }
        }
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.words.capacity() * std::mem::size_of::<u64>()
            + self.stray.capacity() * std::mem::size_of::<GridIndex>()
    }
}
