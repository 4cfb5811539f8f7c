//! Wind and measurement noise: a steady wind, Dryden-style gusts, and seeded position and
//! velocity noise on what the followers and the velocity PID see.
//!
//! # How wind enters the model: a force disturbance
//!
//! MATLAB's guidance model has no drag: still air and a moving air mass are the same to it. We
//! add the wind as a *force* (per unit mass, an acceleration) equal to the wind-dependent part of
//! linear drag: with drag `−c·(v − w)` on a vehicle of ground velocity `v` in wind `w`, the part
//! the drag-free model lacks when the air moves is `+c·w`. So the disturbance is
//! `a_wind(t) = c·w(t)` with `c =` [`WindConfig::drag_per_s`], added to the model's velocity
//! derivative and held over each step like the control (the model's translational equations are
//! linear in it, so the step adds exactly `a·dt` to the velocity and `a·dt²/2` to the position).
//! Without wind the flights are bit-for-bit those of the drag-free model. The default
//! `c = 0.3 /s` makes a 10 m/s wind push with 3 m/s² (a 17° tilt to hold position), about what
//! small quadrotors need.
//!
//! # Gusts: Dryden's first-order form, per axis
//!
//! The gust `w_g(t)` on each ENU axis is an independent stationary Gauss–Markov process, the
//! output of Dryden's longitudinal shaping filter `H(s) = σ·√(2L/(πV)) / (1 + (L/V)·s)` driven by
//! white noise: power spectrum `Φ(Ω) = σ²·(2L/π)/(1 + (L·Ω)²)` over spatial frequency `Ω`,
//! variance `σ²`, autocorrelation `σ²·e^(−V·τ/L)`. It is advanced exactly at the simulation step,
//! `x ← φ·x + σ·√(1 − φ²)·n` with `φ = e^(−V·dt/L)` and `n ~ N(0, 1)`, and starts from its
//! stationary distribution, so its RMS is `σ` at any step size. `σ` is
//! [`WindConfig::gust_rms_mps`] on every axis; `L` is [`WindConfig::gust_length_m`]
//! (horizontal) and [`WindConfig::gust_vertical_length_m`]; `V` is
//! [`WindConfig::gust_speed_mps`], the speed at which the vehicle crosses the frozen turbulence
//! field. We use the first-order (longitudinal) form on all three axes rather than Dryden's
//! second-order lateral and vertical forms, and one `σ` for all axes; both are simplifications.
//! The wind is `w(t) = steady + w_g(t)`, ENU.
//!
//! # Measurement noise
//!
//! [`NoiseConfig`]: independent zero-mean Gaussian noise, white at the simulation step, on the
//! position (followers) and the velocity (followers and PID) that the guidance loop measures.
//! The logged states are the true ones.
//!
//! Everything random comes from `ChaCha8Rng` streams seeded by [`WindConfig::seed`] and
//! [`NoiseConfig::seed`]: the same seed gives the same flight.
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::check::{non_negative, positive};
use crate::{Result, SimError};

/// The strongest wind a [`WindConfig`] may hold, m/s: the steady wind's speed and the gusts' RMS
/// each. It is above the strongest surface gust ever measured (113 m/s, Barrow Island, 1996), so
/// a wind beyond it is a mistake of units or scale, not weather, and is refused.
pub const MAX_WIND_MPS: f64 = 150.0;

/// Steady wind and Dryden-style gusts: the wind `w(t)` (steady plus gusts, ENU) pushes the
/// vehicle with the force per unit mass `c·w(t)`, `c =` [`drag_per_s`](Self::drag_per_s), the
/// wind-dependent part of linear drag; the gusts follow Dryden's first-order form on each axis,
/// with RMS [`gust_rms_mps`](Self::gust_rms_mps) at any step size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindConfig {
    /// Steady wind, ENU (the direction the air moves toward), m/s.
    pub steady_mps: Vector3<f64>,
    /// RMS of the gusts on each axis, m/s (0: no gusts).
    pub gust_rms_mps: f64,
    /// Dryden length scale of the horizontal gusts, m.
    pub gust_length_m: f64,
    /// Dryden length scale of the vertical gusts, m.
    pub gust_vertical_length_m: f64,
    /// Speed through the frozen turbulence field, m/s (sets the gusts' time scale `L/V`).
    pub gust_speed_mps: f64,
    /// Linear drag per unit mass `c`, 1/s: the wind pushes with `c·w`.
    pub drag_per_s: f64,
    /// Seed of the gusts.
    pub seed: u64,
}

