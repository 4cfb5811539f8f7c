//! Tests of the OctoMap reader and writer.

use super::*;
use crate::GridIndex;

fn bt(size: u64, res: &str, data: &[u8]) -> Vec<u8> {
    let mut file =
        format!("{HEADER_LINE}\n# comment\nid OcTree\nsize {size}\nres {res}\ndata\n").into_bytes();
    file.extend_from_slice(data);
    file
}

/// A chain from the root to one depth-16 inner node whose children 0 and 1 are an
/// occupied and a free leaf: keys (32768, 32768, 32768) and (32769, 32768, 32768).
fn chain() -> (u64, Vec<u8>) {
    let mut data = Vec::new();
    // The root's child 7 (x, y, z high half) holds key 32768; below it always child 0.
    data.extend_from_slice(&[0x00, 0xc0]);
    for _ in 1..15 {
        data.extend_from_slice(&[0x03, 0x00]);
    }
    data.extend_from_slice(&[0b0110, 0x00]);
    // Nodes: root + 15 inner + 2 leaves.
    (18, data)
}

#[test]
fn reads_a_hand_made_tree() {
    let (size, data) = chain();
    let (header, grid) =
        parse_octomap(&bt(size, "0.5", &data), UnknownSpace::Free).expect("valid tree");
    assert_eq!(header.size, 18);
    assert_eq!(grid.dims(), [2, 1, 1]);
    assert_eq!(grid.origin(), Point3::origin());
    assert!(grid.is_occupied(GridIndex::new(0, 0, 0)));
    assert!(!grid.is_occupied(GridIndex::new(1, 0, 0)));
}

#[test]
fn node_count_truncation_and_trailing_bytes_are_errors() {
    let (size, data) = chain();
    let err = parse_octomap(&bt(size + 1, "0.5", &data), UnknownSpace::Free).unwrap_err();
    assert!(
        matches!(
            err,
            OctomapError::NodeCountMismatch {
                header: 19,
                tree: 18
            }
        ),
        "{err}"
    );
    let err = parse_octomap(
        &bt(size, "0.5", &data[..data.len() - 1]),
        UnknownSpace::Free,
    )
    .unwrap_err();
    assert!(
        matches!(err, OctomapError::Truncated { offset: 30 }),
        "{err}"
    );
    let mut long = data.clone();
    long.push(0);
    let err = parse_octomap(&bt(size, "0.5", &long), UnknownSpace::Free).unwrap_err();
    assert!(
        matches!(err, OctomapError::TrailingBytes { extra: 1, .. }),
        "{err}"
    );
    let err = parse_octomap(&bt(u64::MAX, "0.5", &data), UnknownSpace::Free).unwrap_err();
    assert!(matches!(err, OctomapError::AbsurdNodeCount { .. }), "{err}");
}

#[test]
fn bad_headers_are_errors() {
    let (size, data) = chain();
    let mut wrong = bt(size, "0.5", &data);
    wrong[2] = b'X';
    assert!(matches!(
        parse_octomap(&wrong, UnknownSpace::Free).unwrap_err(),
        OctomapError::NotOctomap { .. }
    ));
    for res in ["0", "-1", "nan", "x"] {
        let err = parse_octomap(&bt(size, res, &data), UnknownSpace::Free).unwrap_err();
        assert!(err.to_string().contains("res"), "{err}");
    }
    let err = parse_octomap(
        b"# Octomap OcTree binary file\nid OcTree\n",
        UnknownSpace::Free,
    )
    .unwrap_err();
    assert!(matches!(err, OctomapError::Header { line: 3, .. }), "{err}");
}

