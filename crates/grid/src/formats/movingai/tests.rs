//! Tests of the MovingAI `.3dmap` and `.3dscen` readers and writer.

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
    let no_final_newline = parse_3dmap("voxel 3 3 3\n0 0 0\n2 2 2".as_bytes(), "<memory>").unwrap();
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
