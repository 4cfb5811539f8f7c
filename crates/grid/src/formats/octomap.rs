//! OctoMap binary trees (`.bt`), read into and written from [`VoxelGrid`]s.
//!
//! A `.bt` file is a text header, `# Octomap OcTree binary file` on the first line, `#` comment
//! lines, then `id OcTree` (or the type of any other occupancy tree: the binary form holds only
//! the occupancy bits, so OctoMap's `readBinary` reads a `ColorOcTree`'s file too), `size N`
//! (the tree's node count, root included), `res R` (metres) and `data` on lines of their own, followed by the tree in pre-order: two bytes per inner node
//! holding a 2-bit code for each of its eight children (child `i` in bits `2i, 2i+1` of the
//! little-endian pair; 0 unknown, 1 free leaf, 2 occupied leaf, 3 inner node whose own two bytes
//! follow, after those of every earlier inner sibling's subtree). Child index bit 0 is x, bit 1
//! y, bit 2 z. The tree is 16 levels deep; a leaf at depth `d` covers `2^(16-d)` cells per axis,
//! so pruned leaves may sit at any depth. Cell key `floor(coord / res) + 32768` per axis: key
//! `k` covers `[(k - 32768)·res, (k - 32767)·res)`. This is the max-likelihood format of
//! OctoMap's `OccupancyOcTreeBase::readBinaryNode` / `writeBinaryNode`.
//!
//! [`read_octomap`] builds the grid at the tree's resolution over the bounding box of its known
//! leaves (or over the caller's bounds). Unknown cells become what [`MapOptions::unknown`] says:
//! occupied by default, because OctoMap's free leaves are exactly the space a sensor saw empty,
//! and an unobserved cell may hold anything.

use std::fs::File;
use std::io::{self, BufRead, BufReader, Read, Write};
use std::path::Path;

use nalgebra::Point3;

use crate::formats::{MapError, MapFormat, MapOptions, UnknownSpace, refuse_resolution};
use crate::{GridError, VoxelGrid, checked_cell_count};

/// The first line of every `.bt` file.
pub const HEADER_LINE: &str = "# Octomap OcTree binary file";
/// Levels below the root: a tree spans `2^16` cells per axis.
pub const TREE_DEPTH: u32 = 16;
/// The key of the cell whose min corner is at coordinate 0.
pub const KEY_OFFSET: i64 = 1 << (TREE_DEPTH - 1);
/// Keys per axis.
const KEYS: i64 = 1 << TREE_DEPTH;
/// Longest header line read; OctoMap's are under 100 bytes.
const MAX_HEADER_LINE: u64 = 4096;
/// Most header lines read before `data`.
const MAX_HEADER_LINES: usize = 1000;