impl Default for WindConfig {
    /// No wind. When set:
    /// - `gust_length_m = 36`, `gust_vertical_length_m = 5`: MIL-HDBK-1797's low-altitude
    ///   Dryden scales at 5 m altitude (`L_w = h`, `L_u = L_v = h/(0.177 + 0.000823·h)^1.2`
    ///   with `h` in feet).
    /// - `gust_speed_mps = 5`: the paper's cruise speed. Time scales 7.2 s and 1 s.
    /// - `drag_per_s = 0.3`: see the module docs.
    /// - `seed = 0`.
    fn default() -> Self {
        Self {
            steady_mps: Vector3::zeros(),
            gust_rms_mps: 0.0,
            gust_length_m: 36.0,
            gust_vertical_length_m: 5.0,
            gust_speed_mps: 5.0,
            drag_per_s: 0.3,
            seed: 0,
        }
    }
}

impl WindConfig {
    /// Whether this wind pushes the vehicle at all.
    pub fn is_calm(&self) -> bool {
        self.drag_per_s == 0.0 || (self.steady_mps == Vector3::zeros() && self.gust_rms_mps == 0.0)
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the field: `steady_mps` not finite or faster than
    /// [`MAX_WIND_MPS`]; `gust_rms_mps` negative, not finite or above [`MAX_WIND_MPS`];
    /// `drag_per_s` negative or not finite; a length scale or `gust_speed_mps` not finite and
    /// positive.
    pub fn validate(&self) -> Result<()> {
        if let Some(i) = self.steady_mps.iter().position(|v| !v.is_finite()) {
            return Err(SimError::InvalidInput {
                name: "steady_mps",
                reason: format!("must be finite, got {} on axis {i}", self.steady_mps[i]),
            });
        }
        let speed = self.steady_mps.norm();
        if speed > MAX_WIND_MPS {
            return Err(SimError::InvalidInput {
                name: "steady_mps",
                reason: format!(
                    "must be at most {MAX_WIND_MPS} m/s, stronger than any measured surface wind; \
                     got {speed} m/s (check the units)"
                ),
            });
        }
        non_negative("gust_rms_mps", self.gust_rms_mps)?;
        if self.gust_rms_mps > MAX_WIND_MPS {
            return Err(SimError::InvalidInput {
                name: "gust_rms_mps",
                reason: format!(
                    "must be at most {MAX_WIND_MPS} m/s, stronger than any measured surface wind; \
                     got {} m/s (check the units)",
                    self.gust_rms_mps
                ),
            });
        }
        non_negative("drag_per_s", self.drag_per_s)?;
        positive("gust_length_m", self.gust_length_m)?;
        positive("gust_vertical_length_m", self.gust_vertical_length_m)?;
        positive("gust_speed_mps", self.gust_speed_mps)
    }
}

/// Seeded measurement noise on the guidance loop's position and velocity: independent zero-mean
/// Gaussian noise, white at the simulation step, on the position (seen by the followers) and the
/// velocity (seen by the followers and the velocity PID) that the loop measures; the logged
/// states are the true ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseConfig {
    /// Standard deviation of the position noise on each axis, m (0: none).
    pub position_sigma_m: f64,
    /// Standard deviation of the velocity noise on each axis, m/s (0: none).
    pub velocity_sigma_mps: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for NoiseConfig {
    /// No noise, seed 0.
    fn default() -> Self {
        Self {
            position_sigma_m: 0.0,
            velocity_sigma_mps: 0.0,
            seed: 0,
        }
    }
}

impl NoiseConfig {
    /// Whether there is no noise.
    pub fn is_silent(&self) -> bool {
        self.position_sigma_m == 0.0 && self.velocity_sigma_mps == 0.0
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming a standard deviation that is negative or not finite.
    pub fn validate(&self) -> Result<()> {
        non_negative("position_sigma_m", self.position_sigma_m)?;
        non_negative("velocity_sigma_mps", self.velocity_sigma_mps)
    }
}

/// Standard normal samples from a seeded stream (Box–Muller, both outputs used).
#[derive(Debug, Clone)]
pub(crate) struct Gaussian {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Gaussian {
    pub(crate) fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            spare: None,
        }
    }

