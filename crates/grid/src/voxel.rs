//! The bit-packed occupancy grid.

use std::sync::Arc;

use nalgebra::Point3;

use crate::{GridError, GridIndex, Result};

/// The most cells a grid may have: every flat index fits in a `u32`, which keeps search
/// state small. At one bit per cell such a grid needs 512 MiB of occupancy.
pub const MAX_CELLS: u64 = u32::MAX as u64;

/// A 3D occupancy grid, one bit per cell (set = occupied).
///
/// Cell `(i, j, k)` covers `origin + [i, i+1) × [j, j+1) × [k, k+1) · resolution` in the world
/// frame (ENU, metres); its flat index is `i + nx·(j + ny·k)`. The bits are shared: cloning a grid
/// is cheap, and the first write to a clone copies them.
///
/// ```
/// use dastar_grid::{GridIndex, VoxelGrid};
/// use nalgebra::Point3;
///
/// let mut grid = VoxelGrid::new([10, 8, 4], 0.5, Point3::origin())?;
/// grid.set(GridIndex::new(2, 3, 1), true)?;
/// assert_eq!(grid.occupied_count(), 1);
/// let cell = grid.world_to_cell(Point3::new(1.2, 1.7, 0.6))?;
/// assert_eq!(cell, GridIndex::new(2, 3, 1));
/// assert!(grid.is_occupied(cell));
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct VoxelGrid {
    dims: [u32; 3],
    resolution_m: f64,
    origin: Point3<f64>,
    bits: Arc<Vec<u64>>,
}