/// Another occupancy tree's binary file (`grid_map` ships a `ColorOcTree`'s) holds the same bits,
/// and reads as OctoMap's `readBinary` reads it.
#[test]
fn a_color_tree_file_reads_like_an_octree_file() {
    let (size, data) = chain();
    let (_, plain) = parse_octomap(&bt(size, "0.5", &data), UnknownSpace::Free).unwrap();
    let mut color =
        format!("{HEADER_LINE}\nid ColorOcTree\nsize {size}\nres 0.5\ndata\n").into_bytes();
    color.extend_from_slice(&data);
    let (header, grid) = parse_octomap(&color, UnknownSpace::Free).unwrap();
    assert_eq!((header.id.as_str(), grid), ("ColorOcTree", plain));
}

#[test]
fn a_leaf_below_the_last_level_is_an_error() {
    let (size, mut data) = chain();
    let last = data.len() - 2;
    data[last] = 0b11;
    data.extend_from_slice(&[0, 0]);
    let err = parse_octomap(&bt(size, "0.5", &data), UnknownSpace::Free).unwrap_err();
    assert!(matches!(err, OctomapError::TooDeep { .. }), "{err}");
}

#[test]
fn pruned_leaves_fill_their_whole_cube() {
    // Root, its child 7, then child 0 down to depth 13, whose children 0 and 1 are an
    // occupied and a free leaf of 4 cells per axis.
    let mut data = vec![0x00, 0xc0];
    for _ in 1..13 {
        data.extend_from_slice(&[0x03, 0x00]);
    }
    data.extend_from_slice(&[0b0110, 0x00]);
    let (_, grid) = parse_octomap(&bt(16, "0.5", &data), UnknownSpace::Free).expect("valid");
    assert_eq!(grid.dims(), [8, 4, 4]);
    assert_eq!(grid.occupied_count(), 64);
    assert!(grid.is_occupied(GridIndex::new(3, 3, 3)));
    assert!(!grid.is_occupied(GridIndex::new(4, 0, 0)));
}

#[test]
fn a_huge_pruned_leaf_is_refused_before_allocating() {
    // An occupied leaf at depth 2 spans 16384 cells per axis: 4.4e12 cells.
    let data = [0x03, 0x00, 0x00, 0x80];
    let err = parse_octomap(&bt(3, "1", &data), UnknownSpace::Free).unwrap_err();
    assert!(
        matches!(err, OctomapError::Grid(GridError::TooManyCells { .. })),
        "{err}"
    );
}

#[test]
fn write_then_read_is_the_same_grid() {
    let mut grid = VoxelGrid::new([37, 20, 9], 0.25, Point3::new(-2.0, 1.5, 0.0)).expect("grid");
    for (i, j, k) in [(0, 0, 0), (36, 19, 8), (5, 7, 3), (6, 7, 3)] {
        grid.set(GridIndex::new(i, j, k), true).expect("in grid");
    }
    for i in 10..30 {
        for j in 0..20 {
            grid.set(GridIndex::new(i, j, 2), true).expect("in grid");
        }
    }
    let mut bytes = Vec::new();
    write_octomap(&grid, &mut bytes).expect("writes");
    for unknown in [UnknownSpace::Free, UnknownSpace::Occupied] {
        let (header, back) = parse_octomap(&bytes, unknown).expect("reads back");
        assert!((header.resolution_m - 0.25).abs() < 1e-12);
        assert_eq!(back, grid);
    }
}

#[test]
fn off_lattice_grids_are_refused() {
    let grid = VoxelGrid::new([2, 2, 2], 1.0, Point3::new(0.5, 0.0, 0.0)).expect("grid");
    let err = write_octomap(&grid, Vec::new()).unwrap_err();
    assert!(matches!(err, OctomapError::OffLattice { .. }), "{err}");
    let grid = VoxelGrid::new([2, 2, 2], 1.0, Point3::new(32767.0, 0.0, 0.0)).expect("grid");
    let err = write_octomap(&grid, Vec::new()).unwrap_err();
    assert!(
        matches!(err, OctomapError::OutsideTree { axis: 'x', .. }),
        "{err}"
    );
}
