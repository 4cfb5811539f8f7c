//! Moving AI Lab voxel map files (`.3dmap`) and their scenario files (`.3dscen`).
//!
//! A `.3dmap` file is a header `voxel X Y Z` (or `rev_voxel X Y Z`) followed by one `x y z` line per
//! listed voxel. Under `voxel` the listed voxels are blocked and all others free; under `rev_voxel`
//! the listed voxels are free and all others blocked. Maps load as [`VoxelGrid`]s of resolution
//! 1 m with their min corner at the origin, map voxel `(x, y, z)` becoming cell `(x, y, z)`.
//!
//! A `.3dscen` file is `version 1`, the map's file name, then one query per line:
//! `sx sy sz gx gy gz optimal_cost heuristic_ratio`. The costs are those of the 26-connected move
//! model without corner cutting (Brewer & Sturtevant 2018;
//! Nobes et al. 2023).
//!
//! Malformed input gives [`GridError::MapFormat`] with the file name, the 1-based line number and
//! what was wrong, naming the offending value.

use std::fs::File;
use std::io::{self, BufRead, BufReader, BufWriter, Write};
use std::num::IntErrorKind;
use std::path::Path;
use std::str::FromStr;

use nalgebra::Point3;

use crate::{GridError, GridIndex, Result, VoxelGrid, checked_cell_count};

/// The two `.3dmap` header types: which voxels the file lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MapKind {
    /// Header `voxel X Y Z`: the listed voxels are blocked, all others free. Every Warframe map
    /// uses it.
    Voxel,
    /// Header `rev_voxel X Y Z`: the listed voxels are free, all others blocked (the dense
    /// Shortest Path Lab maps such as Sandstone).
    RevVoxel,
}

impl MapKind {
    /// The header word: `voxel` or `rev_voxel`.
    pub fn header_word(self) -> &'static str {
        match self {
            Self::Voxel => "voxel",
            Self::RevVoxel => "rev_voxel",
        }
    }

    /// The kind whose file lists fewer voxels for `grid`: [`MapKind::Voxel`] when at most half the
    /// cells are occupied, else [`MapKind::RevVoxel`].
    pub fn smaller_for(grid: &VoxelGrid) -> Self {
        let occupied = grid.occupied_count();
        if occupied <= grid.cell_count() - occupied {
            Self::Voxel
        } else {
            Self::RevVoxel
        }
    }

    fn from_header_word(word: &str) -> Option<Self> {
        match word {
            "voxel" => Some(Self::Voxel),
            "rev_voxel" => Some(Self::RevVoxel),
            _ => None,
        }
    }
}

/// One benchmark query of a `.3dscen` file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scenario {
    /// Start voxel.
    pub start: GridIndex,
    /// Goal voxel.
    pub goal: GridIndex,
    /// The optimal 26-connected path cost without corner cutting, in cells (8 decimals in the file).
    pub optimal_cost: f64,
    /// `optimal_cost` divided by the obstacle-free 26-connected distance (3 decimals in the file).
    pub heuristic_ratio: f64,
}

/// A parsed `.3dscen` file.
///
/// Row `n` (0-based) of [`ScenarioFile::scenarios`] comes from line `n + 3` of the file.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioFile {
    /// The format version; always 1 (the only version read).
    pub version: u32,
    /// The map's file name, as written on line 2 (for example `Simple.3dmap`).
    pub map_name: String,
    /// The queries, in file order.
    pub scenarios: Vec<Scenario>,
}

/// The first data line of a scenario file; row `n` sits on line `n + FIRST_SCENARIO_LINE`.
const FIRST_SCENARIO_LINE: usize = 3;

impl ScenarioFile {
    /// Checks that every start and goal lies inside `grid`. Blocked starts or goals are not
    /// errors here: the planner reports them.
    ///
    /// # Errors
    /// [`GridError::MapFormat`] for the first row whose start or goal lies outside the grid,
    /// naming the row's line number, the cell and the grid's dimensions.
    pub fn check_against(&self, grid: &VoxelGrid) -> Result<()> {
        let [nx, ny, nz] = grid.dims();
        for (row, s) in self.scenarios.iter().enumerate() {
            for (what, cell) in [("start", s.start), ("goal", s.goal)] {
                if !grid.contains(cell) {
                    return Err(GridError::MapFormat {
                        path: format!("<scenarios for {}>", self.map_name),
                        line: row + FIRST_SCENARIO_LINE,
                        message: format!(
                            "scenario {row}: {what} {cell} lies outside the {nx}×{ny}×{nz} map"
                        ),
                    });
                }
            }
        }
        Ok(())
    }
}

