//! Sensor noise: Gaussian measurement noise and constant bias on the state.
//!
//! Each channel (position, velocity, attitude, body rate) gets, per axis and
//! per call to [`Sensors::measure`],
//!
//! ```text
//! measured = true + bias + σ n,   n ~ N(0, 1) independent
//! ```
//!
//! The noise is white per *sample*: σ is the standard deviation of one
//! measurement, whatever the rate at which `measure` is called.
//!
//! Randomness: stream [`RNG_STREAM`] of `ChaCha8Rng::seed_from_u64(seed)`,
//! another stream than the wind's ([`crate::wind::RNG_STREAM`]), so one seed
//! may serve both and switching noise on or off leaves the wind unchanged.
//! Every call draws twelve normal variates whatever the configuration, so a
//! channel's series does not depend on the σ of the others.

use core::f64::consts::{PI, TAU};

use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

use crate::{Euler, State};

/// The ChaCha stream number of the sensor noise.
pub const RNG_STREAM: u64 = 2;

/// Why a sensor configuration was rejected. Names the field, the value and
/// the rule.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SensorError {
    /// A value that must be finite is not.
    #[error("sensor `{field}` must be finite, got {value}")]
    NotFinite {
        /// Field name, e.g. `velocity.bias.y`.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A standard deviation is negative.
    #[error("sensor `{field}` must be non-negative, got {value}")]
    Negative {
        /// Field name, e.g. `attitude.sigma.z`.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
}

/// Noise of one three-axis channel, in that channel's unit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Noise {
    /// Per-axis standard deviation, ≥ 0 (0: no noise on that axis).
    pub sigma: Vector3<f64>,
    /// Per-axis constant bias, added to every measurement (zero: none).
    pub bias: Vector3<f64>,
}

impl Noise {
    /// No noise, no bias.
    pub const NONE: Self = Self {
        sigma: Vector3::new(0.0, 0.0, 0.0),
        bias: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Zero-mean noise with the same standard deviation on every axis.
    pub fn isotropic(sigma: f64) -> Self {
        Self {
            sigma: Vector3::repeat(sigma),
            bias: Vector3::zeros(),
        }
    }

    fn validate(&self, names: &[&'static str; 6]) -> Result<(), SensorError> {
        for i in 0..3 {
            let (field, value) = (names[i], self.sigma[i]);
            if !value.is_finite() {
                return Err(SensorError::NotFinite { field, value });
            }
            if value < 0.0 {
                return Err(SensorError::Negative { field, value });
            }
            let (field, value) = (names[i + 3], self.bias[i]);
            if !value.is_finite() {
                return Err(SensorError::NotFinite { field, value });
            }
        }
        Ok(())
    }
}

/// Noise of every channel. Default: none (perfect sensors).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorConfig {
    /// Position, world frame, m. GNSS or motion capture: about 0.001 (mocap)
    /// to 1 (GNSS).
    pub position: Noise,
    /// Velocity, world frame, m/s. Typically 0.01 to 0.1.
    pub velocity: Noise,
    /// Euler angles `[roll, pitch, yaw]` (Z-Y-X), rad. Typically 0.002 to
    /// 0.02 for roll and pitch, more for yaw.
    pub attitude: Noise,
    /// Body rates `[p, q, r]`, body frame, rad/s. MEMS gyros: about 0.001 to
    /// 0.01 per sample.
    pub body_rate: Noise,
}

impl SensorConfig {
    /// Perfect sensors: no noise, no bias.
    pub const PERFECT: Self = Self {
        position: Noise::NONE,
        velocity: Noise::NONE,
        attitude: Noise::NONE,
        body_rate: Noise::NONE,
    };

