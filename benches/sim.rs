//! Simulation speed: a 250 s flight at a 1 kHz step should take under 0.25 s, at least 1000×
//! faster than real time. The references are built outside the timed part.
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dastar_quadsim::{Reference, SimConfig, TimedReference, simulate};
use nalgebra::{Point3, Vector3};

/// 400 waypoints 3 m apart in a zigzag: longer than 250 s of flight, so every run times out at
/// exactly 250 s (250 000 steps).
fn zigzag() -> Reference {
    Reference::Waypoints(
        (0..400)
            .map(|i| Point3::new(f64::from(i) * 3.0, if i % 2 == 0 { 0.0 } else { 3.0 }, 5.0))
            .collect(),
    )
}

/// 250 s at 5 m/s around a 15 m circle (about 13 laps), 5001 samples.
fn circle() -> Reference {
    let (radius, speed, duration) = (15.0_f64, 5.0_f64, 250.0_f64);
    let n = 5000;
    let t_s: Vec<f64> = (0..=n)
        .map(|i| duration * f64::from(i) / f64::from(n))
        .collect();
    let phase = |t: f64| speed * t / radius;
    let position = t_s
        .iter()
        .map(|&t| {
            Point3::new(
                radius * phase(t).sin(),
                radius * (1.0 - phase(t).cos()),
                5.0,
            )
        })
        .collect();
    let velocity = t_s
        .iter()
        .map(|&t| Vector3::new(speed * phase(t).cos(), speed * phase(t).sin(), 0.0))
        .collect();
    Reference::Timed(TimedReference {
        t_s,
        position,
        velocity,
    })
}

fn bench_simulate(c: &mut Criterion) {
    let mut group = c.benchmark_group("simulate_250s_1kHz");
    group.sample_size(20);
    for (name, reference) in [
        ("triplet_zigzag_400wp", zigzag()),
        ("trajectory_circle_5001", circle()),
    ] {
        for log_every in [1_usize, 10] {
            let config = SimConfig {
                max_time_s: 250.0,
                log_every,
                ..SimConfig::default()
            };
            group.bench_function(format!("{name}/log_every_{log_every}"), |b| {
                b.iter(|| simulate(black_box(&reference), black_box(&config)).map(|f| f.steps));
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_simulate);
criterion_main!(benches);
