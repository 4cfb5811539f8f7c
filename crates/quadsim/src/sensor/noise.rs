//! Range noise keyed by ray index: the same draw whatever thread casts the ray.

/// `SplitMix64`'s increment, the golden ratio in 64 bits (Steele, Lea & Flood, "Fast Splittable
/// Pseudorandom Number Generators", 2014).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// `SplitMix64`'s output function: a bijective mix of all 64 bits.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform sample in `(0, 1]` from 53 bits of `bits`.
fn unit(bits: u64) -> f64 {
    ((bits >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Zero-mean Gaussian range noise for one scan.
///
/// Ray `i` reads positions `2i + 1` and `2i + 2` of the `SplitMix64` stream whose state is keyed by
/// the seed and the scan's time, and turns them into one normal sample (Box–Muller). Random
/// access by index is what makes the scan independent of how its rays are split over threads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RangeNoise {
    std_m: f64,
    key: u64,
}

impl RangeNoise {
    /// Noise of standard deviation `std_m` for the scan at `t_s` of a sensor seeded `seed`.
    pub(crate) fn new(std_m: f64, seed: u64, t_s: f64) -> Self {
        Self {
            std_m,
            key: mix(seed ^ mix(t_s.to_bits().wrapping_add(GAMMA))),
        }
    }

    /// One `N(0, 1)` sample for ray `ray`.
    pub(crate) fn standard_normal(&self, ray: usize) -> f64 {
        let base = self
            .key
            .wrapping_add((ray as u64).wrapping_mul(2).wrapping_mul(GAMMA));
        let u1 = unit(mix(base.wrapping_add(GAMMA)));
        let u2 = unit(mix(base.wrapping_add(GAMMA.wrapping_mul(2))));
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// The measured range of ray `ray` whose true range is `range_m`, within `[0, max_range_m]`.
    pub(crate) fn apply(&self, range_m: f64, ray: usize, max_range_m: f64) -> f64 {
        if self.std_m == 0.0 {
            return range_m;
        }
        (range_m + self.std_m * self.standard_normal(ray)).clamp(0.0, max_range_m)
    }
}