impl VoxelGrid {
    /// An all-free grid of `dims = [nx, ny, nz]` cells of `resolution_m` metres, its min corner at
    /// `origin`.
    ///
    /// # Errors
    /// [`GridError::EmptyGrid`] for a zero dimension, [`GridError::TooManyCells`] past
    /// [`MAX_CELLS`] (checked before allocating), [`GridError::InvalidResolution`] and
    /// [`GridError::NonFinitePoint`] for a bad resolution or origin.
    pub fn new(dims: [u32; 3], resolution_m: f64, origin: Point3<f64>) -> Result<Self> {
        let cells = checked_cell_count([dims[0] as u64, dims[1] as u64, dims[2] as u64])?;
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(GridError::InvalidResolution {
                value: resolution_m,
            });
        }
        check_finite("grid origin", &origin)?;
        Ok(Self {
            dims,
            resolution_m,
            origin,
            bits: Arc::new(vec![0; cells.div_ceil(64)]),
        })
    }

    /// A grid from one `bool` per cell in flat order (`i` fastest, then `j`, then `k`), `true` =
    /// occupied.
    ///
    /// # Errors
    /// As [`VoxelGrid::new`], and [`GridError::OccupancyLength`] when `occupied` has the wrong
    /// length.
    pub fn from_occupancy(
        dims: [u32; 3],
        resolution_m: f64,
        origin: Point3<f64>,
        occupied: &[bool],
    ) -> Result<Self> {
        let mut grid = Self::new(dims, resolution_m, origin)?;
        if occupied.len() != grid.cell_count() {
            return Err(GridError::OccupancyLength {
                expected: grid.cell_count(),
                actual: occupied.len(),
                nx: dims[0],
                ny: dims[1],
                nz: dims[2],
            });
        }
        let bits = Arc::make_mut(&mut grid.bits);
        for (word, chunk) in bits.iter_mut().zip(occupied.chunks(64)) {
            *word = chunk
                .iter()
                .enumerate()
                .fold(0u64, |w, (b, &occ)| w | (u64::from(occ) << b));
        }
        Ok(grid)
    }

    /// A grid with the same dimensions, resolution and origin as `self`, all free.
    #[must_use]
    pub fn empty_like(&self) -> Self {
        Self {
            bits: Arc::new(vec![0; self.bits.len()]),
            ..self.clone()
        }
    }

    /// Cells along x, y and z.
    pub fn dims(&self) -> [u32; 3] {
        self.dims
    }

    /// Cells along x.
    pub fn nx(&self) -> u32 {
        self.dims[0]
    }

    /// Cells along y.
    pub fn ny(&self) -> u32 {
        self.dims[1]
    }

    /// Cells along z.
    pub fn nz(&self) -> u32 {
        self.dims[2]
    }

    /// Edge length of one cell, metres.
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    /// World position of the grid's min corner, metres.
    pub fn origin(&self) -> Point3<f64> {
        self.origin
    }

    /// World position of the grid's max corner, metres.
    pub fn max_corner(&self) -> Point3<f64> {
        self.origin
            + nalgebra::Vector3::new(
                f64::from(self.dims[0]),
                f64::from(self.dims[1]),
                f64::from(self.dims[2]),
            ) * self.resolution_m
    }

    /// Number of cells, `nx·ny·nz`.
    pub fn cell_count(&self) -> usize {
        self.dims[0] as usize * self.dims[1] as usize * self.dims[2] as usize
    }

    /// Number of occupied cells.
    pub fn occupied_count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Bytes of occupancy storage (one bit per cell, rounded up to 64-bit words).
    pub fn occupancy_bytes(&self) -> usize {
        self.bits.len() * 8
    }

    /// Whether `cell` lies inside the grid.
    pub fn contains(&self, cell: GridIndex) -> bool {
        cell.i < self.dims[0] && cell.j < self.dims[1] && cell.k < self.dims[2]
    }

    /// The flat index of `cell`, or `None` outside the grid.
    pub fn flat_index(&self, cell: GridIndex) -> Option<usize> {
        self.contains(cell).then(|| self.flat_index_unchecked(cell))
    }

    /// The flat index of a cell known to be inside the grid.
    #[inline]
    pub fn flat_index_unchecked(&self, cell: GridIndex) -> usize {
        debug_assert!(self.contains(cell), "cell {cell} outside {:?}", self.dims);
        cell.i as usize
            + self.dims[0] as usize * (cell.j as usize + self.dims[1] as usize * cell.k as usize)
    }

    /// The cell of a flat index (`flat < cell_count()`).
    #[inline]
    pub fn cell_of_flat(&self, flat: usize) -> GridIndex {
        debug_assert!(flat < self.cell_count(), "flat index {flat} out of range");
        let nx = self.dims[0] as usize;
        let ny = self.dims[1] as usize;
        GridIndex::new(
            (flat % nx) as u32,
            ((flat / nx) % ny) as u32,
            (flat / (nx * ny)) as u32,
        )
    }

    /// The cell, or [`GridError::CellOutsideGrid`].
    pub fn check_cell(&self, cell: GridIndex) -> Result<GridIndex> {
        if self.contains(cell) {
            Ok(cell)
        } else {
            Err(self.outside(cell))
        }
    }

    fn outside(&self, cell: GridIndex) -> GridError {
        GridError::CellOutsideGrid {
            cell,
            nx: self.dims[0],
            ny: self.dims[1],
            nz: self.dims[2],
        }
    }

    /// Whether `cell` is occupied; cells outside the grid are reported occupied (nothing may
    /// stand or move there).
    #[inline]
    pub fn is_occupied(&self, cell: GridIndex) -> bool {
        self.flat_index(cell)
            .is_none_or(|f| self.is_occupied_flat(f))
    }

    /// Whether the cell with flat index `flat` is occupied (`flat < cell_count()`).
    #[inline]
    pub fn is_occupied_flat(&self, flat: usize) -> bool {
        (self.bits[flat >> 6] >> (flat & 63)) & 1 == 1
    }

    /// Marks `cell` occupied or free.
    ///
    /// # Errors
    /// [`GridError::CellOutsideGrid`] when `cell` is outside the grid.
    pub fn set(&mut self, cell: GridIndex, occupied: bool) -> Result<()> {
        let flat = self.flat_index(cell).ok_or_else(|| self.outside(cell))?;
        self.set_flat(flat, occupied);
        Ok(())
    }

    /// Marks the cell with flat index `flat` occupied or free (`flat < cell_count()`).
    #[inline]
    pub fn set_flat(&mut self, flat: usize, occupied: bool) {
        let bits = Arc::make_mut(&mut self.bits);
        let mask = 1u64 << (flat & 63);
        if occupied {
            bits[flat >> 6] |= mask;
        } else {
            bits[flat >> 6] &= !mask;
        }
    }

    /// Marks `len` consecutive cells from flat index `start` occupied or free, a word at a time
    /// (`start + len ≤ cell_count()`).
    pub fn fill_flat_range(&mut self, start: usize, len: usize, occupied: bool) {
        debug_assert!(start + len <= self.cell_count(), "range past the grid");
        let bits = Arc::make_mut(&mut self.bits);
        let (mut f, end) = (start, start + len);
        while f < end {
            let (word, bit) = (f >> 6, f & 63);
            let n = (64 - bit).min(end - f);
            let mask = if n == 64 {
                u64::MAX
            } else {
                ((1u64 << n) - 1) << bit
            };
            if occupied {
                bits[word] |= mask;
            } else {
                bits[word] &= !mask;
            }
            f += n;
        }
    }

    /// Marks occupied the cells of the set bits of `bits`, bit `b` being flat index `flat + b`,
    /// leaving the other cells as they are (a bitwise OR of 64 cells, at any bit offset).
    ///
    /// Bits that would land past the last cell (flat index `≥ cell_count()`) are ignored, as
    /// [`VoxelGrid::bits_at`] reads them as zero; so is all of `bits` when `flat ≥
    /// cell_count()`. Nothing past the grid is ever written, so the padding bits of
    /// [`VoxelGrid::words`] stay zero. Writing no bits leaves shared bits shared.
    ///
    /// ```
    /// use dastar_grid::VoxelGrid;
    /// use nalgebra::Point3;
    ///
    /// let mut grid = VoxelGrid::new([100, 1, 1], 1.0, Point3::origin())?;
    /// grid.or_bits_at(60, 0b1011);
    /// assert_eq!(grid.occupied_flat().collect::<Vec<_>>(), vec![60, 61, 63]);
    /// // Cells 100 and up do not exist: only cell 99 is marked.
    /// grid.or_bits_at(99, 0b111);
    /// assert_eq!(grid.occupied_count(), 4);
    /// assert!(grid.is_occupied_flat(99));
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    #[inline]
    pub fn or_bits_at(&mut self, flat: usize, bits: u64) {
        let cells = self.cell_count();
        if flat >= cells {
            return;
        }
        let left = cells - flat; // cells from `flat` to the end of the grid, ≥ 1
        let bits = if left < 64 {
            bits & ((1u64 << left) - 1)
        } else {
            bits
        };
        if bits == 0 {
            return;
        }
        let (word, shift) = (flat >> 6, flat & 63);
        let words = Arc::make_mut(&mut self.bits);
        words[word] |= bits << shift;
        // The bits shifted out of `word` belong to the next one; a set one there is a cell
        // below `cells` (the mask above), so that word exists.
        if shift != 0 {
            let high = bits >> (64 - shift);
            if high != 0 {
                words[word + 1] |= high;
            }
        }
    }

    /// Swaps occupied and free in every cell.
    pub fn invert(&mut self) {
        let cells = self.cell_count();
        let bits = Arc::make_mut(&mut self.bits);
        for w in bits.iter_mut() {
            *w = !*w;
        }
        // Keep the padding bits past the last cell zero.
        if let (false, Some(last)) = (cells.is_multiple_of(64), bits.last_mut()) {
            *last &= (1u64 << (cells % 64)) - 1;
        }
    }

    /// The occupancy bit words: bit `f & 63` of word `f >> 6` is cell `f`. Bits past the last cell
    /// are zero. For fast readers such as the planner.
    pub fn words(&self) -> &[u64] {
        &self.bits
    }

    /// The occupancy bit words for writing (unshared first), as [`VoxelGrid::words`]. Callers
    /// keep the padding bits past the last cell zero.
    pub(crate) fn words_mut(&mut self) -> &mut [u64] {
        Arc::make_mut(&mut self.bits).as_mut_slice()
    }

    /// `count` (≤ 57) consecutive occupancy bits starting at flat index `flat`, bit 0 = `flat`.
    /// Bits past the end of the grid read as zero.
    #[inline]
    pub fn bits_at(&self, flat: usize, count: u32) -> u64 {
        debug_assert!(count <= 57, "bits_at reads at most 57 bits");
        let word = flat >> 6;
        let shift = flat & 63;
        let lo = self.bits.get(word).copied().unwrap_or(0) >> shift;
        let hi = if shift == 0 {
            0
        } else {
            self.bits.get(word + 1).copied().unwrap_or(0) << (64 - shift)
        };
        (lo | hi) & ((1u64 << count) - 1)
    }

    /// Flat indices of the occupied cells, ascending.
    pub fn occupied_flat(&self) -> impl Iterator<Item = usize> + '_ {
        self.bits.iter().enumerate().flat_map(|(w, &word)| {
            let mut rest = word;
            std::iter::from_fn(move || {
                (rest != 0).then(|| {
                    let b = rest.trailing_zeros() as usize;
                    rest &= rest - 1;
                    w * 64 + b
                })
            })
        })
    }

    /// The occupied cells, in flat order.
    pub fn occupied_cells(&self) -> impl Iterator<Item = GridIndex> + '_ {
        self.occupied_flat().map(|f| self.cell_of_flat(f))
    }

    /// One `bool` per cell in flat order (`true` = occupied).
    pub fn to_bools(&self) -> Vec<bool> {
        (0..self.cell_count())
            .map(|f| self.is_occupied_flat(f))
            .collect()
    }

    /// The cell containing world point `p`.
    ///
    /// # Errors
    /// [`GridError::NonFinitePoint`] for NaN or infinite coordinates and
    /// [`GridError::PointOutsideMap`] outside `[origin, max_corner)`.
    pub fn world_to_cell(&self, p: Point3<f64>) -> Result<GridIndex> {
        check_finite("point", &p)?;
        let rel = (p - self.origin) / self.resolution_m;
        let max = self.max_corner();
        let mut idx = [0u32; 3];
        for axis in 0..3 {
            // The bounds test is on world coordinates, so it agrees with `max_corner` exactly;
            // the division may round a point just inside onto the next cell, hence the clamp.
            let c = rel[axis].floor().min(f64::from(self.dims[axis] - 1));
            if p[axis] < self.origin[axis] || p[axis] >= max[axis] {
                return Err(GridError::PointOutsideMap {
                    x: p.x,
                    y: p.y,
                    z: p.z,
                    min: self.origin.coords.into(),
                    max: max.coords.into(),
                });
            }
            idx[axis] = c.max(0.0) as u32;
        }
        Ok(GridIndex::from(idx))
    }

    /// World position of the centre of `cell`.
    ///
    /// # Errors
    /// [`GridError::CellOutsideGrid`] when `cell` is outside the grid.
    pub fn cell_center(&self, cell: GridIndex) -> Result<Point3<f64>> {
        self.check_cell(cell)?;
        Ok(self.cell_center_unchecked(cell))
    }

    /// World position of the centre of `cell`, which need not lie inside the grid.
    #[inline]
    pub fn cell_center_unchecked(&self, cell: GridIndex) -> Point3<f64> {
        self.origin
            + nalgebra::Vector3::new(
                f64::from(cell.i) + 0.5,
                f64::from(cell.j) + 0.5,
                f64::from(cell.k) + 0.5,
            ) * self.resolution_m
    }

    /// The union of `self` and `other` (occupied where either is).
    ///
    /// # Errors
    /// [`GridError::OccupancyLength`] when the dimensions differ.
    pub fn union(&self, other: &Self) -> Result<Self> {
        if self.dims != other.dims {
            return Err(GridError::OccupancyLength {
                expected: self.cell_count(),
                actual: other.cell_count(),
                nx: self.dims[0],
                ny: self.dims[1],
                nz: self.dims[2],
            });
        }
        let mut out = self.clone();
        for (a, b) in Arc::make_mut(&mut out.bits)
            .iter_mut()
            .zip(other.bits.iter())
        {
            *a |= b;
        }
        Ok(out)
    }
}