/// What is wrong with a `.bt` file, or why a grid cannot be written as one.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OctomapError {
    /// The first line is not [`HEADER_LINE`].
    #[error("not an OctoMap binary file: the first line is {found:?}, expected {HEADER_LINE:?}")]
    NotOctomap {
        /// The first line (cut at 80 characters).
        found: String,
    },
    /// A header line is malformed or missing.
    #[error("header line {line}: {message}")]
    Header {
        /// 1-based line number.
        line: usize,
        /// What was wrong, with the text.
        message: String,
    },
    /// The header's node count cannot fit in the bytes that follow it (each inner node takes
    /// two bytes and has at most eight children), refused before reading the tree.
    #[error(
        "the header says the tree has {header} nodes, but {data_bytes} bytes of tree data can hold at most {max}"
    )]
    AbsurdNodeCount {
        /// `size` in the header.
        header: u64,
        /// Bytes after the header.
        data_bytes: u64,
        /// Most nodes they can describe.
        max: u64,
    },
    /// The tree stops in the middle of a node.
    #[error("the tree is truncated: inner node at byte {offset} of the tree data is missing")]
    Truncated {
        /// Offset of the missing node in the tree data.
        offset: usize,
    },
    /// Bytes follow the complete tree.
    #[error("{extra} bytes follow the end of the tree (at byte {offset} of the tree data)")]
    TrailingBytes {
        /// How many.
        extra: usize,
        /// Where the tree ended.
        offset: usize,
    },
    /// The header's node count disagrees with the tree.
    #[error("the header says the tree has {header} nodes, but it has {tree}")]
    NodeCountMismatch {
        /// `size` in the header.
        header: u64,
        /// Nodes in the tree.
        tree: u64,
    },
    /// A node at the deepest level claims children.
    #[error("node at byte {offset} of the tree data has children below depth {TREE_DEPTH}")]
    TooDeep {
        /// Offset of the node's bytes.
        offset: usize,
    },
    /// The tree has no known cell and no bounds were given, so there is nothing to size a grid
    /// by.
    #[error("the tree has no known cells; give origin and shape to get a grid of unknown space")]
    NoKnownCells,
    /// A grid to write does not sit on the tree's lattice: its origin is not a whole number of
    /// cells from 0.
    #[error(
        "the grid origin ({x}, {y}, {z}) m is not a whole number of {resolution} m cells from 0, as OctoMap cells are"
    )]
    OffLattice {
        /// Origin x.
        x: f64,
        /// Origin y.
        y: f64,
        /// Origin z.
        z: f64,
        /// Cell size.
        resolution: f64,
    },
    /// A grid to write, or the caller's bounds, reach past the tree's `2^16` cells per axis.
    #[error(
        "cells {first}..{end} along {axis} lie outside an OctoMap's keys 0..65536 (±32768 cells around 0)"
    )]
    OutsideTree {
        /// The axis.
        axis: char,
        /// First key.
        first: i64,
        /// One past the last key.
        end: i64,
    },
    /// The grid cannot be built (too many cells).
    #[error(transparent)]
    Grid(#[from] GridError),
    /// Reading or writing the stream failed.
    #[error("{0}")]
    Io(#[from] io::Error),
}

/// The header of a `.bt` file.
#[derive(Clone, Debug, PartialEq)]
pub struct OctreeHeader {
    /// Tree type: `OcTree`, or the kind of occupancy tree that wrote the file (`ColorOcTree`,
    /// `OcTreeStamped`, ...), whose binary form holds the same occupancy bits.
    pub id: String,
    /// Nodes in the tree, the root included (0 for an empty tree).
    pub size: u64,
    /// Cell size at the deepest level, metres.
    pub resolution_m: f64,
}

/// A known leaf: `size` cells per axis from key `base`.
#[derive(Clone, Copy, Debug)]
struct Leaf {
    base: [u32; 3],
    size: u32,
    occupied: bool,
}

/// Reads the OctoMap file at `path` into a grid; see the [module docs](self).
///
/// The grid has the tree's resolution and, unless the caller gives bounds, spans the bounding
/// box of the known leaves. With [`MapOptions::origin`] and [`MapOptions::shape`] it spans
/// those instead, which must sit on the tree's lattice; leaves outside are cut off. Unknown
/// cells become free or occupied as [`MapOptions::unknown`] says.
///
/// # Errors
/// [`MapError::Octomap`] for a malformed file (each [`OctomapError`] variant says what and where),
/// [`MapError::Io`] when it cannot be read, [`MapError::InvalidOption`] for a resolution other
/// than the tree's or bounds off its lattice.
pub fn read_octomap(path: &Path, options: &MapOptions) -> Result<VoxelGrid, MapError> {
    let wrap = |source| MapError::Octomap {
        path: path.to_path_buf(),
        source: Box::new(source),
    };
    let io = |source| MapError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io)?;
    let file_len = file.metadata().map_err(io)?.len();
    let mut reader = BufReader::new(file);
    let (header, header_len) = read_header(&mut reader).map_err(wrap)?;
    refuse_resolution(MapFormat::Octomap, header.resolution_m, options)?;
    let data_len = file_len.saturating_sub(header_len);
    check_node_count(&header, data_len).map_err(wrap)?;
    let mut data = Vec::with_capacity(usize::try_from(data_len).unwrap_or(0));
    reader.read_to_end(&mut data).map_err(io)?;
    let bounds = match options.bounds() {
        Some((origin, shape)) => Some(caller_keys(origin, shape, header.resolution_m)?),
        None => None,
    };
    tree_to_grid(&header, &data, bounds, options.unknown).map_err(wrap)
}

