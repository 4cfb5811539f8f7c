//! Casting a fan of rays in parallel, with a result that does not depend on the thread count.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::noise::RangeNoise;
use super::{RayWorld, Scan, SensorPose};
use crate::{Result, SimError};

/// Rays per rayon task (rounded to whole fans): large enough that scheduling costs little next
/// to the casting, small enough that the slow rays of a scan (long ones over open ground) spread
/// over the threads.
const RAYS_PER_TASK: usize = 512;

/// What a sensor fixes for every scan.
pub(crate) struct Fan<'a> {
    /// Unit ray directions in the sensor frame (FLU), in the sensor's ray order.
    pub directions: &'a [Vector3<f64>],
    /// The rays that share a horizontal direction in the sensor frame are `g`, `g + stride`,
    /// `g + 2·stride`, … for `g < stride` (a lidar's azimuth samples, a camera's columns);
    /// `directions.len()` is a multiple of it.
    pub stride: usize,
    /// The range limit, metres.
    pub range_m: f64,
    /// Standard deviation of the range noise, metres.
    pub noise_std_m: f64,
    /// The noise seed.
    pub seed: u64,
}

/// Casts every ray of `fan` from `pose` into `world` as it is at `t_s`, one vertical fan (the
/// rays of one `g`, see [`Fan::stride`]) per [`RayWorld::first_hits`] call.
pub(crate) fn cast<W: RayWorld + ?Sized>(
    fan: &Fan<'_>,
    world: &W,
    pose: &SensorPose,
    t_s: f64,
) -> Result<Scan> {
    pose.validate()?;
    if !t_s.is_finite() {
        return Err(SimError::InvalidInput {
            name: "scan time t_s",
            reason: format!("must be finite, got {t_s}"),
        });
    }
    let rotation = pose.world_from_sensor();
    let origin = pose.position;
    let noise = RangeNoise::new(fan.noise_std_m, fan.seed, t_s);
    let n = fan.directions.len();
    let stride = fan.stride;
    debug_assert!(stride > 0 && n.is_multiple_of(stride), "whole fans");
    let members = n / stride;
    let fans_per_task = (RAYS_PER_TASK / members).max(1);
    // Fan-major: fan g's rays at g·members + m. NaN marks "no return" until the flags are taken
    // from it below.
    let mut by_fan = vec![0.0; n];
    by_fan
        .par_chunks_mut(fans_per_task * members)
        .enumerate()
        .for_each(|(task, chunk)| {
            let mut directions = Vec::with_capacity(members);
            let mut hits = vec![None; members];
            for (f, ranges) in chunk.chunks_mut(members).enumerate() {
                let g = task * fans_per_task + f;
                directions.clear();
                directions.extend((0..members).map(|m| rotation * fan.directions[g + m * stride]));
                world.first_hits(&origin, &directions, fan.range_m, t_s, &mut hits);
                for (m, (range, hit)) in ranges.iter_mut().zip(&hits).enumerate() {
                    let ray = g + m * stride;
                    *range = hit.map_or(f64::NAN, |d| {
                        noise.apply(d.max(0.0).min(fan.range_m), ray, fan.range_m)
                    });
                }
            }
        });
    let mut ranges_m = vec![0.0; n];
    for (g, ranges) in by_fan.chunks(members).enumerate() {
        for (m, &range) in ranges.iter().enumerate() {
            ranges_m[g + m * stride] = range;
        }
    }
    let mut hit = Vec::with_capacity(n);
    let mut points = Vec::new();
    for (ray, range) in ranges_m.iter_mut().enumerate() {
        let returned = !range.is_nan();
        hit.push(returned);
        if returned {
            points.push(origin + rotation * fan.directions[ray] * *range);
        } else {
            *range = fan.range_m;
        }
    }
    Ok(Scan {
        origin,
        t_s,
        points,
        ranges_m,
        hit,
    })
}