/// Reads a text file line by line into one reused buffer, counting lines.
struct LineReader<'a, R> {
    reader: R,
    buf: String,
    line: usize,
    source: &'a str,
}

impl<'a, R: BufRead> LineReader<'a, R> {
    fn new(reader: R, source: &'a str) -> Self {
        Self {
            reader,
            buf: String::with_capacity(64),
            line: 0,
            source,
        }
    }

    /// Reads the next line into `self.buf`; `false` at the end of the input.
    fn advance(&mut self) -> Result<bool> {
        self.buf.clear();
        match self.reader.read_line(&mut self.buf) {
            Ok(0) => Ok(false),
            Ok(_) => {
                self.line += 1;
                Ok(true)
            }
            Err(e) if e.kind() == io::ErrorKind::InvalidData => Err(GridError::MapFormat {
                path: self.source.to_owned(),
                line: self.line + 1,
                message: format!("line is not valid UTF-8 text ({e})"),
            }),
            Err(source) => Err(GridError::Io {
                path: self.source.into(),
                source,
            }),
        }
    }

    /// The current line without its line ending.
    fn text(&self) -> &str {
        self.buf.trim_end_matches(['\n', '\r'])
    }

    /// A [`GridError::MapFormat`] at the current line.
    fn error(&self, message: String) -> GridError {
        GridError::MapFormat {
            path: self.source.to_owned(),
            line: self.line.max(1),
            message,
        }
    }
}

/// Parses a non-negative integer field, saying what was wrong with `text` if it is not one.
fn parse_uint<T>(what: &str, text: &str) -> std::result::Result<T, String>
where
    T: FromStr<Err = std::num::ParseIntError> + std::fmt::Display + Bounded,
{
    text.parse::<T>().map_err(|e| {
        let digits = text.strip_prefix('-').unwrap_or("");
        if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
            format!("{what} `{text}` is negative")
        } else if *e.kind() == IntErrorKind::PosOverflow {
            format!("{what} `{text}` is too large (at most {})", T::MAX_VALUE)
        } else {
            format!("{what} `{text}` is not a non-negative integer")
        }
    })
}

/// The largest value of an unsigned integer type, for error messages.
trait Bounded {
    const MAX_VALUE: Self;
}

impl Bounded for u32 {
    const MAX_VALUE: Self = u32::MAX;
}

impl Bounded for u64 {
    const MAX_VALUE: Self = u64::MAX;
}

/// Parses a `.3dmap` voxel map from `reader` into a grid of resolution 1 m with its min corner at
/// the origin. `source` names the input in error messages (a path, or `<memory>`).
///
/// The header `voxel X Y Z` lists blocked voxels, `rev_voxel X Y Z` free ones (see [`MapKind`]).
/// Blank lines, Windows line endings and duplicate voxels are accepted.
///
/// ```
/// use dastar_grid::{GridIndex, parse_3dmap};
///
/// let text = "voxel 4 3 2\n0 0 0\n3 2 1\n";
/// let grid = parse_3dmap(text.as_bytes(), "<memory>")?;
/// assert_eq!(grid.dims(), [4, 3, 2]);
/// assert_eq!(grid.occupied_count(), 2);
/// assert!(grid.is_occupied(GridIndex::new(3, 2, 1)));
/// assert!(!grid.is_occupied(GridIndex::new(1, 0, 0)));
///
/// let err = parse_3dmap("voxel 4 3 2\n0 3 0\n".as_bytes(), "<memory>").unwrap_err();
/// assert_eq!(
///     err.to_string(),
///     "<memory>:2: voxel (0, 3, 0) lies outside the 4×3×2 map"
/// );
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
///
/// # Errors
/// [`GridError::MapFormat`] with the 1-based line number for an empty file, an unknown header
/// type, a wrong number of fields, a field that is not a non-negative integer, a zero dimension,
/// dimensions past [`crate::MAX_CELLS`] (refused before allocating) or a voxel outside the map;
/// [`GridError::Io`] when reading fails.
pub fn parse_3dmap<R: BufRead>(reader: R, source: &str) -> Result<VoxelGrid> {
    let mut lines = LineReader::new(reader, source);
    let (kind, dims) = parse_header(&mut lines)?;
    let mut grid = VoxelGrid::new(dims, 1.0, Point3::origin())?;
    let listed = match kind {
        MapKind::Voxel => true,
        MapKind::RevVoxel => {
            grid.invert();
            false
        }
    };
    while lines.advance()? {
        let mut fields = lines.text().split_ascii_whitespace();
        let Some(first) = fields.next() else {
            continue;
        };
        let cell =
            parse_voxel(first, &mut fields, lines.text(), dims).map_err(|m| lines.error(m))?;
        grid.set_flat(grid.flat_index_unchecked(cell), listed);
    }
    Ok(grid)
}

