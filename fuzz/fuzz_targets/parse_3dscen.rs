//! `.3dscen` parser: any bytes give scenarios or a typed error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = dastar_grid::parse_3dscen(data, "fuzz");
});
