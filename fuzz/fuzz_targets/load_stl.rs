//! `load_map` on fuzzed `.stl` files: a grid or a typed error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "common/map_file.rs"]
mod map_file;

fuzz_target!(|data: &[u8]| map_file::load(data, "stl", true));
