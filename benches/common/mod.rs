//! Inputs shared by benchmarks and examples (`scan.rs` is included by path where only it is needed).

pub mod city;
