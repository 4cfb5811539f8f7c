//! `load_map` on fuzzed `.las` files: a grid or a typed error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "common/map_file.rs"]
mod map_file;

fuzz_target!(|data: &[u8]| map_file::load(data, "las", true));