/// Parses a whole `.bt` file from memory; see [`read_octomap`]. `bounds` are the grid's first
/// key and cells per axis (`None`: the known leaves' bounding box).
///
/// # Errors
/// As [`read_octomap`], as a bare [`OctomapError`].
pub fn parse_octomap(
    bytes: &[u8],
    unknown: UnknownSpace,
) -> Result<(OctreeHeader, VoxelGrid), OctomapError> {
    let mut cursor = io::Cursor::new(bytes);
    let (header, header_len) = read_header(&mut cursor)?;
    let data = bytes.get(header_len as usize..).unwrap_or(&[]);
    check_node_count(&header, data.len() as u64)?;
    let grid = tree_to_grid(&header, data, None, unknown)?;
    Ok((header, grid))
}

/// Reads the text header up to and including the `data` line; returns it and its length in
/// bytes.
///
/// # Errors
/// [`OctomapError::NotOctomap`], [`OctomapError::Header`], [`OctomapError::Io`]. Any tree type
/// is accepted ([`OctreeHeader::id`]).
pub fn read_header<R: BufRead>(reader: &mut R) -> Result<(OctreeHeader, u64), OctomapError> {
    let mut consumed = 0u64;
    let mut line = Vec::new();
    let mut next_line = |reader: &mut R, line: &mut Vec<u8>| -> io::Result<bool> {
        line.clear();
        let n = reader.take(MAX_HEADER_LINE).read_until(b'\n', line)?;
        consumed += n as u64;
        Ok(n > 0)
    };
    next_line(reader, &mut line)?;
    let first = String::from_utf8_lossy(&line);
    if !first.starts_with(HEADER_LINE) {
        return Err(OctomapError::NotOctomap {
            found: first.trim_end().chars().take(80).collect(),
        });
    }
    let (mut id, mut size, mut res) = (None, None, None);
    for number in 2..=MAX_HEADER_LINES {
        let header_error = |message: String| OctomapError::Header {
            line: number,
            message,
        };
        if !next_line(reader, &mut line)? {
            return Err(header_error(
                "the file ends before the `data` line".to_owned(),
            ));
        }
        if line.last() != Some(&b'\n') {
            return Err(header_error(format!(
                "the line is longer than {MAX_HEADER_LINE} bytes or the file ends in it"
            )));
        }
        let text = String::from_utf8_lossy(&line);
        let text = text.trim();
        if text.starts_with('#') || text.is_empty() {
            continue;
        }
        let mut words = text.split_ascii_whitespace();
        let keyword = words.next().unwrap_or("");
        let value = words.next();
        match (keyword, value) {
            ("data", None) => {
                let id = id.ok_or_else(|| header_error("no `id` line before `data`".to_owned()))?;
                let size =
                    size.ok_or_else(|| header_error("no `size` line before `data`".to_owned()))?;
                let resolution_m =
                    res.ok_or_else(|| header_error("no `res` line before `data`".to_owned()))?;
                let header = OctreeHeader {
                    id,
                    size,
                    resolution_m,
                };
                return Ok((header, consumed));
            }
            ("id", Some(v)) => id = Some(v.to_owned()),
            ("size", Some(v)) => {
                size = Some(
                    v.parse::<u64>()
                        .map_err(|_| header_error(format!("size {v:?} is not a node count")))?,
                );
            }
            ("res", Some(v)) => {
                let r = v.parse::<f64>().ok().filter(|r| r.is_finite() && *r > 0.0);
                res = Some(r.ok_or_else(|| {
                    header_error(format!(
                        "res {v:?} is not a positive finite number of metres"
                    ))
                })?);
            }
            _ => {
                return Err(header_error(format!(
                    "expected `id`, `size`, `res` or `data`, got {text:?}"
                )));
            }
        }
        if words.next().is_some() {
            return Err(header_error(format!(
                "unexpected text after {keyword:?} in {text:?}"
            )));
        }
    }
    Err(OctomapError::Header {
        line: MAX_HEADER_LINES,
        message: format!("no `data` line in the first {MAX_HEADER_LINES} lines"),
    })
}

/// Refuses a node count that `data_len` bytes of tree cannot hold.
fn check_node_count(header: &OctreeHeader, data_len: u64) -> Result<(), OctomapError> {
    // Each inner node is 2 bytes and adds at most 8 nodes below the root.
    let max = (data_len / 2).saturating_mul(8).saturating_add(1);
    if header.size > max {
        return Err(OctomapError::AbsurdNodeCount {
            header: header.size,
            data_bytes: data_len,
            max,
        });
    }
    Ok(())
}