    /// A uniform sample in `(0, 1]` (53 random bits).
    fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// One `N(0, 1)` sample.
    pub(crate) fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let radius = (-2.0 * self.uniform().ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * self.uniform()).sin_cos();
        self.spare = Some(radius * s);
        radius * c
    }

    /// Three independent `N(0, 1)` samples.
    pub(crate) fn vector(&mut self) -> Vector3<f64> {
        Vector3::new(self.sample(), self.sample(), self.sample())
    }
}

/// The wind of a flight, advanced one simulation step at a time.
#[derive(Debug, Clone)]
pub struct Wind {
    config: WindConfig,
    /// The current gust, ENU, m/s.
    gust: Vector3<f64>,
    /// Per axis: `φ = e^(−V·dt/L)` and the innovation scale `σ·√(1 − φ²)`.
    decay: Vector3<f64>,
    innovation: Vector3<f64>,
    noise: Gaussian,
}

impl Wind {
    /// The wind of `config` for a simulation step of `dt_s` seconds, its gusts drawn from their
    /// stationary distribution at `t = 0`.
    ///
    /// # Errors
    /// As [`WindConfig::validate`]; [`SimError::InvalidInput`] for a `dt_s` that is not finite
    /// and positive.
    pub fn new(config: WindConfig, dt_s: f64) -> Result<Self> {
        config.validate()?;
        positive("dt_s", dt_s)?;
        let sigma = config.gust_rms_mps;
        let length = Vector3::new(
            config.gust_length_m,
            config.gust_length_m,
            config.gust_vertical_length_m,
        );
        let decay = length.map(|l| (-config.gust_speed_mps * dt_s / l).exp());
        let innovation = decay.map(|phi| sigma * (1.0 - phi * phi).max(0.0).sqrt());
        let mut noise = Gaussian::new(config.seed);
        let gust = if sigma > 0.0 {
            noise.vector() * sigma
        } else {
            Vector3::zeros()
        };
        Ok(Self {
            config,
            gust,
            decay,
            innovation,
            noise,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &WindConfig {
        &self.config
    }

    /// The wind now (steady plus gust), ENU, m/s.
    pub fn velocity_mps(&self) -> Vector3<f64> {
        self.config.steady_mps + self.gust
    }

    /// The push of the wind now, `c·w`, ENU, m/s².
    pub fn acceleration_mps2(&self) -> Vector3<f64> {
        self.velocity_mps() * self.config.drag_per_s
    }

    /// Advances the gusts by one step.
    pub fn advance(&mut self) {
        if self.config.gust_rms_mps > 0.0 {
            let n = self.noise.vector();
            self.gust = self.gust.component_mul(&self.decay) + n.component_mul(&self.innovation);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_has_unit_moments() {
        let mut g = Gaussian::new(7);
        let n = 200_000;
        let samples: Vec<f64> = (0..n).map(|_| g.sample()).collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let fourth = samples.iter().map(|x| x.powi(4)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "variance {var}");
        assert!((fourth - 3.0).abs() < 0.05, "fourth moment {fourth}"); // Gaussian: 3
    }

    /// The gust process has the RMS and the autocorrelation `e^(−V·τ/L)` Dryden's first-order
    /// form prescribes, at a coarse and a fine step.
    #[test]
    fn gusts_have_the_dryden_rms_and_correlation_time() {
        for dt in [0.01, 0.001] {
            let config = WindConfig {
                gust_rms_mps: 1.5,
                gust_length_m: 10.0,
                gust_vertical_length_m: 2.0,
                gust_speed_mps: 5.0,
                seed: 3,
                ..WindConfig::default()
            };
            let mut wind = Wind::new(config, dt).unwrap();
            // 4000 s: ~2000 correlation times of the horizontal gusts.
            let steps = (4000.0 / dt) as usize;
            let lag = (0.5 / dt) as usize; // τ = 0.5 s
            let mut history = vec![Vector3::zeros(); lag];
            let (mut sq, mut cross) = (Vector3::zeros(), Vector3::zeros());
            for i in 0..steps {
                let w = wind.velocity_mps();
                sq += w.component_mul(&w);
                cross += w.component_mul(&history[i % lag]);
                history[i % lag] = w;
                wind.advance();
            }
            let rms = (sq / steps as f64).map(f64::sqrt);
            let correlation = cross.component_div(&sq);
            for axis in 0..3 {
                assert!(
                    (rms[axis] - 1.5).abs() < 0.08,
                    "dt {dt} axis {axis}: rms {rms}"
                );
            }
            // e^(−5·0.5/10) = 0.779 horizontally, e^(−5·0.5/2) = 0.287 vertically.
            for (axis, want) in [(0, 0.779), (1, 0.779), (2, 0.287)] {
                assert!(
                    (correlation[axis] - want).abs() < 0.03,
                    "dt {dt} axis {axis}: correlation {} vs {want}",
                    correlation[axis]
                );
            }
        }
    }

    #[test]
    fn steady_wind_pushes_with_drag_times_wind() {
        let config = WindConfig {
            steady_mps: Vector3::new(3.0, -1.0, 0.0),
            ..WindConfig::default()
        };
        let wind = Wind::new(config, 0.001).unwrap();
        assert_eq!(wind.velocity_mps(), Vector3::new(3.0, -1.0, 0.0));
        assert!((wind.acceleration_mps2() - Vector3::new(0.9, -0.3, 0.0)).norm() < 1e-12);
        assert!(!config.is_calm());
        assert!(WindConfig::default().is_calm());
    }

    #[test]
    fn same_seed_same_gusts_other_seed_other_gusts() {
        let config = WindConfig {
            gust_rms_mps: 1.0,
            seed: 11,
            ..WindConfig::default()
        };
        let run = |config: WindConfig| {
            let mut wind = Wind::new(config, 0.001).unwrap();
            (0..1000)
                .map(|_| {
                    wind.advance();
                    wind.velocity_mps()
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(config), run(config));
        assert_ne!(run(config), run(WindConfig { seed: 12, ..config }));
    }

    #[test]
    fn rejects_bad_settings() {
        let bad = [
            (
                WindConfig {
                    steady_mps: Vector3::new(f64::NAN, 0.0, 0.0),
                    ..WindConfig::default()
                },
                "steady_mps",
            ),
            (
                WindConfig {
                    steady_mps: Vector3::new(120.0, 90.1, 0.0),
                    ..WindConfig::default()
                },
                "steady_mps",
            ),
            (
                WindConfig {
                    gust_rms_mps: -1.0,
                    ..WindConfig::default()
                },
                "gust_rms_mps",
            ),
            (
                WindConfig {
                    gust_rms_mps: 150.5,
                    ..WindConfig::default()
                },
                "gust_rms_mps",
            ),
            (
                WindConfig {
                    gust_length_m: 0.0,
                    ..WindConfig::default()
                },
                "gust_length_m",
            ),
            (
                WindConfig {
                    drag_per_s: f64::INFINITY,
                    ..WindConfig::default()
                },
                "drag_per_s",
            ),
        ];
        let strongest = WindConfig {
            steady_mps: Vector3::new(90.0, 120.0, 0.0),
            gust_rms_mps: MAX_WIND_MPS,
            ..WindConfig::default()
        };
        assert!(strongest.validate().is_ok(), "150 m/s is allowed");
        for (config, field) in bad {
            match config.validate() {
                Err(SimError::InvalidInput { name, .. }) => assert_eq!(name, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        let noise = NoiseConfig {
            velocity_sigma_mps: -0.1,
            ..NoiseConfig::default()
        };
        assert!(matches!(
            noise.validate(),
            Err(SimError::InvalidInput {
                name: "velocity_sigma_mps",
                ..
            })
        ));
    }
}