/// Reads the header line (the first non-blank line) of a `.3dmap` file.
fn parse_header<R: BufRead>(lines: &mut LineReader<'_, R>) -> Result<(MapKind, [u32; 3])> {
    const EXPECTED: &str = "`voxel X Y Z` or `rev_voxel X Y Z`";
    loop {
        if !lines.advance()? {
            let message = format!("empty file: expected a header {EXPECTED}");
            return Err(lines.error(message));
        }
        if !lines.text().trim_ascii().is_empty() {
            break;
        }
    }
    let header = lines.text();
    let mut fields = header.split_ascii_whitespace();
    let word = fields.next().unwrap_or("");
    let Some(kind) = MapKind::from_header_word(word) else {
        let message =
            format!("unknown map type `{word}` in header `{header}`, expected {EXPECTED}");
        return Err(lines.error(message));
    };
    let mut sizes = [0u64; 3];
    for (n, (size, axis)) in sizes
        .iter_mut()
        .zip(["x size", "y size", "z size"])
        .enumerate()
    {
        let Some(text) = fields.next() else {
            let found = n + 1;
            let plural = if found == 1 { "" } else { "s" };
            let message =
                format!("header `{header}` has {found} field{plural}, expected 4 ({EXPECTED})");
            return Err(lines.error(message));
        };
        *size = parse_uint::<u64>(axis, text).map_err(|m| lines.error(format!("header: {m}")))?;
    }
    if let Some(extra) = fields.next() {
        let message =
            format!("unexpected 5th field `{extra}` in header `{header}`, expected {EXPECTED}");
        return Err(lines.error(message));
    }
    // Refuse empty and absurd sizes before `VoxelGrid::new` allocates anything.
    checked_cell_count(sizes)
        .map_err(|e| lines.error(format!("invalid map size in header: {e}")))?;
    Ok((kind, sizes.map(|s| s as u32)))
}

/// Parses the rest of a voxel line `x y z` whose first field is `first`, range-checked against
/// `dims`.
fn parse_voxel<'t>(
    first: &str,
    rest: &mut impl Iterator<Item = &'t str>,
    line: &str,
    [nx, ny, nz]: [u32; 3],
) -> std::result::Result<GridIndex, String> {
    let x = parse_uint::<u32>("x", first)?;
    let (Some(ty), Some(tz)) = (rest.next(), rest.next()) else {
        let found = line.split_ascii_whitespace().count();
        return Err(format!(
            "expected 3 fields `x y z`, found {found} in `{line}`"
        ));
    };
    let y = parse_uint::<u32>("y", ty)?;
    let z = parse_uint::<u32>("z", tz)?;
    if let Some(extra) = rest.next() {
        return Err(format!(
            "unexpected 4th field `{extra}` after `x y z` in `{line}`"
        ));
    }
    if x >= nx || y >= ny || z >= nz {
        return Err(format!(
            "voxel ({x}, {y}, {z}) lies outside the {nx}×{ny}×{nz} map"
        ));
    }
    Ok(GridIndex::new(x, y, z))
}