/// The first key and cells per axis of the caller's bounds, which must sit on the lattice.
fn caller_keys(
    origin: Point3<f64>,
    shape: [u32; 3],
    resolution: f64,
) -> Result<([i64; 3], [u32; 3]), MapError> {
    let first = lattice_keys(origin, resolution).map_err(|e| MapError::InvalidOption {
        name: "origin",
        reason: e.to_string(),
    })?;
    check_key_range(first, shape).map_err(|e| MapError::InvalidOption {
        name: "shape",
        reason: e.to_string(),
    })?;
    Ok((first, shape))
}

/// Keys of a lattice-aligned min corner.
fn lattice_keys(origin: Point3<f64>, resolution: f64) -> Result<[i64; 3], OctomapError> {
    let mut keys = [0i64; 3];
    for (axis, key) in keys.iter_mut().enumerate() {
        let cells = origin[axis] / resolution;
        let whole = cells.round();
        if (cells - whole).abs() > 1e-6 || whole.abs() > KEYS as f64 {
            return Err(OctomapError::OffLattice {
                x: origin.x,
                y: origin.y,
                z: origin.z,
                resolution,
            });
        }
        *key = whole as i64 + KEY_OFFSET;
    }
    Ok(keys)
}

/// Refuses keys outside the tree.
fn check_key_range(first: [i64; 3], dims: [u32; 3]) -> Result<(), OctomapError> {
    for axis in 0..3 {
        let end = first[axis] + i64::from(dims[axis]);
        if first[axis] < 0 || end > KEYS {
            return Err(OctomapError::OutsideTree {
                axis: ['x', 'y', 'z'][axis],
                first: first[axis],
                end,
            });
        }
    }
    Ok(())
}

/// Walks the tree data in pre-order, calling `visit` on every known leaf, and returns the node
/// count (root included).
fn walk_tree(data: &[u8], visit: &mut impl FnMut(Leaf)) -> Result<u64, OctomapError> {
    let mut pos = 0usize;
    let mut nodes = 1u64;
    walk_node(data, &mut pos, 0, [0; 3], &mut nodes, visit)?;
    if pos != data.len() {
        return Err(OctomapError::TrailingBytes {
            extra: data.len() - pos,
            offset: pos,
        });
    }
    Ok(nodes)
}

/// Reads the inner node at `pos` (depth `depth`, first key `base`) and, recursively, its
/// subtree. Depth is bounded by [`TREE_DEPTH`], so the recursion is too.
fn walk_node(
    data: &[u8],
    pos: &mut usize,
    depth: u32,
    base: [u32; 3],
    nodes: &mut u64,
    visit: &mut impl FnMut(Leaf),
) -> Result<(), OctomapError> {
    let offset = *pos;
    let (Some(&lo), Some(&hi)) = (data.get(offset), data.get(offset + 1)) else {
        return Err(OctomapError::Truncated { offset });
    };
    *pos += 2;
    let codes = u16::from(lo) | (u16::from(hi) << 8);
    let half = 1u32 << (TREE_DEPTH - 1 - depth);
    let child_base = |i: u32| {
        [
            base[0] + (i & 1) * half,
            base[1] + ((i >> 1) & 1) * half,
            base[2] + ((i >> 2) & 1) * half,
        ]
    };
    for i in 0..8 {
        match (codes >> (2 * i)) & 3 {
            0 => {}
            code @ (1 | 2) => {
                *nodes += 1;
                visit(Leaf {
                    base: child_base(i),
                    size: half,
                    occupied: code == 2,
                });
            }
            _ => *nodes += 1,
        }
    }
    for i in 0..8 {
        if (codes >> (2 * i)) & 3 == 3 {
            if depth + 1 >= TREE_DEPTH {
                return Err(OctomapError::TooDeep { offset });
            }
            walk_node(data, pos, depth + 1, child_base(i), nodes, visit)?;
        }
    }
    Ok(())
}

