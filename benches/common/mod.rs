//! Inputs shared by benchmarks and examples.

pub mod city;
