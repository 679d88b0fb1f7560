//! The world around the vehicle: the wind and the disturbance windows,
//! sampled once per plant step into the [`Environment`] the plant holds
//! over that step.
//!
//! The one implementation of both: the closed loop ([`crate::Simulation`])
//! and the RL envs (quad-env) step a [`World`], so every wind model
//! (constant, gusts, Dryden turbulence and any model added to quad-model's
//! `Wind`) and every disturbance of a scenario reaches an env unchanged.

use nalgebra::Vector3;
use quad_model::Environment;
use quad_model::wind::{Wind, WindConfig, WindError};

use crate::disturbance::{self, Disturbance};

/// What a [`World`] is made of: a scenario's `[wind]` and
/// `[[disturbance]]` tables.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WorldConfig {
    /// The wind (mean, gusts, turbulence).
    pub wind: WindConfig,
    /// Disturbance forces and torques in time windows.
    pub disturbances: Vec<Disturbance>,
}

impl WorldConfig {
    /// Still air and no disturbance.
    pub const CALM: Self = Self {
        wind: WindConfig::CALM,
        disturbances: Vec::new(),
    };

    /// Whether nothing acts on the vehicle.
    pub fn is_calm(&self) -> bool {
        *self == Self::CALM
    }
}

/// A world ready to sample: the wind generator (with its turbulence state)
/// and the disturbance windows. Sampling allocates nothing and cannot fail.
#[derive(Clone, Debug)]
pub struct World {
    wind: Wind,
    disturbances: Box<[Disturbance]>,
    seed: u64,
}

impl World {
    /// Validates the wind of `config` and seeds its turbulence with `seed`
    /// (the same seed gives a bit-identical series).
    ///
    /// # Errors
    ///
    /// The wind's refusal, naming its field.
    pub fn new(config: &WorldConfig, seed: u64) -> Result<Self, WindError> {
        Ok(Self {
            wind: Wind::new(&config.wind, seed)?,
            disturbances: config.disturbances.clone().into_boxed_slice(),
            seed,
        })
    }

    /// Starts the world again from `wind` and `seed`, keeping its
    /// disturbances; allocates nothing (an RL env's reset).
    ///
    /// # Errors
    ///
    /// The wind's refusal, naming its field; the world is then unchanged.
    pub fn restart(&mut self, wind: &WindConfig, seed: u64) -> Result<(), WindError> {
        self.wind = Wind::new(wind, seed)?;
        self.seed = seed;
        Ok(())
    }

    /// The seed of the turbulence series.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// What acts on the vehicle over the plant step that starts at time
    /// `t`, s, with the vehicle at `position` (world frame, m) and lasts
    /// `dt`, s: the wind there and then (advancing the turbulence by `dt`)
    /// and the sum of the disturbance windows open at `t`. Call once per
    /// plant step, in order.
    #[inline]
    pub fn sample(&mut self, t: f64, position: &Vector3<f64>, dt: f64) -> Environment {
        let wind = self.wind.sample(t, position, dt);
        let (force, torque) = disturbance::total(&self.disturbances, t);
        Environment {
            wind,
            force,
            torque,
        }
    }
}