/// Builds the grid of a parsed header and its tree data.
fn tree_to_grid(
    header: &OctreeHeader,
    data: &[u8],
    bounds: Option<([i64; 3], [u32; 3])>,
    unknown: UnknownSpace,
) -> Result<VoxelGrid, OctomapError> {
    // Pass 1: validate the whole tree, count its nodes and find the known leaves' box, before
    // allocating the grid.
    let (mut lo, mut hi) = ([u32::MAX; 3], [0u32; 3]);
    let tree_nodes = if header.size == 0 && data.is_empty() {
        0
    } else {
        walk_tree(data, &mut |leaf| {
            for axis in 0..3 {
                lo[axis] = lo[axis].min(leaf.base[axis]);
                hi[axis] = hi[axis].max(leaf.base[axis] + leaf.size);
            }
        })?
    };
    if tree_nodes != header.size {
        return Err(OctomapError::NodeCountMismatch {
            header: header.size,
            tree: tree_nodes,
        });
    }
    let (first, dims) = match bounds {
        Some(b) => b,
        None if lo[0] == u32::MAX => return Err(OctomapError::NoKnownCells),
        None => {
            let size = [0, 1, 2].map(|a| u64::from(hi[a] - lo[a]));
            checked_cell_count(size)?;
            (lo.map(i64::from), size.map(|s| s as u32))
        }
    };
    let res = header.resolution_m;
    let origin = Point3::from(first.map(|k| (k - KEY_OFFSET) as f64 * res));
    let mut grid = VoxelGrid::new(dims, res, origin)?;
    let unknown_occupied = unknown == UnknownSpace::Occupied;
    if unknown_occupied {
        let cells = grid.cell_count();
        grid.fill_flat_range(0, cells, true);
    }
    if tree_nodes == 0 {
        return Ok(grid);
    }
    // Pass 2: paint the leaves that differ from the unknown state.
    walk_tree(data, &mut |leaf| {
        if leaf.occupied != unknown_occupied {
            paint(&mut grid, first, leaf);
        }
    })?;
    Ok(grid)
}

/// Sets the cells of `leaf` that lie in the grid (first key `first`) to its state, a row at a
/// time.
fn paint(grid: &mut VoxelGrid, first: [i64; 3], leaf: Leaf) {
    let dims = grid.dims();
    let mut range = [(0usize, 0usize); 3];
    for axis in 0..3 {
        let start = (i64::from(leaf.base[axis]) - first[axis]).max(0);
        let end = (i64::from(leaf.base[axis]) + i64::from(leaf.size) - first[axis])
            .min(i64::from(dims[axis]));
        if start >= end {
            return;
        }
        range[axis] = (start as usize, end as usize);
    }
    let (nx, ny) = (dims[0] as usize, dims[1] as usize);
    let len = range[0].1 - range[0].0;
    for k in range[2].0..range[2].1 {
        for j in range[1].0..range[1].1 {
            grid.fill_flat_range(range[0].0 + nx * (j + ny * k), len, leaf.occupied);
        }
    }
}

/// A node's state while encoding: unknown, a (possibly merged) leaf, or an inner node.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Code {
    Unknown = 0,
    Free = 1,
    Occupied = 2,
    Inner = 3,
}

/// Writes `grid` as a `.bt` file: its cells become free and occupied leaves, everything outside
/// it unknown, and eight equal sibling leaves merge into their parent, as OctoMap's `prune`
/// does. The result reads back into the same grid with [`UnknownSpace::Free`] or
/// [`UnknownSpace::Occupied`] alike (the grid's box is all known).
///
/// # Errors
/// [`OctomapError::OffLattice`] when the grid's origin is not a whole number of cells from 0,
/// [`OctomapError::OutsideTree`] when the grid reaches past ±32768 cells, and
/// [`OctomapError::Io`] when writing fails.
pub fn write_octomap<W: Write>(grid: &VoxelGrid, writer: W) -> Result<(), OctomapError> {
    write_octomap_known(grid, None, writer)
}