    /// Checks that every value is finite and every σ ≥ 0. Errors name the
    /// field as `<channel>.<sigma|bias>.<axis>`.
    pub fn validate(&self) -> Result<(), SensorError> {
        self.position.validate(&names::POSITION)?;
        self.velocity.validate(&names::VELOCITY)?;
        self.attitude.validate(&names::ATTITUDE)?;
        self.body_rate.validate(&names::BODY_RATE)
    }
}

mod names {
    macro_rules! channel {
        ($name:ident, $c:literal) => {
            pub(super) const $name: [&str; 6] = [
                concat!($c, ".sigma.x"),
                concat!($c, ".sigma.y"),
                concat!($c, ".sigma.z"),
                concat!($c, ".bias.x"),
                concat!($c, ".bias.y"),
                concat!($c, ".bias.z"),
            ];
        };
    }
    channel!(POSITION, "position");
    channel!(VELOCITY, "velocity");
    channel!(ATTITUDE, "attitude");
    channel!(BODY_RATE, "body_rate");
}

/// What the sensors report: the state as measured.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measured {
    /// Position, world frame, m.
    pub position: Vector3<f64>,
    /// Velocity, world frame, m/s.
    pub velocity: Vector3<f64>,
    /// Z-Y-X Euler angles `[roll φ, pitch θ, yaw ψ]`, rad. Roll and yaw are
    /// wrapped to (-π, π]; pitch is not clamped (near ±π/2 noise may carry it
    /// slightly beyond).
    pub attitude: Vector3<f64>,
    /// Body rates `[p, q, r]`, body frame, rad/s.
    pub body_rate: Vector3<f64>,
}

/// The sensor model: a validated [`SensorConfig`] and its random stream. No
/// heap; [`Sensors::measure`] cannot fail.
#[derive(Clone, Debug)]
pub struct Sensors {
    config: SensorConfig,
    rng: ChaCha8Rng,
    /// Every σ is zero: no draws are needed (the stream is this model's
    /// own, so skipping them changes no other series).
    noiseless: bool,
}

