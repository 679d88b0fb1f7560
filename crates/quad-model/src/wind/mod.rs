//! Wind: constant wind, discrete 1 - cos gusts and Dryden turbulence.
//!
//! Everything is a velocity of the air in the world frame (z up), m/s, and
//! the three parts add. [`Wind::sample`] is called once per plant step,
//! with the time and the vehicle's position (RotorPy's wind models take the
//! same two), and its value is held over the step
//! ([`crate::Environment::wind`]).
//!
//! Randomness: the turbulence draws from stream [`RNG_STREAM`] of
//! `ChaCha8Rng::seed_from_u64(seed)`; the sensor noise uses another stream
//! ([`crate::sensors::RNG_STREAM`]) of the same generator, so one seed may
//! serve both and switching either on or off leaves the other's series
//! unchanged.

mod dryden;
mod gust;

pub use dryden::{Dryden, DrydenConfig, MIN_HOVER_AIRSPEED};
pub use gust::{Gust, Gusts, MAX_GUSTS};

use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

/// The ChaCha stream number of the turbulence generator.
pub const RNG_STREAM: u64 = 1;

/// Why a wind configuration was rejected. Names the field, the value and the
/// rule.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WindError {
    /// A value that must be finite is not.
    #[error("wind `{field}` must be finite, got {value}")]
    NotFinite {
        /// Field name, e.g. `mean.x` or `turbulence.sigma.z`.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value is outside its range.
    #[error("wind `{field}` must be {rule}, got {value}")]
    OutOfRange {
        /// Field name, e.g. `turbulence.length_scale.x`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What is allowed, e.g. "positive".
        rule: &'static str,
    },
    /// A gust has an invalid field.
    #[error("wind `gusts[{index}].{field}` must be {rule}, got {value}")]
    InvalidGust {
        /// Place of the gust in its list, from 0.
        index: usize,
        /// Field of [`Gust`], e.g. `duration` or `peak.x`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What is allowed.
        rule: &'static str,
    },
    /// The gust list is full.
    #[error("at most {capacity} gusts are supported")]
    TooManyGusts {
        /// [`MAX_GUSTS`].
        capacity: usize,
    },
}

/// Configuration of the wind: the sum of a constant mean, discrete gusts and
/// (optional) Dryden turbulence.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WindConfig {
    /// Constant mean wind, world frame, m/s. Default zero.
    pub mean: Vector3<f64>,
    /// Discrete gusts. Default none.
    pub gusts: Gusts,
    /// Dryden turbulence; `None` (the default) for none.
    pub turbulence: Option<DrydenConfig>,
}

impl WindConfig {
    /// Still air.
    pub const CALM: Self = Self {
        mean: Vector3::new(0.0, 0.0, 0.0),
        gusts: Gusts::EMPTY,
        turbulence: None,
    };

    /// Checks every part; errors name the field (`mean.x`, `gusts[2].duration`,
    /// `turbulence.sigma.z`, ...).
    pub fn validate(&self) -> Result<(), WindError> {
        for (field, value) in ["mean.x", "mean.y", "mean.z"]
            .into_iter()
            .zip(self.mean.iter())
        {
            check_finite(field, *value)?;
        }
        self.gusts.validate()?;
        if let Some(turbulence) = &self.turbulence {
            turbulence.validate()?;
        }
        Ok(())
    }
}

/// The wind generator: [`WindConfig`] plus the turbulence state. No heap; the
/// per-step [`Wind::sample`] cannot fail.
#[derive(Clone, Debug)]
pub struct Wind {
    mean: Vector3<f64>,
    gusts: Gusts,
    turbulence: Option<Dryden>,
}

impl Wind {
    /// Validates `config` and seeds the turbulence with `seed` (the same seed
    /// gives a bit-identical series).
    pub fn new(config: &WindConfig, seed: u64) -> Result<Self, WindError> {
        config.validate()?;
        let turbulence = match &config.turbulence {
            Some(c) => Some(Dryden::new(c, seed)?),
            None => None,
        };
        Ok(Self {
            mean: config.mean,
            gusts: config.gusts,
            turbulence,
        })
    }

