//! Strategic deconfliction at city scale: checking one new flight against 10,000 accepted ones
//! (the broad phase and every exact conflict sweep it leads to), and resolving a batch of 1,000
//! intents. The 2 km × 2 km × 200 m city at 1 m (`Scene::city`, seed 0) with the fleet study's
//! intents (`fleet::random_intents`: street level, ≥ 500 m apart, departures over 30 minutes);
//! the airspace is filled outside the timed part.
use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use dastar::fleet::{Airspace, FleetConfig, Flight, RandomIntents, random_intents};
use dastar::prelude::*;

fn city() -> VoxelGrid {
    let config = CityConfig {
        size_m: [2000.0, 2000.0, 200.0],
        ..CityConfig::default()
    };
    Scene::city(&config, 0)
        .and_then(|s| s.voxelize(1.0))
        .expect("the 2 km city builds")
}

fn intents(sky: &Airspace, count: usize, seed: u64) -> Vec<dastar::fleet::Intent> {
    random_intents(
        sky,
        &RandomIntents {
            count,
            seed,
            ..RandomIntents::default()
        },
    )
    .expect("free streets")
}

fn bench(c: &mut Criterion) {
    let grid = city();
    let mut sky = Airspace::new(&grid, FleetConfig::default()).expect("a valid airspace");
    let accepted = sky
        .request_many(&intents(&sky, 10_000, 0))
        .iter()
        .filter(|a| a.is_ok())
        .count();
    // New flights drawn from another seed, as asked (not yet resolved).
    let probes: Vec<Flight> = intents(&sky, 100, 1)
        .iter()
        .map(|i| sky.as_asked(i).expect("a route"))
        .collect();
    let mut group = c.benchmark_group("fleet");
    let mut k = 0;
    group.bench_function(
        format!("conflicts_of_one_vs_{accepted}_accepted_2km_city"),
        |b| {
            b.iter(|| {
                k = (k + 1) % probes.len();
                black_box(sky.conflicts_of(&probes[k]))
            });
        },
    );
    let batch = intents(&sky, 1000, 2);
    group.sample_size(10);
    group.bench_function("request_many_1000_intents_2km_city", |b| {
        b.iter_batched(
            || Airspace::new(&grid, FleetConfig::default()).expect("a valid airspace"),
            |mut empty| black_box(empty.request_many(&batch).len()),
            BatchSize::PerIteration,
        );
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
