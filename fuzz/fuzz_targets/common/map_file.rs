//! Shared by the map-file targets: the fuzzer's bytes become a file with the format's extension,
//! read through `load_map` with bounds given, so no input can ask for a huge grid.
use std::path::PathBuf;

use dastar_grid::nalgebra::Point3;
use dastar_grid::{MapOptions, load_map};

/// Writes `data` to a per-process file ending in `.ext` and loads it; any outcome but a panic
/// is fine. Every grid that comes back lies within the bounds asked for.
pub fn load(data: &[u8], ext: &str, bounded: bool) {
    let path = PathBuf::from(format!("/dev/shm/dastar-fuzz-{}.{ext}", std::process::id()));
    if std::fs::write(&path, data).is_err() {
        return;
    }
    let options = MapOptions {
        resolution: Some(1.0),
        origin: bounded.then(Point3::origin),
        shape: bounded.then_some([32, 32, 32]),
        default_height_m: Some(10.0),
        ..MapOptions::default()
    };
    if let Ok(grid) = load_map(&path, &options) {
        if bounded {
            assert_eq!(grid.dims(), [32, 32, 32]);
        }
    }
}