    /// The wind at time `t`, s, at `position` (world frame, m), world
    /// frame, m/s, then advances the turbulence by `dt`, s. Call once per
    /// plant step with the step's start time, the vehicle's position then
    /// and the step's length; the plant holds the value over the step. A
    /// `dt` that is not finite and positive does not advance the
    /// turbulence. (None of today's parts varies with the position: a wind
    /// that does, a shear, reads it here.)
    #[inline]
    pub fn sample(&mut self, t: f64, position: &Vector3<f64>, dt: f64) -> Vector3<f64> {
        let _ = position;
        let mut v = self.mean + self.gusts.velocity(t);
        if let Some(turbulence) = &mut self.turbulence {
            v += turbulence.velocity();
            turbulence.step(dt);
        }
        v
    }

    /// The turbulence generator, if any.
    pub fn turbulence(&self) -> Option<&Dryden> {
        self.turbulence.as_ref()
    }
}

/// The generator for the turbulence stream.
fn rng_for(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(RNG_STREAM);
    rng
}

fn check_finite(field: &'static str, value: f64) -> Result<(), WindError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(WindError::NotFinite { field, value })
    }
}

fn check_positive(field: &'static str, value: f64) -> Result<(), WindError> {
    check_finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(WindError::OutOfRange {
            field,
            value,
            rule: "positive",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the vehicle is: no part of today's wind depends on it.
    const P: Vector3<f64> = Vector3::new(0.0, 0.0, 1.0);

    fn config() -> WindConfig {
        let mut gusts = Gusts::EMPTY;
        gusts
            .push(Gust {
                start: 1.0,
                duration: 2.0,
                peak: Vector3::new(0.0, 4.0, 0.0),
            })
            .unwrap();
        WindConfig {
            mean: Vector3::new(3.0, 0.0, 0.0),
            gusts,
            turbulence: Some(DrydenConfig {
                sigma: Vector3::new(1.0, 1.0, 0.5),
                length_scale: Vector3::new(50.0, 50.0, 10.0),
                airspeed: 3.0,
            }),
        }
    }

    #[test]
    fn wind_is_sum_of_mean_gusts_and_turbulence() {
        let cfg = config();
        let mut wind = Wind::new(&cfg, 5).unwrap();
        let mut dryden = Dryden::new(cfg.turbulence.as_ref().unwrap(), 5).unwrap();
        let dt = 0.01;
        for k in 0..400 {
            let t = f64::from(k) * dt;
            let expected = cfg.mean + cfg.gusts.velocity(t) + dryden.velocity();
            dryden.step(dt);
            assert_eq!(wind.sample(t, &P, dt), expected);
        }
    }

    #[test]
    fn calm_wind_without_turbulence_is_mean_plus_gusts() {
        let mut cfg = config();
        cfg.turbulence = None;
        let mut wind = Wind::new(&cfg, 0).unwrap();
        assert_eq!(wind.sample(0.0, &P, 0.01), cfg.mean);
        assert_eq!(
            wind.sample(2.0, &P, 0.01),
            cfg.mean + Vector3::new(0.0, 4.0, 0.0)
        );
        let mut calm = Wind::new(&WindConfig::CALM, 0).unwrap();
        assert_eq!(calm.sample(1.0, &P, 0.01), Vector3::zeros());
    }

    #[test]
    fn same_seed_gives_bit_identical_wind() {
        let cfg = config();
        let mut a = Wind::new(&cfg, 9).unwrap();
        let mut b = Wind::new(&cfg, 9).unwrap();
        let mut c = Wind::new(&cfg, 10).unwrap();
        let mut differs = false;
        for k in 0..1000 {
            let t = f64::from(k) * 0.002;
            let (va, vb, vc) = (
                a.sample(t, &P, 0.002),
                b.sample(t, &P, 0.002),
                c.sample(t, &P, 0.002),
            );
            assert!(
                va.iter()
                    .zip(vb.iter())
                    .all(|(x, y)| x.to_bits() == y.to_bits())
            );
            differs |= va != vc;
        }
        assert!(differs);
    }

    #[test]
    fn wind_config_errors_name_the_field() {
        let mut cfg = config();
        cfg.mean.z = f64::NAN;
        let e = Wind::new(&cfg, 0).unwrap_err();
        assert!(matches!(
            e,
            WindError::NotFinite {
                field: "mean.z",
                ..
            }
        ));
        assert!(std::format!("{e}").contains("`mean.z`"));
        let mut cfg = config();
        if let Some(t) = &mut cfg.turbulence {
            t.airspeed = -1.0;
        }
        let e = Wind::new(&cfg, 0).unwrap_err();
        assert_eq!(
            std::format!("{e}"),
            "wind `turbulence.airspeed` must be positive, got -1"
        );
    }
}
