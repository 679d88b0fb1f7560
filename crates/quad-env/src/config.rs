//! What an environment is: task, action mode, vehicle, timing, initial
//! spread, reward weights, limits and randomization, validated with errors
//! that name the keyword argument.

use std::f64::consts::PI;

use quad_model::Params;
use quad_model::sensors::SensorConfig;
use quad_sim::WorldConfig;

use super::action::ActionMode;
use super::randomize::Randomization;
use super::reward::RewardWeights;
use super::task::Task;

/// A refused environment setting: the keyword argument, the value, the rule.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key} = {value}: {rule}")]
pub struct EnvError {
    /// The keyword argument (`dt`, `randomize.mass`, `vehicle.mass`, ...).
    pub key: String,
    /// The refused value, as text.
    pub value: String,
    /// What is allowed.
    pub rule: String,
}

impl EnvError {
    /// An error for `key` with `value` breaking `rule`.
    pub fn new(key: impl Into<String>, value: impl ToString, rule: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }
}

/// The closed-form reference of the tracking task (quad-guidance's
/// trajectories), centred on [`EnvConfig::target`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Trajectory {
    /// A horizontal circle of `radius` m flown once every `period` s.
    Circle {
        /// Radius, m (> 0).
        radius: f64,
        /// Period, s (> 0).
        period: f64,
    },
    /// A figure-eight (lemniscate of Gerono) of half-width `radius` m, once
    /// every `period` s.
    Lemniscate {
        /// Half-width along x, m (> 0).
        radius: f64,
        /// Period, s (> 0).
        period: f64,
    },
}

/// Half-widths of the uniform initial-state distribution around the
/// reference (each component drawn independently).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialSpread {
    /// Position offset per axis, m (z is kept ≥ 0.2 m above the ground).
    pub position: f64,
    /// Velocity offset per axis (on top of the reference's), m/s.
    pub velocity: f64,
    /// Roll and pitch, rad (pitch at most π/2).
    pub tilt: f64,
    /// Yaw, rad.
    pub yaw: f64,
    /// Body rates per axis, rad/s.
    pub body_rate: f64,
}

/// Everything an environment needs. Start from a task's preset
/// ([`EnvConfig::new`]), change fields, then [`EnvConfig::validate`] (done
/// by [`super::Env::new`]).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvConfig {
    /// The task.
    pub task: Task,
    /// How the four action components drive the rotors.
    pub action: ActionMode,
    /// The nominal vehicle (the randomization scales it; the controllers of
    /// the thrust modes keep this model).
    pub vehicle: Params,
    /// Nominal sensor noise of the observation (and of the low-level loops'
    /// measurements); default none.
    pub noise: SensorConfig,
    /// The wind and the disturbance windows of every episode, as a
    /// scenario's `[wind]` and `[[disturbance]]` tables give them (flown by
    /// quad-sim's [`quad_sim::World`], the closed loop's own); default calm.
    /// The turbulence is seeded anew at every reset from the env's stream,
    /// the disturbance windows' times are episode times, and a
    /// randomized wind (`randomization.wind_speed`) adds to the mean.
    pub world: WorldConfig,
    /// Env step (the action's hold time), s. Default 0.01 (100 Hz).
    pub dt: f64,
    /// Plant steps (RK4) per env step; the low-level loops run at each.
    /// Default 1 for rotor speeds, 5 for thrust and body rates (500 Hz),
    /// 10 for attitude and thrust (1 kHz, the SMC's rate in the paper's
    /// scenarios).
    pub substeps: usize,
    /// Episode length in env steps; the step that reaches it is truncated.
    /// Default 500 (5 s).
    pub max_episode_steps: usize,
    /// Hover and recovery target, or the centre of the tracked trajectory,
    /// world frame, m.
    pub target: [f64; 3],
    /// Initial-state distribution.
    pub spread: InitialSpread,
    /// Reward weights.
    pub reward: RewardWeights,
    /// Distance from the reference beyond which the episode terminates, m.
    /// Default 5.
    pub max_distance: f64,
    /// Body rate of a full action in the thrust-and-body-rates mode, rad/s.
    /// Default 4.
    pub max_body_rate: f64,
    /// Roll and pitch of a full action in the attitude mode, rad. Default
    /// 0.5 (29°).
    pub max_tilt: f64,
    /// The tracked trajectory (the tracking task only).
    pub trajectory: Trajectory,
    /// Domain randomization, drawn at every reset. Default none.
    pub randomization: Randomization,
}

