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
#[allow(clippy::unwrap_used, reason = "tests may unwrap")]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    const DATA: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/voxel-benchmarks/"
    );

    fn data(name: &str) -> String {
        format!("{DATA}{name}")
    }

    /// Parses `text` as a map and returns the `MapFormat` error's line and message.
    fn map_error(text: &str) -> (usize, String) {
        format_error(parse_3dmap(text.as_bytes(), "<memory>").unwrap_err())
    }

    fn scen_error(text: &str) -> (usize, String) {
        format_error(parse_3dscen(text.as_bytes(), "<memory>").unwrap_err())
    }

    fn format_error(err: GridError) -> (usize, String) {
        match err {
            GridError::MapFormat {
                path,
                line,
                message,
            } => {
                assert_eq!(path, "<memory>");
                (line, message)
            }
            other => panic!("expected a MapFormat error, got {other:?}"),
        }
    }

    fn assert_names(message: &str, parts: &[&str]) {
        for part in parts {
            assert!(message.contains(part), "`{message}` should name `{part}`");
        }
    }

    // ---- .3dmap: malformed input ----

    #[test]
    fn empty_file_is_refused() {
        let (line, message) = map_error("");
        assert_eq!(line, 1);
        assert_names(&message, &["empty file", "voxel X Y Z"]);
    }

    #[test]
    fn blank_only_file_is_refused_as_empty() {
        let (line, message) = map_error("\n  \n\r\n");
        assert_eq!(line, 3);
        assert_names(&message, &["empty file"]);
    }

    #[test]
    fn unknown_header_type_is_named() {
        let (line, message) = map_error("voxels 3 3 3\n0 0 0\n");
        assert_eq!(line, 1);
        assert_names(&message, &["unknown map type `voxels`"]);
    }

    #[test]
    fn garbage_header_is_refused() {
        let (line, message) = map_error("%% not a map %%\n");
        assert_eq!(line, 1);
        assert_names(&message, &["`%%`"]);
    }

    #[test]
    fn header_with_missing_size_is_refused() {
        let (line, message) = map_error("voxel 3 3\n");
        assert_eq!(line, 1);
        assert_names(&message, &["has 3 fields, expected 4", "`voxel 3 3`"]);
    }

    #[test]
    fn header_without_sizes_is_refused() {
        let (line, message) = map_error("rev_voxel\n");
        assert_eq!(line, 1);
        assert_names(&message, &["has 1 field,", "`rev_voxel`"]);
    }

    #[test]
    fn header_with_trailing_field_is_refused() {
        let (line, message) = map_error("voxel 3 3 3 junk\n");
        assert_eq!(line, 1);
        assert_names(&message, &["5th field `junk`"]);
    }

    #[test]
    fn non_integer_header_size_is_named() {
        let (line, message) = map_error("voxel 3 3.5 3\n");
        assert_eq!(line, 1);
        assert_names(&message, &["y size `3.5`", "not a non-negative integer"]);
    }

    #[test]
    fn negative_header_size_is_named() {
        let (line, message) = map_error("voxel 3 3 -3\n");
        assert_eq!(line, 1);
        assert_names(&message, &["z size `-3` is negative"]);
    }

    #[test]
    fn zero_dimension_is_refused() {
        let (line, message) = map_error("voxel 3 0 3\n");
        assert_eq!(line, 1);
        assert_names(&message, &["3×0×3"]);
    }

    #[test]
    fn absurd_header_is_refused_before_reading_cells() {
        // 10^15 cells would need 125 TB of bits: the header alone is refused, naming the size.
        let (line, message) = map_error("voxel 100000 100000 100000\n0 0 0\n");
        assert_eq!(line, 1);
        assert_names(&message, &["100000×100000×100000"]);
    }

    #[test]
    fn dimension_past_u32_is_refused() {
        let (line, message) = map_error("voxel 4294967296 1 1\n");
        assert_eq!(line, 1);
        assert_names(&message, &["4294967296×1×1"]);
    }

    #[test]
    fn out_of_range_coordinate_is_named_with_the_dims() {
        let (line, message) = map_error("voxel 3 4 5\n0 0 0\n2 4 1\n");
        assert_eq!(line, 3);
        assert_names(&message, &["(2, 4, 1)", "3×4×5"]);
    }

    #[test]
    fn missing_coordinate_field_is_refused() {
        let (line, message) = map_error("voxel 3 3 3\n1 1 1\n1 2\n");
        assert_eq!(line, 3);
        assert_names(&message, &["found 2", "`1 2`"]);
    }

    #[test]
    fn extra_coordinate_field_is_refused() {
        let (line, message) = map_error("voxel 3 3 3\n1 1 1 zz\n");
        assert_eq!(line, 2);
        assert_names(&message, &["4th field `zz`"]);
    }

    #[test]
    fn non_integer_coordinate_is_named() {
        let (line, message) = map_error("voxel 3 3 3\n1 b 1\n");
        assert_eq!(line, 2);
        assert_names(&message, &["y `b` is not a non-negative integer"]);
    }

    #[test]
    fn negative_coordinate_is_named() {
        let (line, message) = map_error("voxel 3 3 3\n-1 1 1\n");
        assert_eq!(line, 2);
        assert_names(&message, &["x `-1` is negative"]);
    }

    #[test]
    fn overflowing_coordinate_is_named() {
        let (line, message) = map_error("voxel 3 3 3\n1 1 99999999999\n");
        assert_eq!(line, 2);
        assert_names(&message, &["z `99999999999` is too large"]);
    }

    #[test]
    fn invalid_utf8_is_a_format_error_on_its_line() {
        let bytes = b"voxel 3 3 3\n1 1 1\n\xff\xfe 1 1\n";
        let (line, message) = format_error(parse_3dmap(&bytes[..], "<memory>").unwrap_err());
        assert_eq!(line, 3);
        assert_names(&message, &["UTF-8"]);
    }

    #[test]
    fn missing_file_is_an_io_error_naming_the_path() {
        let err = read_3dmap("/nonexistent/dir/map.3dmap").unwrap_err();
        assert!(
            matches!(&err, GridError::Io { path, .. } if path.ends_with("map.3dmap")),
            "{err:?}"
        );
    }

    #[test]
    fn format_errors_print_source_and_line() {
        let err = parse_3dmap("voxel 2 2 2\n\n5 0 0\n".as_bytes(), "maps/x.3dmap").unwrap_err();
        assert_eq!(
            err.to_string(),
            "maps/x.3dmap:3: voxel (5, 0, 0) lies outside the 2×2×2 map"
        );
    }

    // ---- .3dmap: semantics ----

    #[test]
    fn voxel_lists_blocked_cells() {
        let grid = parse_3dmap("voxel 3 2 2\n2 1 1\n0 1 0\n".as_bytes(), "<memory>").unwrap();
        assert_eq!(grid.dims(), [3, 2, 2]);
        assert_relative_eq!(grid.resolution_m(), 1.0);
        assert_eq!(grid.origin(), Point3::origin());
        assert_eq!(
            grid.occupied_cells().collect::<Vec<_>>(),
            vec![GridIndex::new(0, 1, 0), GridIndex::new(2, 1, 1)]
        );
    }

    #[test]
    fn rev_voxel_lists_free_cells_and_blocks_the_rest() {
        let grid = parse_3dmap("rev_voxel 2 2 2\n0 0 0\n1 1 1\n".as_bytes(), "<memory>").unwrap();
        assert_eq!(grid.occupied_count(), 6);
        assert!(!grid.is_occupied(GridIndex::new(0, 0, 0)));
        assert!(!grid.is_occupied(GridIndex::new(1, 1, 1)));
        assert!(grid.is_occupied(GridIndex::new(1, 0, 0)));
        assert!(grid.is_occupied(GridIndex::new(0, 1, 1)));
        // Bits past the last cell stay zero, as `words` promises.
        assert_eq!(grid.words(), &[0b0111_1110]);
    }

    #[test]
    fn duplicate_voxels_are_harmless() {
        let text = "voxel 3 3 3\n1 1 1\n1 1 1\n2 0 1\n1 1 1\n";
        let grid = parse_3dmap(text.as_bytes(), "<memory>").unwrap();
        assert_eq!(grid.occupied_count(), 2);
        let rev = parse_3dmap(
            text.replacen("voxel", "rev_voxel", 1).as_bytes(),
            "<memory>",
        )
        .unwrap();
        assert_eq!(rev.occupied_count(), 27 - 2);
    }

    #[test]
    fn crlf_line_endings_and_blank_lines_are_accepted() {
        let unix = parse_3dmap("voxel 3 3 3\n0 0 0\n2 2 2\n".as_bytes(), "<memory>").unwrap();
        let windows = parse_3dmap(
            "\r\nvoxel 3 3 3\r\n0 0 0\r\n\r\n2 2 2\r\n\r\n".as_bytes(),
            "<memory>",
        )
        .unwrap();
        assert_eq!(unix.occupied_count(), 2);
        assert_eq!(windows, unix);
        let no_final_newline =
            parse_3dmap("voxel 3 3 3\n0 0 0\n2 2 2".as_bytes(), "<memory>").unwrap();
        assert_eq!(no_final_newline, unix);
    }

    #[test]
    fn tabs_and_repeated_spaces_separate_fields() {
        let grid = parse_3dmap("voxel\t3  3 3\n 1\t2   0 \n".as_bytes(), "<memory>").unwrap();
        assert!(grid.is_occupied(GridIndex::new(1, 2, 0)));
        assert_eq!(grid.occupied_count(), 1);
    }

    #[test]
    fn writes_listed_voxels_in_flat_order() {
        let mut grid = VoxelGrid::new([2, 2, 1], 1.0, Point3::origin()).unwrap();
        grid.set(GridIndex::new(1, 1, 0), true).unwrap();
        grid.set(GridIndex::new(1, 0, 0), true).unwrap();
        let mut voxel = Vec::new();
        write_3dmap(&grid, &mut voxel, MapKind::Voxel).unwrap();
        assert_eq!(
            String::from_utf8(voxel).unwrap(),
            "voxel 2 2 1\n1 0 0\n1 1 0\n"
        );
        let mut rev = Vec::new();
        write_3dmap(&grid, &mut rev, MapKind::RevVoxel).unwrap();
        assert_eq!(
            String::from_utf8(rev).unwrap(),
            "rev_voxel 2 2 1\n0 0 0\n0 1 0\n"
        );
    }

    #[test]
    fn smaller_for_picks_the_kind_with_fewer_lines() {
        let mut grid = VoxelGrid::new([3, 1, 1], 1.0, Point3::origin()).unwrap();
        assert_eq!(MapKind::smaller_for(&grid), MapKind::Voxel);
        grid.set_flat(0, true);
        assert_eq!(MapKind::smaller_for(&grid), MapKind::Voxel);
        grid.set_flat(1, true);
        assert_eq!(MapKind::smaller_for(&grid), MapKind::RevVoxel);
    }

    #[test]
    fn save_and_read_round_trip_through_a_file() {
        let mut grid = VoxelGrid::new([5, 4, 3], 1.0, Point3::origin()).unwrap();
        grid.set(GridIndex::new(4, 3, 2), true).unwrap();
        grid.set(GridIndex::new(0, 2, 1), true).unwrap();
        let path = std::env::temp_dir().join(format!("dastar-mapio-{}.3dmap", std::process::id()));
        save_3dmap(&grid, &path, MapKind::RevVoxel).unwrap();
        let back = read_3dmap(&path);
        std::fs::remove_file(&path).unwrap();
        assert_eq!(back.unwrap(), grid);
    }

    #[test]
    fn saving_to_an_impossible_path_is_an_io_error() {
        let grid = VoxelGrid::new([1, 1, 1], 1.0, Point3::origin()).unwrap();
        let err = save_3dmap(&grid, "/nonexistent/dir/out.3dmap", MapKind::Voxel).unwrap_err();
        assert!(matches!(err, GridError::Io { .. }), "{err:?}");
    }

    fn random_grid() -> impl Strategy<Value = VoxelGrid> {
        (1u32..12, 1u32..12, 1u32..12, 0.0f64..1.0)
            .prop_flat_map(|(nx, ny, nz, density)| {
                let n = (nx * ny * nz) as usize;
                (
                    Just([nx, ny, nz]),
                    prop::collection::vec(prop::bool::weighted(density), n),
                )
            })
            .prop_map(|(dims, occ)| {
                VoxelGrid::from_occupancy(dims, 1.0, Point3::origin(), &occ).unwrap()
            })
    }

    proptest! {
        #[test]
        fn write_then_parse_round_trips_under_both_kinds(grid in random_grid()) {
            for kind in [MapKind::Voxel, MapKind::RevVoxel] {
                let mut bytes = Vec::new();
                write_3dmap(&grid, &mut bytes, kind).unwrap();
                let listed = match kind {
                    MapKind::Voxel => grid.occupied_count(),
                    MapKind::RevVoxel => grid.cell_count() - grid.occupied_count(),
                };
                prop_assert_eq!(std::str::from_utf8(&bytes).unwrap().lines().count(), listed + 1);
                let back = parse_3dmap(&bytes[..], "<memory>").unwrap();
                prop_assert_eq!(&back, &grid);
            }
        }
    }

    // ---- .3dmap: the benchmark maps ----

    #[test]
    fn simple_map_loads_with_its_dims_and_512_blocked() {
        let grid = read_3dmap(data("Simple.3dmap")).unwrap();
        assert_eq!(grid.dims(), [105, 132, 105]);
        assert_eq!(grid.occupied_count(), 512);
        // The file's first voxel line is `50 50 50`.
        assert!(grid.is_occupied(GridIndex::new(50, 50, 50)));
    }

    #[test]
    fn complex_map_loads_with_its_dims_and_46298_blocked() {
        let grid = read_3dmap(data("Complex.3dmap")).unwrap();
        assert_eq!(grid.dims(), [246, 154, 205]);
        assert_eq!(grid.occupied_count(), 46_298);
    }

    #[test]
    fn complex_map_written_back_lists_the_same_voxels() {
        // The file lists voxels in its own order, so compare as sets of lines.
        let text = std::fs::read_to_string(data("Complex.3dmap")).unwrap();
        let grid = parse_3dmap(text.as_bytes(), "Complex.3dmap").unwrap();
        let mut out = Vec::new();
        write_3dmap(&grid, &mut out, MapKind::Voxel).unwrap();
        let out = String::from_utf8(out).unwrap();
        let mut original: Vec<&str> = text.lines().collect();
        let mut written: Vec<&str> = out.lines().collect();
        assert_eq!(original[0], written[0]);
        original.sort_unstable();
        written.sort_unstable();
        assert_eq!(original, written);
    }

    // ---- .3dscen: malformed input ----

    const ROW: &str = "56 76 52 48 85 45 15.31710829 1.054";

    #[test]
    fn empty_scenario_file_is_refused() {
        let (line, message) = scen_error("");
        assert_eq!(line, 1);
        assert_names(&message, &["empty file", "version 1"]);
    }

    #[test]
    fn unsupported_version_is_named() {
        let (line, message) = scen_error(&format!("version 2\nSimple.3dmap\n{ROW} 0.5\n"));
        assert_eq!(line, 1);
        assert_names(&message, &["version `2`"]);
    }

    #[test]
    fn garbage_version_line_is_refused() {
        let (line, message) = scen_error(&format!("Version: one\nSimple.3dmap\n{ROW}\n"));
        assert_eq!(line, 1);
        assert_names(&message, &["`Version: one`"]);
    }

    #[test]
    fn missing_map_name_is_refused() {
        let (line, message) = scen_error(&format!("version 1\n\n{ROW}\n"));
        assert_eq!(line, 2);
        assert_names(&message, &["map file name"]);
    }

    #[test]
    fn row_with_a_missing_field_is_refused() {
        let (line, message) = scen_error(&format!("version 1\nm\n{ROW}\n1 2 3 4 5 6 7\n"));
        assert_eq!(line, 4);
        assert_names(&message, &["expected 8 fields", "found 7"]);
    }

    #[test]
    fn row_with_an_extra_field_is_refused() {
        let (line, message) = scen_error(&format!("version 1\nm\n{ROW} 0.25\n"));
        assert_eq!(line, 3);
        assert_names(&message, &["9th field `0.25`"]);
    }

    #[test]
    fn non_integer_scenario_coordinate_names_the_field() {
        let (line, message) = scen_error("version 1\nm\n1 2 3 4 5.5 6 7.0 1.0\n");
        assert_eq!(line, 3);
        assert_names(&message, &["gy `5.5`"]);
    }

    #[test]
    fn negative_scenario_coordinate_names_the_field() {
        let (line, message) = scen_error("version 1\nm\n1 -2 3 4 5 6 7.0 1.0\n");
        assert_eq!(line, 3);
        assert_names(&message, &["sy `-2` is negative"]);
    }

    #[test]
    fn non_numeric_cost_names_the_field() {
        let (line, message) = scen_error("version 1\nm\n1 2 3 4 5 6 seven 1.0\n");
        assert_eq!(line, 3);
        assert_names(&message, &["optimal_cost `seven` is not a number"]);
    }

    #[test]
    fn negative_cost_is_refused() {
        let (line, message) = scen_error("version 1\nm\n1 2 3 4 5 6 -7.5 1.0\n");
        assert_eq!(line, 3);
        assert_names(&message, &["optimal_cost `-7.5`", "finite number ≥ 0"]);
    }

    #[test]
    fn non_finite_cost_is_refused() {
        for cost in ["NaN", "inf"] {
            let (line, message) = scen_error(&format!("version 1\nm\n1 2 3 4 5 6 {cost} 1.0\n"));
            assert_eq!(line, 3);
            assert_names(&message, &[&format!("optimal_cost `{cost}`"), "finite"]);
        }
    }

    #[test]
    fn non_numeric_ratio_names_the_field() {
        let (line, message) = scen_error("version 1\nm\n1 2 3 4 5 6 7.0 x\n");
        assert_eq!(line, 3);
        assert_names(&message, &["heuristic_ratio `x`"]);
    }

    #[test]
    fn blank_line_between_rows_is_refused() {
        let (line, message) = scen_error(&format!("version 1\nm\n{ROW}\n\n{ROW}\n"));
        assert_eq!(line, 4);
        assert_names(&message, &["blank line", "line 5"]);
    }

    #[test]
    fn trailing_blank_lines_and_crlf_are_accepted() {
        let file = parse_3dscen(
            format!("version 1\r\nSimple.3dmap\r\n{ROW}\r\n{ROW}\r\n\r\n\n").as_bytes(),
            "<memory>",
        )
        .unwrap();
        assert_eq!(file.map_name, "Simple.3dmap");
        assert_eq!(file.scenarios.len(), 2);
        assert_relative_eq!(file.scenarios[1].heuristic_ratio, 1.054);
    }

    #[test]
    fn check_against_names_the_row_line_and_cell() {
        let file = parse_3dscen(
            format!("version 1\nm\n{ROW}\n1 1 1 99 0 0 9.0 1.0\n").as_bytes(),
            "x",
        )
        .unwrap();
        let grid = VoxelGrid::new([100, 100, 100], 1.0, Point3::origin()).unwrap();
        file.check_against(&grid).unwrap();
        let small = VoxelGrid::new([9, 100, 100], 1.0, Point3::origin()).unwrap();
        let err = file.check_against(&small).unwrap_err();
        let GridError::MapFormat { line, message, .. } = err else {
            panic!("expected MapFormat, got {err:?}");
        };
        // Row 0's start (56, 76, 52) is already outside a 9-wide map.
        assert_eq!(line, 3);
        assert_names(&message, &["start (56, 76, 52)", "9×100×100"]);
        let narrow = VoxelGrid::new([99, 100, 100], 1.0, Point3::origin()).unwrap();
        let GridError::MapFormat { line, message, .. } = file.check_against(&narrow).unwrap_err()
        else {
            panic!("expected MapFormat");
        };
        assert_eq!(line, 4);
        assert_names(&message, &["scenario 1: goal (99, 0, 0)", "99×100×100"]);
    }

    // ---- .3dscen: the benchmark scenarios ----

    #[test]
    fn simple_scenarios_parse_and_match_the_file() {
        let file = read_3dscen(data("Simple.3dmap.3dscen")).unwrap();
        assert_eq!(file.version, 1);
        assert_eq!(file.map_name, "Simple.3dmap");
        assert_eq!(file.scenarios.len(), 10_000);

        let text = std::fs::read_to_string(data("Simple.3dmap.3dscen")).unwrap();
        let first: Vec<&str> = text.lines().nth(2).unwrap().split_whitespace().collect();
        let s = file.scenarios[0];
        let ints: Vec<u32> = first[..6].iter().map(|f| f.parse().unwrap()).collect();
        assert_eq!(s.start.to_array(), [ints[0], ints[1], ints[2]]);
        assert_eq!(s.goal.to_array(), [ints[3], ints[4], ints[5]]);
        assert_relative_eq!(s.optimal_cost, first[6].parse::<f64>().unwrap());
        assert_relative_eq!(s.heuristic_ratio, first[7].parse::<f64>().unwrap());
        // And the literal values, in case both readings were wrong the same way.
        assert_eq!(s.start, GridIndex::new(56, 76, 52));
        assert_relative_eq!(s.optimal_cost, 15.317_108_29);
    }

    #[test]
    fn simple_scenarios_lie_inside_the_map_on_free_voxels() {
        let grid = read_3dmap(data("Simple.3dmap")).unwrap();
        let file = read_3dscen(data("Simple.3dmap.3dscen")).unwrap();
        file.check_against(&grid).unwrap();
        for (row, s) in file.scenarios.iter().enumerate() {
            assert!(
                !grid.is_occupied(s.start),
                "row {row}: start {} blocked",
                s.start
            );
            assert!(
                !grid.is_occupied(s.goal),
                "row {row}: goal {} blocked",
                s.goal
            );
            assert!(
                s.optimal_cost > 0.0 && s.heuristic_ratio >= 1.0,
                "row {row}: {s:?}"
            );
        }
    }

    #[test]
    fn a1_the_largest_map_loads_with_its_scenarios_on_free_voxels() {
        // 89 M cells, 123 k lines (about 10 ms at the dev profile's opt-level 1; a timing belongs
        // in a benchmark, not in an assertion that a loaded machine can fail).
        let grid = read_3dmap(data("A1.3dmap")).unwrap();
        let file = read_3dscen(data("A1.3dmap.3dscen")).unwrap();
        assert_eq!(grid.dims(), [896, 390, 255]);
        assert_eq!(grid.occupied_count(), 123_236);
        assert_eq!(file.map_name, "A1.3dmap");
        assert_eq!(file.scenarios.len(), 10_000);
        file.check_against(&grid).unwrap();
        assert!(
            file.scenarios
                .iter()
                .all(|s| !grid.is_occupied(s.start) && !grid.is_occupied(s.goal))
        );
    }
}
