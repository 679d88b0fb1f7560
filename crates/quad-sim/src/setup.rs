//! Everything a run needs, typed and validated: what a scenario file becomes.

use quad_guidance::Mission;
use quad_model::sensors::SensorConfig;
use quad_model::{Params, State};

use crate::controller::ControllerConfig;
use crate::termination::DivergenceLimits;
use crate::world::WorldConfig;

/// Largest plant step, s (20 Hz): RK4 on the attitude dynamics needs small
/// steps. Scenarios, the RL envs and `quadsim.Plant.step` keep to it.
pub const MAX_PLANT_DT: f64 = 0.05;

/// Most segments a mission may have.
pub const MISSION_CAPACITY: usize = 64;

/// The mission type of a run.
pub type RunMission = Mission<f64, MISSION_CAPACITY>;

/// Fixed-step timing of a run. The plant is stepped every `plant_dt`; the
/// attitude (inner) loop runs every `inner_every` plant steps and the
/// position and altitude (outer) loop, with guidance, every `outer_every`
/// inner updates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Length of the run, s.
    pub duration: f64,
    /// Plant (RK4) step, s.
    pub plant_dt: f64,
    /// Plant steps per inner-loop update (≥ 1).
    pub inner_every: u32,
    /// Inner-loop updates per outer-loop update (≥ 1).
    pub outer_every: u32,
    /// Plant steps per logged row (≥ 1).
    pub log_every: u32,
}

impl Timing {
    /// Number of plant steps in the run.
    pub fn steps(&self) -> u64 {
        (self.duration / self.plant_dt).round() as u64
    }

    /// Inner-loop period, s.
    pub fn inner_dt(&self) -> f64 {
        self.plant_dt * f64::from(self.inner_every)
    }

    /// Outer-loop period, s.
    pub fn outer_dt(&self) -> f64 {
        self.inner_dt() * f64::from(self.outer_every)
    }
}

/// A complete, validated run description.
#[derive(Clone, Debug)]
pub struct Setup {
    /// Scenario name (output folder, summary).
    pub name: String,
    /// Master seed: wind and sensor noise derive their streams from it.
    pub seed: u64,
    /// Step sizes and rates.
    pub timing: Timing,
    /// The plant's physical parameters.
    pub plant: Params,
    /// The plant's initial state.
    pub initial: State,
    /// The flight controller and its configuration (with its own model of
    /// the vehicle).
    pub controller: ControllerConfig,
    /// What guidance flies.
    pub mission: RunMission,
    /// For each segment of `mission`, the index (from 0) of the scenario's
    /// `[[mission]]` entry it comes from: a `waypoints` entry is one
    /// guidance segment per point. The `segment` channel logs this index.
    pub mission_entries: Vec<usize>,
    /// The wind and the disturbance windows.
    pub world: WorldConfig,
    /// Sensor noise and bias.
    pub sensors: SensorConfig,
    /// The estimator between the sensors and the controller, if any.
    pub estimator: Option<quad_control::EstimatorConfig<f64>>,
    /// When to stop a run as diverged.
    pub limits: DivergenceLimits,
    /// Stop the run when the mission has landed (instead of running out the
    /// duration on the ground).
    pub stop_when_landed: bool,
}