impl Sensors {
    /// Validates `config` and seeds the noise with `seed` (the same seed gives
    /// a bit-identical series).
    pub fn new(config: &SensorConfig, seed: u64) -> Result<Self, SensorError> {
        config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(RNG_STREAM);
        let noiseless = [
            config.position,
            config.velocity,
            config.attitude,
            config.body_rate,
        ]
        .iter()
        .all(|n| n.sigma == Vector3::zeros());
        Ok(Self {
            config: *config,
            rng,
            noiseless,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Measures `state`. With every σ and bias zero this returns the true
    /// values exactly (attitude from [`State::euler`], yaw −π reported as π).
    pub fn measure(&mut self, state: &State) -> Measured {
        self.measure_with_euler(state, &state.euler())
    }

    /// [`Sensors::measure`] with the state's Euler angles already computed
    /// (`euler` must be `state.euler()`), so that a caller that needs them
    /// too extracts them from the quaternion once.
    #[inline]
    pub fn measure_with_euler(&mut self, state: &State, e: &Euler) -> Measured {
        // NOTE: the configuration is borrowed beside the generator, not
        // copied out of `self` (its 192 bytes were a memcpy every tick).
        let c = &self.config;
        let mut noisy = Noisy {
            rng: &mut self.rng,
            noiseless: self.noiseless,
        };
        let attitude = noisy.corrupt(&Vector3::new(e.roll, e.pitch, e.yaw), &c.attitude);
        Measured {
            position: noisy.corrupt(&state.position, &c.position),
            velocity: noisy.corrupt(&state.velocity, &c.velocity),
            attitude: Vector3::new(wrap_pi(attitude.x), attitude.y, wrap_pi(attitude.z)),
            body_rate: noisy.corrupt(&state.body_rate, &c.body_rate),
        }
    }
}

/// The generator of a [`Sensors`], drawing in the order of the readings.
struct Noisy<'a> {
    rng: &'a mut ChaCha8Rng,
    noiseless: bool,
}

impl Noisy<'_> {
    #[inline]
    fn corrupt(&mut self, value: &Vector3<f64>, noise: &Noise) -> Vector3<f64> {
        if self.noiseless {
            return value + noise.bias;
        }
        let mut out = *value;
        for i in 0..3 {
            let n: f64 = StandardNormal.sample(self.rng);
            out[i] += noise.bias[i] + noise.sigma[i] * n;
        }
        out
    }
}

/// Wraps an angle, rad, to (-π, π]; angles already there are returned as they
/// are.
fn wrap_pi(angle: f64) -> f64 {
    if angle > -PI && angle <= PI {
        return angle;
    }
    let wrapped = angle - TAU * libm::floor((angle + PI) / TAU);
    // `wrapped` is in [-π, π) up to rounding; move the lower end up.
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const N: usize = 100_000;

    fn state() -> State {
        let mut s = State::at_rest(Vector3::new(1.0, -2.0, 3.0)).with_euler(0.1, -0.2, 0.3);
        s.velocity = Vector3::new(0.5, -0.25, 0.125);
        s.body_rate = Vector3::new(-0.3, 0.2, 0.1);
        s
    }

    fn config() -> SensorConfig {
        SensorConfig {
            position: Noise {
                sigma: Vector3::new(0.01, 0.02, 0.03),
                bias: Vector3::zeros(),
            },
            velocity: Noise::isotropic(0.05),
            attitude: Noise {
                sigma: Vector3::new(0.002, 0.003, 0.01),
                bias: Vector3::zeros(),
            },
            body_rate: Noise::isotropic(0.004),
        }
    }

    /// Per channel and axis: (mean, standard deviation) of `measured - true`.
    fn error_statistics(cfg: &SensorConfig, seed: u64) -> [[(f64, f64); 3]; 4] {
        let s = state();
        let mut sensors = Sensors::new(cfg, seed).unwrap();
        let truth = sensors_truth(&s);
        let mut sum = [[0.0; 3]; 4];
        let mut sum_sq = [[0.0; 3]; 4];
        for _ in 0..N {
            let m = sensors.measure(&s);
            let channels = [m.position, m.velocity, m.attitude, m.body_rate];
            for (c, v) in channels.iter().enumerate() {
                for a in 0..3 {
                    let d = v[a] - truth[c][a];
                    sum[c][a] += d;
                    sum_sq[c][a] += d * d;
                }
            }
        }
        let mut out = [[(0.0, 0.0); 3]; 4];
        let n = N as f64;
        for c in 0..4 {
            for a in 0..3 {
                let mean = sum[c][a] / n;
                let var = (sum_sq[c][a] - n * mean * mean) / (n - 1.0);
                out[c][a] = (mean, var.sqrt());
            }
        }
        out
    }

    fn sensors_truth(s: &State) -> [Vector3<f64>; 4] {
        let e = s.euler();
        [
            s.position,
            s.velocity,
            Vector3::new(e.roll, e.pitch, e.yaw),
            s.body_rate,
        ]
    }

    fn channels(cfg: &SensorConfig) -> [Noise; 4] {
        [cfg.position, cfg.velocity, cfg.attitude, cfg.body_rate]
    }

    #[test]
    fn noise_has_configured_sigma_per_channel() {
        let cfg = config();
        let stats = error_statistics(&cfg, 11);
        for (c, noise) in channels(&cfg).iter().enumerate() {
            for (a, &(mean, sd)) in stats[c].iter().enumerate() {
                let ratio = sd / noise.sigma[a];
                std::println!(
                    "channel {c} axis {a}: σ̂/σ = {ratio:.4}, mean/σ = {:.4}",
                    mean / noise.sigma[a]
                );
                assert!((ratio - 1.0).abs() < 0.05, "channel {c} axis {a}: {ratio}");
                // Zero-mean: within 5 standard errors.
                assert!(mean.abs() < 5.0 * noise.sigma[a] / (N as f64).sqrt());
            }
        }
    }

    #[test]
    fn bias_shifts_the_mean_by_the_bias() {
        let mut cfg = config();
        cfg.position.bias = Vector3::new(0.5, -0.1, 0.02);
        cfg.velocity.bias = Vector3::new(-0.2, 0.0, 0.3);
        cfg.attitude.bias = Vector3::new(0.01, -0.02, 0.05);
        cfg.body_rate.bias = Vector3::new(0.003, 0.002, -0.001);
        let stats = error_statistics(&cfg, 12);
        for (c, noise) in channels(&cfg).iter().enumerate() {
            for (a, &(mean, _)) in stats[c].iter().enumerate() {
                let tolerance = 5.0 * noise.sigma[a] / (N as f64).sqrt();
                assert!(
                    (mean - noise.bias[a]).abs() < tolerance,
                    "channel {c} axis {a}: mean {mean}, bias {}",
                    noise.bias[a]
                );
            }
        }
    }

    #[test]
    fn same_seed_gives_bit_identical_measurements() {
        let cfg = config();
        let s = state();
        let mut a = Sensors::new(&cfg, 3).unwrap();
        let mut b = Sensors::new(&cfg, 3).unwrap();
        let mut c = Sensors::new(&cfg, 4).unwrap();
        let bits = |m: &Measured| {
            let mut out = [0u64; 12];
            for (i, v) in [m.position, m.velocity, m.attitude, m.body_rate]
                .iter()
                .enumerate()
            {
                for a in 0..3 {
                    out[3 * i + a] = v[a].to_bits();
                }
            }
            out
        };
        let mut differs = false;
        for _ in 0..1000 {
            let (ma, mb, mc) = (a.measure(&s), b.measure(&s), c.measure(&s));
            assert_eq!(bits(&ma), bits(&mb));
            differs |= ma != mc;
        }
        assert!(differs);
    }

    #[test]
    fn noise_stream_differs_from_wind_stream_for_the_same_seed() {
        use rand_core::Rng;
        assert_ne!(RNG_STREAM, crate::wind::RNG_STREAM);
        let stream = |s| {
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            rng.set_stream(s);
            [rng.next_u64(), rng.next_u64(), rng.next_u64()]
        };
        let (noise, wind) = (stream(RNG_STREAM), stream(crate::wind::RNG_STREAM));
        assert!(noise.iter().zip(&wind).all(|(a, b)| a != b));
    }

    #[test]
    fn zero_sigma_without_bias_gives_the_true_state() {
        let s = state();
        let mut sensors = Sensors::new(&SensorConfig::PERFECT, 1).unwrap();
        let truth = sensors_truth(&s);
        for _ in 0..10 {
            let m = sensors.measure(&s);
            assert_eq!([m.position, m.velocity, m.attitude, m.body_rate], truth);
        }
    }

    #[test]
    fn one_channel_noise_does_not_change_the_others() {
        let s = state();
        let mut noisy_position = SensorConfig::PERFECT;
        noisy_position.position = Noise::isotropic(1.0);
        let mut sensors = Sensors::new(&noisy_position, 1).unwrap();
        let m = sensors.measure(&s);
        assert_ne!(m.position, s.position);
        assert_eq!(m.velocity, s.velocity);
        assert_eq!(m.body_rate, s.body_rate);
    }

    #[test]
    fn measured_roll_and_yaw_are_wrapped() {
        let s = State::on_ground().with_euler(3.1, 0.0, -3.1);
        let mut cfg = SensorConfig::PERFECT;
        cfg.attitude.bias = Vector3::new(0.1, 0.0, -0.1);
        let mut sensors = Sensors::new(&cfg, 0).unwrap();
        let m = sensors.measure(&s);
        assert!((m.attitude.x - (3.2 - TAU)).abs() < 1e-9);
        assert!((m.attitude.z - (-3.2 + TAU)).abs() < 1e-9);
        assert_eq!(wrap_pi(-PI), PI);
        assert_eq!(wrap_pi(PI), PI);
        assert_eq!(wrap_pi(0.5), 0.5);
        assert!((wrap_pi(0.5 + 4.0 * TAU) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn config_errors_name_the_field() {
        let mut cfg = config();
        cfg.attitude.sigma.z = -0.1;
        let e = Sensors::new(&cfg, 0).unwrap_err();
        assert_eq!(
            e,
            SensorError::Negative {
                field: "attitude.sigma.z",
                value: -0.1
            }
        );
        assert_eq!(
            std::format!("{e}"),
            "sensor `attitude.sigma.z` must be non-negative, got -0.1"
        );
        let mut cfg = config();
        cfg.velocity.bias.y = f64::INFINITY;
        assert!(matches!(
            cfg.validate(),
            Err(SensorError::NotFinite {
                field: "velocity.bias.y",
                ..
            })
        ));
        let mut cfg = config();
        cfg.body_rate.sigma.x = f64::NAN;
        assert!(matches!(
            cfg.validate(),
            Err(SensorError::NotFinite {
                field: "body_rate.sigma.x",
                ..
            })
        ));
    }
}
