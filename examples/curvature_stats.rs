//! Largest curvature of the smoothed curve and the speed profile's duration, with and without
//! the clearance-derived curvature bound (`PipelineConfig::bound_curvature`), on the ten
//! Table-4 maps and on fifty random 60×50×20 m maps with 5–15 buildings.
//!
//! Run with `cargo run --release --example curvature_stats`.

use dastar::nurbs::ArcLengthPath;
use dastar::pipeline::{Pipeline, PipelineConfig, PipelineResult};
use dastar::prelude::*;

/// Largest `|a| / a_max` over 40 points per grid interval, on the curve itself.
fn dense_acceleration_ratio(r: &PipelineResult, a_max: f64) -> f64 {
    let t = &r.trajectory;
    let mut worst = 0.0_f64;
    for k in 0..t.len() - 1 {
        let ds = t.s_m[k + 1] - t.s_m[k];
        let (b0, b1) = (
            t.velocity[k].norm_squared(),
            t.velocity[k + 1].norm_squared(),
        );
        for j in 1..40 {
            let sigma = ds * f64::from(j) / 40.0;
            let b = (b0 + (b1 - b0) * sigma / ds).max(0.0);
            let (_, tangent, normal) = r.curve.frame_at(t.s_m[k] + sigma);
            let a = normal * b + tangent * ((b1 - b0) / (2.0 * ds));
            worst = worst.max(a.norm() / a_max);
        }
    }
    worst
}

struct Row {
    kappa: f64,
    duration: f64,
    length: f64,
    refinements: usize,
    alpha: f64,
    a_ratio: f64,
}

fn run(scene: &Scene, start: Point3<f64>, goal: Point3<f64>, bound: bool) -> Result<Row, String> {
    let config = PipelineConfig {
        bound_curvature: bound,
        ..PipelineConfig::default()
    };
    let mut pipeline = Pipeline::from_scene(scene, config).map_err(|e| e.to_string())?;
    let r = pipeline.run(start, goal).map_err(|e| e.to_string())?;
    Ok(Row {
        kappa: r.curve.max_curvature().0,
        duration: r.trajectory.duration_s(),
        length: r.curve.arc_length(),
        refinements: r.refinements,
        alpha: r.alpha_used,
        a_ratio: dense_acceleration_ratio(&r, config.speed.a_max_mps2),
    })
}

fn summary(name: &str, scenes: &[(Scene, Point3<f64>, Point3<f64>)]) {
    println!("\n## {name} ({} maps)\n", scenes.len());
    println!(
        "| bound | failed | max κ (1/m): median | max | mean length (m) | mean duration (s) | mean refinements | mean α | worst dense |a|/a_max |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for bound in [false, true] {
        let mut rows = Vec::new();
        let mut failed = Vec::new();
        for (i, (scene, start, goal)) in scenes.iter().enumerate() {
            match run(scene, *start, *goal, bound) {
                Ok(r) => rows.push(r),
                Err(e) => failed.push(format!("map {i}: {e}")),
            }
        }
        let mut kappas: Vec<f64> = rows.iter().map(|r| r.kappa).collect();
        kappas.sort_by(f64::total_cmp);
        let n = rows.len().max(1) as f64;
        let mean = |f: fn(&Row) -> f64| rows.iter().map(f).sum::<f64>() / n;
        println!(
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.4} |",
            if bound { "clearance" } else { "none (Eq. 8)" },
            failed.len(),
            kappas.get(kappas.len() / 2).copied().unwrap_or(f64::NAN),
            kappas.last().copied().unwrap_or(f64::NAN),
            mean(|r| r.length),
            mean(|r| r.duration),
            mean(|r| r.refinements as f64),
            mean(|r| r.alpha),
            rows.iter().map(|r| r.a_ratio).fold(0.0, f64::max),
        );
        for f in failed {
            println!("  failed: {f}");
        }
    }
}

fn main() -> Result<(), dastar::Error> {
    let ends = UrbanSceneConfig::default();
    let table4: Vec<_> = (0..10)
        .map(|seed| Ok((dastar::grid::paper_scene(10, seed)?, ends.start, ends.goal)))
        .collect::<Result<_, dastar::Error>>()?;
    summary("Table-4 maps (10 buildings, seeds 0-9)", &table4);
    let random: Vec<_> = (0..50_u64)
        .map(|seed| {
            let config = UrbanSceneConfig {
                obstacles: 5 + (seed % 11) as usize,
                start: Point3::new(2.5, 2.5, 2.5),
                goal: Point3::new(57.5, 47.5, 2.5),
                ..UrbanSceneConfig::default()
            };
            Ok((
                Scene::random_urban(&config, 1000 + seed)?,
                config.start,
                config.goal,
            ))
        })
        .collect::<Result<_, dastar::Error>>()?;
    summary(
        "random 60x50x20 maps, 5-15 buildings, seeds 1000-1049",
        &random,
    );
    Ok(())
}