/// `nx·ny·nz`, refused when zero or past [`MAX_CELLS`], before anything is allocated.
///
/// # Errors
/// [`GridError::EmptyGrid`] or [`GridError::TooManyCells`].
pub fn checked_cell_count([nx, ny, nz]: [u64; 3]) -> Result<usize> {
    if nx == 0 || ny == 0 || nz == 0 {
        return Err(GridError::EmptyGrid { nx, ny, nz });
    }
    // Each factor is clamped first so the product cannot overflow even for u64::MAX dims.
    let clamp = |v: u64| u128::from(v.min(u64::from(u32::MAX) + 1));
    let cells = clamp(nx) * clamp(ny) * clamp(nz);
    if cells > u128::from(MAX_CELLS)
        || nx > u64::from(u32::MAX)
        || ny > u64::from(u32::MAX)
        || nz > u64::from(u32::MAX)
    {
        return Err(GridError::TooManyCells {
            nx,
            ny,
            nz,
            cells,
            max: MAX_CELLS,
        });
    }
    Ok(cells as usize)
}

/// [`GridError::NonFinitePoint`] unless every coordinate of `p` is finite.
pub(crate) fn check_finite(what: &'static str, p: &Point3<f64>) -> Result<()> {
    if p.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(GridError::NonFinitePoint {
            what,
            x: p.x,
            y: p.y,
            z: p.z,
        })
    }
}

