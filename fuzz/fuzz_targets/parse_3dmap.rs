//! `.3dmap` parser: any bytes give a grid or a typed error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(grid) = dastar_grid::parse_3dmap(data, "fuzz") {
        // A parsed map writes back and parses to the same occupancy.
        let mut out = Vec::new();
        let kind = dastar_grid::MapKind::smaller_for(&grid);
        dastar_grid::write_3dmap(&grid, &mut out, kind).expect("writing to memory cannot fail");
        let again = dastar_grid::parse_3dmap(out.as_slice(), "fuzz-roundtrip").expect("round trip");
        assert_eq!(grid.dims(), again.dims());
        assert_eq!(grid.occupied_count(), again.occupied_count());
    }
});
