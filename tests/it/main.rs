//! Cross-crate integration tests: real benchmark data and the end-to-end path.

mod alloc;
mod benchmarks;
mod cli;
mod determinism;
mod flight_safety;
mod fly;
mod maps;
mod path_generator;
mod pipeline;
mod profile_limits;