/// [`write_octomap`] where only the cells set in `known` (same dimensions as `grid`) are
/// written as leaves; the others stay unknown, so a three-state map (unknown, free, occupied)
/// keeps its unknown cells.
///
/// # Errors
/// As [`write_octomap`].
pub fn write_octomap_known<W: Write>(
    grid: &VoxelGrid,
    known: Option<&VoxelGrid>,
    mut writer: W,
) -> Result<(), OctomapError> {
    debug_assert!(
        known.is_none_or(|k| k.dims() == grid.dims()),
        "known mask dims"
    );
    let res = grid.resolution_m();
    let first = lattice_keys(grid.origin(), res)?;
    check_key_range(first, grid.dims())?;
    let mut encoder = Encoder {
        grid,
        known,
        first,
        out: Vec::new(),
        nodes: 1,
    };
    let root = encoder.encode(0, [0; 3]);
    debug_assert!(root == Code::Inner, "a grid never fills the whole tree");
    write!(
        writer,
        "{HEADER_LINE}\n# (written by dastar)\n#\nid OcTree\nsize {}\nres {res}\ndata\n",
        encoder.nodes
    )?;
    writer.write_all(&encoder.out)?;
    writer.flush()?;
    Ok(())
}

/// [`write_octomap`] into the file at `path`.
///
/// # Errors
/// [`MapError::Octomap`] as for [`write_octomap`], [`MapError::Io`] when the file cannot be
/// created.
pub fn save_octomap(grid: &VoxelGrid, path: impl AsRef<Path>) -> Result<(), MapError> {
    let path = path.as_ref();
    let file = File::create(path).map_err(|source| MapError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    write_octomap(grid, io::BufWriter::new(file)).map_err(|e| match e {
        OctomapError::Io(source) => MapError::Io {
            path: path.to_path_buf(),
            source,
        },
        source => MapError::Octomap {
            path: path.to_path_buf(),
            source: Box::new(source),
        },
    })
}

/// Pre-order encoder of a grid into tree bytes.
struct Encoder<'g> {
    grid: &'g VoxelGrid,
    /// The cells to write as leaves; `None` for all of them.
    known: Option<&'g VoxelGrid>,
    /// Key of the grid's first cell per axis.
    first: [i64; 3],
    out: Vec<u8>,
    /// Nodes written so far, the root included.
    nodes: u64,
}

impl Encoder<'_> {
    /// Encodes the node at `depth` with first key `base`, appending its bytes (and its
    /// subtree's) when it is inner, and returns its code.
    fn encode(&mut self, depth: u32, base: [i64; 3]) -> Code {
        let size = 1i64 << (TREE_DEPTH - depth);
        let dims = self.grid.dims();
        let mut inside = true;
        for axis in 0..3 {
            let (lo, hi) = (self.first[axis], self.first[axis] + i64::from(dims[axis]));
            if base[axis] + size <= lo || base[axis] >= hi {
                return Code::Unknown;
            }
            inside &= base[axis] >= lo && base[axis] + size <= hi;
        }
        if depth == TREE_DEPTH {
            let cell = [0, 1, 2].map(|a| (base[a] - self.first[a]) as usize);
            let flat = cell[0] + dims[0] as usize * (cell[1] + dims[1] as usize * cell[2]);
            return if self.known.is_some_and(|k| !k.is_occupied_flat(flat)) {
                Code::Unknown
            } else if self.grid.is_occupied_flat(flat) {
                Code::Occupied
            } else {
                Code::Free
            };
        }
        let start = self.out.len();
        let nodes_before = self.nodes;
        self.out.extend_from_slice(&[0, 0]);
        let half = size / 2;
        let mut codes = 0u16;
        let mut all_same = true;
        let mut first_code = None;
        for i in 0..8i64 {
            let child = [
                base[0] + (i & 1) * half,
                base[1] + ((i >> 1) & 1) * half,
                base[2] + ((i >> 2) & 1) * half,
            ];
            let code = self.encode(depth + 1, child);
            if code != Code::Unknown {
                self.nodes += 1;
            }
            codes |= (code as u16) << (2 * i);
            all_same &= *first_code.get_or_insert(code) == code;
        }
        let merged = first_code.filter(|&c| all_same && c != Code::Inner && depth > 0);
        if let Some(code) = merged {
            // Eight equal leaves (or nothing known): the node itself is that leaf.
            debug_assert!(
                code == Code::Unknown || inside,
                "a partial node holds unknown children"
            );
            self.out.truncate(start);
            self.nodes = nodes_before;
            return code;
        }
        self.out[start] = (codes & 0xff) as u8;
        self.out[start + 1] = (codes >> 8) as u8;
        Code::Inner
    }
}

#[cfg(test)]
mod tests;
