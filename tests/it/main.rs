//! Cross-crate integration tests: real benchmark data and the end-to-end path.

/// The benchmark maps' folder ([`benchmarks::data_dir`]), or a return from the test, which
/// skips it, when the folder is missing.
macro_rules! data_dir_or_skip {
    () => {
        match crate::benchmarks::data_dir() {
            Some(dir) => dir,
            None => return,
        }
    };
}

mod alloc;
mod benchmarks;
mod cli;
mod determinism;
mod fleet;
mod flight_safety;
mod fly;
mod geo;
mod maps;
mod online;
mod path_generator;
mod pipeline;
mod profile_limits;
mod real_maps;