/// Reads a `.3dmap` file; see [`parse_3dmap`].
///
/// # Errors
/// [`GridError::Io`] when the file cannot be opened or read, and the errors of [`parse_3dmap`].
pub fn read_3dmap(path: impl AsRef<Path>) -> Result<VoxelGrid> {
    let path = path.as_ref();
    let file = File::open(path).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_3dmap(BufReader::new(file), &path.display().to_string())
}

/// The flat indices of the free cells of `grid`, ascending.
fn free_flat(grid: &VoxelGrid) -> impl Iterator<Item = usize> + '_ {
    let cells = grid.cell_count();
    grid.words().iter().enumerate().flat_map(move |(w, &word)| {
        // Storage bits past the last cell are zero; keep them out of the free set.
        let valid = cells - w * 64;
        let mut rest = if valid >= 64 {
            !word
        } else {
            !word & ((1u64 << valid) - 1)
        };
        std::iter::from_fn(move || {
            (rest != 0).then(|| {
                let b = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                w * 64 + b
            })
        })
    })
}

/// Writes `grid` as a `.3dmap` file: the header `voxel X Y Z` or `rev_voxel X Y Z`, then one
/// `x y z` line per listed voxel (occupied cells for [`MapKind::Voxel`], free cells for
/// [`MapKind::RevVoxel`]) in flat order. Resolution and origin are not stored; reading the file
/// back gives resolution 1 m at the origin.
///
/// The output is buffered internally; `writer` need not be.
///
/// # Errors
/// Any error of `writer`.
pub fn write_3dmap<W: Write>(grid: &VoxelGrid, writer: W, kind: MapKind) -> io::Result<()> {
    let mut out = BufWriter::new(writer);
    let [nx, ny, nz] = grid.dims();
    writeln!(out, "{} {nx} {ny} {nz}", kind.header_word())?;
    let mut line = |c: GridIndex| writeln!(out, "{} {} {}", c.i, c.j, c.k);
    match kind {
        MapKind::Voxel => grid.occupied_cells().try_for_each(&mut line)?,
        MapKind::RevVoxel => free_flat(grid).try_for_each(|f| line(grid.cell_of_flat(f)))?,
    }
    out.flush()
}

/// Writes `grid` to the file `path` as a `.3dmap` file; see [`write_3dmap`].
///
/// # Errors
/// [`GridError::Io`] when the file cannot be created or written.
pub fn save_3dmap(grid: &VoxelGrid, path: impl AsRef<Path>, kind: MapKind) -> Result<()> {
    let path = path.as_ref();
    let io_error = |source| GridError::Io {
        path: path.to_path_buf(),
        source,
    };
    // Written to a temporary file and renamed, so an interrupted save leaves no partial map.
    crate::write_atomically(path, |out| write_3dmap(grid, out, kind)).map_err(io_error)
}

/// The names of the eight fields of a version-1 scenario row.
const SCENARIO_FIELDS: [&str; 8] = [
    "sx",
    "sy",
    "sz",
    "gx",
    "gy",
    "gz",
    "optimal_cost",
    "heuristic_ratio",
];

