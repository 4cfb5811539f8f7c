//! OctoMap `.bt` files to and from an [`OccupancyMap`], through the crate's own `.bt` reader
//! and writer ([`crate::formats::octomap`]).

use std::fs::File;
use std::io::{BufWriter, Read};
use std::path::Path;

use nalgebra::Point3;

use super::{CellState, OccupancyMap, SensorModel};
use crate::formats::MapError;
use crate::formats::octomap::{OctomapError, parse_octomap, write_octomap_known};
use crate::{GridError, GridIndex, Result, UnknownSpace, VoxelGrid};

impl OccupancyMap {
    /// Writes the observed cells as an OctoMap `.bt` file (the maximum-likelihood tree OctoMap's
    /// `writeBinary` writes): occupied and free cells become leaves, unknown cells stay absent,
    /// so OctoMap reads back the same three states. The tree spans the box of observed cells.
    ///
    /// # Errors
    /// [`GridError::TooManyCells`] when that box has more cells than a [`VoxelGrid`] holds
    /// (checked before allocating), [`GridError::Map`] when the box reaches past OctoMap's
    /// ±32768 keys or the file cannot be written.
    pub fn save_octomap(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let (first, dims) = self
            .observed_box()
            .unwrap_or((GridIndex::new(0, 0, 0), [1, 1, 1]));
        let occupied = self.to_voxel_grid_in(first, dims, UnknownSpace::Free)?;
        let mut known = occupied.empty_like();
        let decay = self.model.decay_per_s;
        let f = first.to_array();
        self.store.for_each_known(first, dims, |cell, (l, stamp)| {
            if self.logs.decayed(l, stamp, decay, self.now_s).is_some() {
                let local = [0, 1, 2].map(|a| cell.to_array()[a] - f[a]);
                let flat = known.flat_index_unchecked(GridIndex::from(local));
                known.set_flat(flat, true);
            }
        });
        let wrap = |e: OctomapError| match e {
            OctomapError::Io(source) => GridError::Io {
                path: path.to_path_buf(),
                source,
            },
            source => GridError::from(MapError::Octomap {
                path: path.to_path_buf(),
                source: Box::new(source),
            }),
        };
        let file = File::create(path).map_err(|source| GridError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        write_octomap_known(&occupied, Some(&known), BufWriter::new(file)).map_err(wrap)
    }

    /// Reads an OctoMap `.bt` file into a map spanning the box of its known leaves, with
    /// `model`'s settings. A `.bt` tree keeps only each leaf's state, so occupied cells start at
    /// `logit(clamp_max)` and free ones at `logit(clamp_min)`, as OctoMap's `readBinary` sets
    /// them; the map's resolution is the tree's.
    ///
    /// # Errors
    /// [`GridError::Io`] when the file cannot be read, [`GridError::Map`] for a malformed tree
    /// or one with no known cell, and the errors of [`OccupancyMap::new`] for `model`.
    pub fn from_octomap(path: impl AsRef<Path>, model: SensorModel) -> Result<Self> {
        let path = path.as_ref();
        let io = |source| GridError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut bytes = Vec::new();
        File::open(path)
            .and_then(|mut f| f.read_to_end(&mut bytes))
            .map_err(io)?;
        let wrap = |source: OctomapError| {
            GridError::from(MapError::Octomap {
                path: path.to_path_buf(),
                source: Box::new(source),
            })
        };
        // Read twice: unknown as free shows the occupied leaves, unknown as occupied the free
        // ones; a cell in neither is unknown.
        let (header, occupied) = parse_octomap(&bytes, UnknownSpace::Free).map_err(wrap)?;
        let (_, blocked) = parse_octomap(&bytes, UnknownSpace::Occupied).map_err(wrap)?;
        Self::from_grids(header.resolution_m, &occupied, &blocked, model)
    }

    /// The map of two readings of one tree, same box: `occupied` (unknown as free) and
    /// `blocked` (unknown as occupied).
    fn from_grids(
        resolution_m: f64,
        occupied: &VoxelGrid,
        blocked: &VoxelGrid,
        model: SensorModel,
    ) -> Result<Self> {
        let cells = occupied.dims().map(f64::from);
        let origin: Point3<f64> = occupied.origin();
        let mut map = Self::with_cells(cells, resolution_m, origin, model)?;
        let (hit, free) = (map.logs.max, map.logs.min);
        for flat in 0..occupied.cell_count() {
            let state = if occupied.is_occupied_flat(flat) {
                CellState::Occupied
            } else if blocked.is_occupied_flat(flat) {
                CellState::Unknown
            } else {
                CellState::Free
            };
            let l = match state {
                CellState::Unknown => continue,
                CellState::Occupied => hit,
                CellState::Free => free,
            };
            map.store.set(occupied.cell_of_flat(flat), l, 0.0);
        }
        Ok(map)
    }
}
