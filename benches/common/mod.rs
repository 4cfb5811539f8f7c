//! Inputs shared by benchmarks and examples (`scan.rs` and `paper_paths.rs` are included by path
//! where only they are needed).

pub mod city;