impl EnvConfig {
    /// The defaults of `task` with `action`: the paper's vehicle, perfect
    /// sensors, 100 Hz, 5 s episodes, the task's target and spread.
    pub fn new(task: Task, action: ActionMode) -> Self {
        let (target, spread) = match task {
            Task::Hover => (
                [0.0, 0.0, 2.0],
                InitialSpread {
                    position: 1.0,
                    velocity: 0.5,
                    tilt: 0.3,
                    yaw: PI,
                    body_rate: 0.5,
                },
            ),
            Task::Track => (
                [0.0, 0.0, 2.0],
                InitialSpread {
                    position: 0.2,
                    velocity: 0.2,
                    tilt: 0.1,
                    yaw: 0.2,
                    body_rate: 0.2,
                },
            ),
            Task::Recover => (
                [0.0, 0.0, 3.0],
                InitialSpread {
                    position: 0.5,
                    velocity: 2.0,
                    tilt: PI,
                    yaw: PI,
                    body_rate: 3.0,
                },
            ),
        };
        Self {
            task,
            action,
            vehicle: Params::paper(),
            noise: SensorConfig::PERFECT,
            world: WorldConfig::CALM,
            dt: 0.01,
            substeps: action.default_substeps(),
            max_episode_steps: 500,
            target,
            spread,
            reward: RewardWeights::default(),
            max_distance: 5.0,
            max_body_rate: 4.0,
            max_tilt: 0.5,
            trajectory: Trajectory::Circle {
                radius: 1.0,
                period: 8.0,
            },
            randomization: Randomization::default(),
        }
    }

    /// The env flies in a scenario's world: its vehicle, its sensor noise,
    /// its wind and its disturbance windows (what `Plan::setup` holds).
    pub fn fly_in(&mut self, setup: &quad_sim::Setup) {
        self.vehicle = setup.plant;
        self.noise = setup.sensors;
        self.world = setup.world.clone();
    }

    /// The plant step, s.
    pub fn plant_dt(&self) -> f64 {
        self.dt / self.substeps as f64
    }

    /// Checks every field; the error names the keyword argument.
    pub fn validate(&self) -> Result<(), EnvError> {
        self.vehicle
            .validate()
            .map_err(|e| EnvError::new("vehicle", "", e.to_string()))?;
        self.noise
            .validate()
            .map_err(|e| EnvError::new("noise", "", e.to_string()))?;
        self.world
            .wind
            .validate()
            .map_err(|e| EnvError::new("wind", "", e.to_string()))?;
        for (i, d) in self.world.disturbances.iter().enumerate() {
            let finite = d.force.iter().chain(d.torque.iter()).all(|v| v.is_finite());
            if !(d.start.is_finite() && d.end.is_finite() && d.start < d.end && finite) {
                return Err(EnvError::new(
                    format!("disturbance[{i}]"),
                    format!("start {} s, end {} s", d.start, d.end),
                    "needs finite times, start < end, and a finite force and torque",
                ));
            }
        }
        let max_plant_dt = quad_sim::setup::MAX_PLANT_DT;
        if !(self.dt > 0.0 && self.dt <= 1.0) {
            return Err(EnvError::new("dt", self.dt, "must be in (0, 1] s"));
        }
        if self.substeps == 0 || self.substeps > 10_000 {
            return Err(EnvError::new(
                "substeps",
                self.substeps,
                "must be in 1..=10000",
            ));
        }
        if self.plant_dt() > max_plant_dt {
            return Err(EnvError::new(
                "substeps",
                self.substeps,
                format!("dt / substeps must be at most {max_plant_dt} s (a plant step)"),
            ));
        }
        if self.max_episode_steps == 0 {
            return Err(EnvError::new("max_episode_steps", 0, "must be at least 1"));
        }
        for (i, v) in self.target.iter().enumerate() {
            if !v.is_finite() {
                return Err(EnvError::new(format!("target[{i}]"), v, "must be finite"));
            }
        }
        if self.target[2] < 0.2 {
            return Err(EnvError::new(
                "target[2]",
                self.target[2],
                "must be at least 0.2 m (above the ground)",
            ));
        }
        let s = &self.spread;
        for (key, v) in [
            ("init_position", s.position),
            ("init_velocity", s.velocity),
            ("init_tilt", s.tilt),
            ("init_yaw", s.yaw),
            ("init_body_rate", s.body_rate),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(EnvError::new(key, v, "must be finite and ≥ 0"));
            }
        }
        if s.tilt > PI || s.yaw > PI {
            return Err(EnvError::new(
                if s.tilt > PI { "init_tilt" } else { "init_yaw" },
                s.tilt.max(s.yaw),
                "must be at most π rad",
            ));
        }
        self.reward.validate()?;
        positive("max_distance", self.max_distance)?;
        positive("max_body_rate", self.max_body_rate)?;
        positive("max_tilt", self.max_tilt)?;
        if self.max_tilt >= PI / 2.0 {
            return Err(EnvError::new(
                "max_tilt",
                self.max_tilt,
                "must be below π/2 rad",
            ));
        }
        let (Trajectory::Circle { radius, period } | Trajectory::Lemniscate { radius, period }) =
            self.trajectory;
        positive("trajectory_radius", radius)?;
        positive("trajectory_period", period)?;
        self.randomization.validate(&self.vehicle)
    }
}

fn positive(key: &str, v: f64) -> Result<(), EnvError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(EnvError::new(key, v, "must be finite and > 0"))
    }
}
