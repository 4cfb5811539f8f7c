//! Inflates (or density-maps) a city-like grid once and prints the time and the peak memory, for
//! `/usr/bin/time -v` and the city-size numbers of docs/performance.md.
//!
//! `cargo run --release --example inflate_city -- [inflate|density] [radius_m] [side_m]
//! [height_m] [resolution_m]`
//!
//! Defaults: `inflate 0.5 2000 200 1`, the 2 km × 2 km × 200 m city at 1 m (800 M cells). The
//! grid is the benchmark's (`benches/common/city.rs`): 80 m blocks, 20 m streets, random heights.

use std::time::Instant;

#[path = "../benches/common/city.rs"]
mod city;

/// Peak resident memory of this process so far (`VmHWM`), bytes; 0 where `/proc` is missing.
fn peak_rss_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

/// CPU time (user + system, all threads) of this process so far, seconds, from `/proc/self/stat`
/// (clock ticks of 1/100 s); 0 where `/proc` is missing. On a shared machine this is steadier
/// than the wall clock.
fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
            let rest = s.rsplit_once(')')?.1;
            let f: Vec<&str> = rest.split_whitespace().collect();
            Some(f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?)
        })
        .map_or(0.0, |ticks| ticks / 100.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mode = args.first().map_or("inflate", String::as_str);
    let num = |i: usize, default: f64| args.get(i).map_or(Ok(default), |a| a.parse::<f64>());
    let radius_m = num(1, 0.5)?;
    let side_m = num(2, 2000.0)?;
    let height_m = num(3, 200.0)?;
    let resolution_m = num(4, 1.0)?;

    let grid = city::city_grid(side_m, height_m, resolution_m, 7);
    let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
    let bit_grid = grid.occupancy_bytes() as u64;
    let before = peak_rss_bytes();
    println!(
        "city {:?} cells ({} M), {} occupied, bit grid {:.1} MiB, peak RSS before {:.1} MiB",
        grid.dims(),
        grid.cell_count() / 1_000_000,
        grid.occupied_count(),
        mib(bit_grid),
        mib(before)
    );
    let t = Instant::now();
    let cpu = cpu_seconds();
    let (what, extra_output) = match mode {
        "inflate" => {
            let out = grid.inflate(radius_m)?;
            let s = t.elapsed().as_secs_f64();
            let c = cpu_seconds() - cpu;
            println!(
                "inflate({radius_m}) {s:.3} s wall, {c:.2} s CPU, {} occupied",
                out.occupied_count()
            );
            ("inflate", out.occupancy_bytes() as u64)
        }
        "density" => {
            let map = grid.density_map(dastar::grid::OutsideCells::Free);
            let s = t.elapsed().as_secs_f64();
            let c = cpu_seconds() - cpu;
            let busy = map.counts().iter().filter(|&&n| n > 0).count();
            println!(
                "density_map {s:.3} s wall, {c:.2} s CPU, {busy} cells with an occupied neighbour"
            );
            ("density", map.counts().len() as u64)
        }
        other => return Err(format!("unknown mode {other:?}: inflate or density").into()),
    };
    let after = peak_rss_bytes();
    println!(
        "{what}: peak RSS {:.1} MiB, {:.1} MiB above the input before, of which {:.1} MiB is the \
         output; {:.1} MiB of working memory",
        mib(after),
        mib(after.saturating_sub(before)),
        mib(extra_output),
        mib(after.saturating_sub(before).saturating_sub(extra_output))
    );
    Ok(())
}