/// Parses a `.3dscen` scenario file from `reader`. `source` names the input in error messages.
///
/// Line 1 must be `version 1`, line 2 the map's file name; each further line is a query
/// `sx sy sz gx gy gz optimal_cost heuristic_ratio`. Trailing blank lines are accepted, blank
/// lines between rows are not (so row `n` is always line `n + 3`).
///
/// ```
/// use dastar_grid::{GridIndex, parse_3dscen};
///
/// let text = "version 1\nSimple.3dmap\n56 76 52 48 85 45 15.31710829 1.054\n";
/// let file = parse_3dscen(text.as_bytes(), "<memory>")?;
/// assert_eq!(file.map_name, "Simple.3dmap");
/// assert_eq!(file.scenarios[0].goal, GridIndex::new(48, 85, 45));
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
///
/// # Errors
/// [`GridError::MapFormat`] with the 1-based line number for a missing or unsupported version
/// line, a missing map name, a row without exactly 8 fields, a coordinate that is not a
/// non-negative integer, a cost or ratio that is not a finite number ≥ 0, or a blank line between
/// rows; [`GridError::Io`] when reading fails.
pub fn parse_3dscen<R: BufRead>(reader: R, source: &str) -> Result<ScenarioFile> {
    let mut lines = LineReader::new(reader, source);
    let version = parse_version(&mut lines)?;

    if !lines.advance()? || lines.text().trim().is_empty() {
        return Err(GridError::MapFormat {
            path: source.to_owned(),
            line: 2,
            message: "missing map file name on line 2".to_owned(),
        });
    }
    let map_name = lines.text().trim().to_owned();

    let mut scenarios = Vec::new();
    let mut blank_line = None;
    while lines.advance()? {
        let text = lines.text();
        if text.trim_ascii().is_empty() {
            blank_line.get_or_insert(lines.line);
            continue;
        }
        if let Some(line) = blank_line {
            return Err(GridError::MapFormat {
                path: source.to_owned(),
                line,
                message: format!(
                    "blank line between scenario rows (row {} follows on line {})",
                    scenarios.len(),
                    lines.line
                ),
            });
        }
        let scenario = parse_scenario(text).map_err(|m| lines.error(m))?;
        scenarios.push(scenario);
    }
    Ok(ScenarioFile {
        version,
        map_name,
        scenarios,
    })
}

/// Reads line 1 of a scenario file, `version 1`.
fn parse_version<R: BufRead>(lines: &mut LineReader<'_, R>) -> Result<u32> {
    if !lines.advance()? {
        return Err(lines.error("empty file: expected `version 1` on line 1".to_owned()));
    }
    let text = lines.text();
    let mut fields = text.split_ascii_whitespace();
    let (Some("version"), Some(version), None) = (fields.next(), fields.next(), fields.next())
    else {
        let message = format!("expected `version 1`, found `{text}`");
        return Err(lines.error(message));
    };
    if version != "1" {
        let message = format!("unsupported scenario version `{version}`: only version 1 is read");
        return Err(lines.error(message));
    }
    Ok(1)
}

/// Parses one scenario row `sx sy sz gx gy gz optimal_cost heuristic_ratio`.
fn parse_scenario(line: &str) -> std::result::Result<Scenario, String> {
    let mut fields = [""; 8];
    let mut parts = line.split_ascii_whitespace();
    for (n, field) in fields.iter_mut().enumerate() {
        *field = parts.next().ok_or_else(|| {
            format!(
                "expected 8 fields `{}`, found {n} in `{line}`",
                SCENARIO_FIELDS.join(" ")
            )
        })?;
    }
    if let Some(extra) = parts.next() {
        return Err(format!(
            "unexpected 9th field `{extra}` in `{line}`: version 1 rows have 8 fields"
        ));
    }
    let mut coords = [0u32; 6];
    for ((c, text), name) in coords.iter_mut().zip(&fields).zip(SCENARIO_FIELDS) {
        *c = parse_uint::<u32>(name, text)?;
    }
    let [optimal_cost, heuristic_ratio] =
        [6, 7].map(|n| parse_non_negative(SCENARIO_FIELDS[n], fields[n]));
    Ok(Scenario {
        start: GridIndex::new(coords[0], coords[1], coords[2]),
        goal: GridIndex::new(coords[3], coords[4], coords[5]),
        optimal_cost: optimal_cost?,
        heuristic_ratio: heuristic_ratio?,
    })
}

/// Parses a finite number ≥ 0.
fn parse_non_negative(what: &str, text: &str) -> std::result::Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        Ok(_) => Err(format!("{what} `{text}` must be a finite number ≥ 0")),
        Err(_) => Err(format!("{what} `{text}` is not a number")),
    }
}

/// Reads a `.3dscen` file; see [`parse_3dscen`].
///
/// # Errors
/// [`GridError::Io`] when the file cannot be opened or read, and the errors of [`parse_3dscen`].
pub fn read_3dscen(path: impl AsRef<Path>) -> Result<ScenarioFile> {
    let path = path.as_ref();
    let file = File::open(path).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_3dscen(BufReader::new(file), &path.display().to_string())
}

#[cfg(test)]
mod tests;