pub(crate) mod window;

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn a1_sized_grid_fits_in_about_11_mb() {
        let grid =
            VoxelGrid::new([896, 390, 255], 1.0, Point3::origin()).expect("A1 dims are valid");
        assert_eq!(grid.cell_count(), 89_107_200);
        assert!(
            grid.occupancy_bytes() <= 11_200_000,
            "{} bytes",
            grid.occupancy_bytes()
        );
    }

    #[test]
    fn empty_and_absurd_dimensions_are_refused_before_allocating() {
        assert!(matches!(
            VoxelGrid::new([0, 5, 5], 1.0, Point3::origin()),
            Err(GridError::EmptyGrid { .. })
        ));
        assert!(matches!(
            VoxelGrid::new([u32::MAX, u32::MAX, u32::MAX], 1.0, Point3::origin()),
            Err(GridError::TooManyCells { .. })
        ));
    }

    #[test]
    fn bad_resolution_and_origin_are_refused() {
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                VoxelGrid::new([2, 2, 2], r, Point3::origin()),
                Err(GridError::InvalidResolution { .. })
            ));
        }
        let err = VoxelGrid::new([2, 2, 2], 1.0, Point3::new(f64::NAN, 0.0, 0.0)).unwrap_err();
        assert!(matches!(err, GridError::NonFinitePoint { .. }));
    }

    #[test]
    fn occupancy_length_is_checked() {
        let err =
            VoxelGrid::from_occupancy([2, 2, 2], 1.0, Point3::origin(), &[false; 7]).unwrap_err();
        assert!(err.to_string().contains("needs 8"), "{err}");
    }

    #[test]
    fn world_points_outside_the_map_fail_cleanly() {
        let grid = VoxelGrid::new([4, 4, 4], 0.5, Point3::new(-1.0, 0.0, 0.0)).unwrap();
        assert!(grid.world_to_cell(Point3::new(-1.0, 0.0, 0.0)).is_ok());
        assert!(matches!(
            grid.world_to_cell(Point3::new(1.0, 0.0, 0.0)),
            Err(GridError::PointOutsideMap { .. })
        ));
        assert!(matches!(
            grid.world_to_cell(Point3::new(-1.01, 0.0, 0.0)),
            Err(GridError::PointOutsideMap { .. })
        ));
        assert!(matches!(
            grid.world_to_cell(Point3::new(0.0, f64::NAN, 0.0)),
            Err(GridError::NonFinitePoint { .. })
        ));
        assert!(matches!(
            grid.cell_center(GridIndex::new(4, 0, 0)),
            Err(GridError::CellOutsideGrid { .. })
        ));
        assert!(
            grid.is_occupied(GridIndex::new(9, 9, 9)),
            "outside counts as occupied"
        );
    }

    #[test]
    fn world_to_cell_agrees_with_max_corner_at_the_edge() {
        let grid = VoxelGrid::new([10, 7, 7], 0.3, Point3::new(-1.0, 0.3, 0.3)).unwrap();
        let max = grid.max_corner();
        let inside = Point3::new(max.x.next_down(), max.y.next_down(), max.z.next_down());
        assert_eq!(grid.world_to_cell(inside).unwrap(), GridIndex::new(9, 6, 6));
        assert!(grid.world_to_cell(max).is_err());
        assert_eq!(
            grid.world_to_cell(grid.origin()).unwrap(),
            GridIndex::new(0, 0, 0)
        );
        let below = Point3::new(grid.origin().x.next_down(), 0.5, 0.5);
        assert!(grid.world_to_cell(below).is_err());
    }

    #[test]
    fn bits_at_reads_across_word_boundaries() {
        let mut grid = VoxelGrid::new([100, 1, 1], 1.0, Point3::origin()).unwrap();
        for f in [62, 63, 64, 66, 99] {
            grid.set_flat(f, true);
        }
        assert_eq!(grid.bits_at(62, 5), 0b10111);
        assert_eq!(grid.bits_at(98, 3), 0b010, "bits past the end read zero");
        assert_eq!(
            grid.occupied_flat().collect::<Vec<_>>(),
            vec![62, 63, 64, 66, 99]
        );
    }

    #[test]
    fn filling_ranges_and_inverting_keep_padding_clear() {
        let mut grid = VoxelGrid::new([10, 10, 1], 1.0, Point3::origin()).unwrap();
        grid.fill_flat_range(3, 70, true);
        assert_eq!(
            grid.occupied_flat().collect::<Vec<_>>(),
            (3..73).collect::<Vec<_>>()
        );
        grid.fill_flat_range(10, 5, false);
        assert_eq!(grid.occupied_count(), 65);
        grid.invert();
        assert_eq!(grid.occupied_count(), 35, "100 cells, 65 were occupied");
        assert_eq!(grid.words()[1] >> 36, 0, "padding bits stay zero");
    }

    /// The occupied flat indices after OR-ing `bits` at `flat` into `grid`.
    fn after_or(mut grid: VoxelGrid, flat: usize, bits: u64) -> Vec<usize> {
        grid.or_bits_at(flat, bits);
        grid.occupied_flat().collect()
    }

    #[test]
    fn or_bits_at_a_word_boundary_sets_that_word() {
        let grid = VoxelGrid::new([200, 1, 1], 1.0, Point3::origin()).unwrap();
        assert_eq!(
            after_or(grid.clone(), 64, u64::MAX),
            (64..128).collect::<Vec<_>>()
        );
        assert_eq!(
            after_or(grid, 0, (1 << 63) | 0b101),
            vec![0, 2, 63],
            "bit b is cell flat + b"
        );
    }

    #[test]
    fn or_bits_at_an_offset_inside_a_word() {
        let grid = VoxelGrid::new([200, 1, 1], 1.0, Point3::origin()).unwrap();
        assert_eq!(after_or(grid, 70, 0b1_0011), vec![70, 71, 74]);
    }

    #[test]
    fn or_bits_straddling_two_words_split_between_them() {
        let grid = VoxelGrid::new([200, 1, 1], 1.0, Point3::origin()).unwrap();
        assert_eq!(
            after_or(grid.clone(), 100, u64::MAX),
            (100..164).collect::<Vec<_>>()
        );
        assert_eq!(
            after_or(grid, 60, (1 << 63) | (1 << 4) | (1 << 3) | 1),
            vec![60, 63, 64, 123],
            "bits 3 and 4 sit either side of the boundary at 64"
        );
    }

    #[test]
    fn or_bits_keep_the_cells_already_occupied() {
        let mut grid = VoxelGrid::new([200, 1, 1], 1.0, Point3::origin()).unwrap();
        grid.fill_flat_range(10, 5, true);
        grid.or_bits_at(12, 0b1_1001);
        assert_eq!(
            grid.occupied_flat().collect::<Vec<_>>(),
            vec![10, 11, 12, 13, 14, 15, 16]
        );
    }

    #[test]
    fn or_bits_at_the_end_of_the_grid_write_nothing_past_it() {
        // 100 cells: the last word holds cells 64..100 and 28 padding bits.
        let grid = VoxelGrid::new([10, 10, 1], 1.0, Point3::origin()).unwrap();
        for flat in [36, 50, 64, 90, 99] {
            let mut g = grid.clone();
            g.or_bits_at(flat, u64::MAX);
            assert_eq!(
                g.occupied_flat().collect::<Vec<_>>(),
                (flat..100).collect::<Vec<_>>(),
                "from {flat}"
            );
            assert_eq!(g.words()[1] >> 36, 0, "padding bits stay zero from {flat}");
            assert_eq!(g.occupied_count(), 100 - flat);
        }
        // A grid whose cells fill its last word exactly ends at a word boundary.
        let mut exact = VoxelGrid::new([8, 8, 2], 1.0, Point3::origin()).unwrap();
        exact.or_bits_at(100, u64::MAX);
        assert_eq!(exact.occupied_count(), 28, "cells 100..128");
    }

    #[test]
    fn or_bits_entirely_past_the_grid_are_ignored() {
        let grid = VoxelGrid::new([10, 10, 1], 1.0, Point3::origin()).unwrap();
        let mut g = grid.clone();
        for flat in [100, 101, 128, usize::MAX] {
            g.or_bits_at(flat, u64::MAX);
        }
        g.or_bits_at(99, u64::MAX << 1);
        assert_eq!(g, grid, "bits past the last cell are never written");
        assert!(
            Arc::ptr_eq(&g.bits, &grid.bits),
            "writing no bits leaves the shared bits shared"
        );
    }

    #[test]
    fn absurd_u64_dimensions_do_not_overflow() {
        assert!(matches!(
            checked_cell_count([u64::MAX; 3]),
            Err(GridError::TooManyCells { .. })
        ));
    }

    #[test]
    fn clones_share_bits_until_written() {
        let a = VoxelGrid::new([8, 8, 8], 1.0, Point3::origin()).unwrap();
        let mut b = a.clone();
        b.set(GridIndex::new(1, 1, 1), true).unwrap();
        assert_eq!(a.occupied_count(), 0);
        assert_eq!(b.occupied_count(), 1);
    }

    proptest! {
        #[test]
        fn or_bits_at_matches_setting_each_bit(nx in 1u32..150, nz in 1u32..3, flat in 0usize..320,
                                               bits in any::<u64>(), before in any::<u64>()) {
            let mut grid = VoxelGrid::new([nx, 1, nz], 1.0, Point3::origin()).unwrap();
            let cells = grid.cell_count();
            for b in (0..64).filter(|&b| (before >> b) & 1 == 1 && b < cells) {
                grid.set_flat(b, true);
            }
            let mut expected = grid.clone();
            for b in 0..64 {
                if (bits >> b) & 1 == 1 && flat + b < expected.cell_count() {
                    expected.set_flat(flat + b, true);
                }
            }
            grid.or_bits_at(flat, bits);
            prop_assert_eq!(grid, expected);
        }

        #[test]
        fn flat_index_round_trips(nx in 1u32..40, ny in 1u32..40, nz in 1u32..40, seed in any::<u64>()) {
            let grid = VoxelGrid::new([nx, ny, nz], 1.0, Point3::origin()).unwrap();
            let flat = (seed % grid.cell_count() as u64) as usize;
            let cell = grid.cell_of_flat(flat);
            prop_assert!(grid.contains(cell));
            prop_assert_eq!(grid.flat_index(cell), Some(flat));
        }

        #[test]
        fn cell_centres_map_back_to_their_cell(i in 0u32..20, j in 0u32..20, k in 0u32..20,
                                              res in 0.05f64..5.0, ox in -100.0f64..100.0) {
            let grid = VoxelGrid::new([20, 20, 20], res, Point3::new(ox, -ox, 0.5 * ox)).unwrap();
            let cell = GridIndex::new(i, j, k);
            let centre = grid.cell_center(cell).unwrap();
            prop_assert_eq!(grid.world_to_cell(centre).unwrap(), cell);
            assert_relative_eq!((centre - grid.origin()).x, (f64::from(i) + 0.5) * res, epsilon = 1e-9);
        }
    }
}
