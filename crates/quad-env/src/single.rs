//! One environment: reset, step, observation, reward, termination.

use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};
use quad_control::Measurement;
use quad_model::sensors::Sensors;
use quad_model::wind::WindConfig;
use quad_model::{Environment, Plant, State};
use quad_sim::World;

use super::action::{Actuator, clip_action};
use super::config::{EnvConfig, EnvError};
use super::observation::{self, OBS_DIM, Parts};
use super::randomize::Draw;
use super::reward::Terms;
use super::task::{self, Reference};
use quad_sim::sampling::Stream;

/// Why an episode ended on a step (or did not).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Still running.
    Running,
    /// Touched the ground (terminated).
    Crashed,
    /// Farther than `max_distance` from the reference (terminated).
    OutOfBounds,
    /// The state stopped being finite; the env keeps the last finite state
    /// (terminated).
    Diverged,
    /// Reached `max_episode_steps` (truncated).
    TimeLimit,
}

/// What one step returns besides the observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The reward.
    pub reward: f64,
    /// The episode ended by the task (Gymnasium's `terminated`).
    pub terminated: bool,
    /// The episode was cut by the time limit (Gymnasium's `truncated`).
    pub truncated: bool,
    /// Which.
    pub outcome: Outcome,
}

/// One environment. [`Env::reset`] and [`Env::step`] allocate nothing.
pub struct Env {
    config: Arc<EnvConfig>,
    actuator: Actuator,
    plant: Plant,
    // NOTE: boxed: 512 B (its random generator's buffer) read only with
    // noise; inline, it made an env 1.5 KB and 4,096 of them overflow the
    // cores' L2 caches further (docs/rl-training.md, "Speed").
    sensors: Box<Sensors>,
    noisy: bool,
    /// What acts on the vehicle over the current plant step: constant over
    /// an episode in a calm world, sampled from `world` every plant step
    /// otherwise.
    environment: Environment,
    // NOTE: boxed and absent in a calm world (the default): the wind's
    // gusts and turbulence generator are about 1 KB that a calm env never
    // reads (see `sensors`).
    world: Option<Box<World>>,
    reference: Reference,
    stream: Stream,
    steps: usize,
    previous_action: [f64; 4],
}

/// The seed of an env's stream: `seed` mixed as a sweep's run 0.
fn stream_of(seed: u64) -> Stream {
    Stream::for_run(seed, 0)
}

impl Env {
    /// A validated environment of `config`, reset with `seed`.
    pub fn new(config: Arc<EnvConfig>, seed: u64) -> Result<Self, EnvError> {
        config.validate()?;
        let actuator = Actuator::new(&config)?;
        let start = State::at_rest(Vector3::from(config.target));
        let plant = Plant::new(config.vehicle, start)
            .map_err(|e| EnvError::new("vehicle", "", e.to_string()))?;
        let sensors = Sensors::new(&config.noise, 0)
            .map_err(|e| EnvError::new("noise", "", e.to_string()))?;
        let world = if config.world.is_calm() {
            None
        } else {
            let world = World::new(&config.world, 0)
                .map_err(|e| EnvError::new("wind", "", e.to_string()))?;
            Some(Box::new(world))
        };
        let mut env = Self {
            actuator,
            plant,
            sensors: Box::new(sensors),
            noisy: false,
            environment: Environment::CALM,
            world,
            reference: Reference::Point(Vector3::from(config.target)),
            stream: stream_of(seed),
            steps: 0,
            previous_action: [0.0; 4],
            config,
        };
        let mut obs = [0.0f32; OBS_DIM];
        env.reset(Some(seed), &mut obs);
        Ok(env)
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// A new episode, written as its first observation into `obs` (length
    /// [`OBS_DIM`]). `Some(seed)` restarts the env's random stream from
    /// `seed`; `None` continues it (the next episode of the same seed).
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) {
        if let Some(seed) = seed {
            self.stream = stream_of(seed);
        }
        let c = &*self.config;
        let Draw {
            params,
            wind,
            noise,
        } = c.randomization.draw(&c.vehicle, &c.noise, &mut self.stream);
        self.reference = Reference::draw(c, &mut self.stream);
        let hover = c.vehicle.hover_rotor_speed();
        let hover = hover.clamp(c.vehicle.rotor_speed_min, c.vehicle.rotor_speed_max);
        let state = task::initial_state(c, &self.reference, hover, &mut self.stream);
        let sensor_seed = self.stream.next_u64();
        // NOTE: the draws are validated at construction (the extremes of
        // every law); the nominal vehicle is the fallback that cannot fail.
        self.plant = Plant::new(params, state)
            .or_else(|_| Plant::new(c.vehicle, state))
            .unwrap_or_else(|_| self.plant.clone());
        if let Ok(s) = Sensors::new(&noise, sensor_seed) {
            *self.sensors = s;
        }
        self.noisy = noise != quad_model::sensors::SensorConfig::PERFECT;
        self.environment = Environment {
            wind,
            ..Environment::CALM
        };
        if let Some(world) = &mut self.world {
            // The world's own wind with this episode's drawn wind added to
            // its mean, its turbulence seeded from the env's stream. The
            // seed is below 2^63, a scenario's `sim.seed` (TOML integers
            // are signed), so that an episode's wind replays as a run.
            let seed = self.stream.next_u64() >> 1;
            let wind = WindConfig {
                mean: c.world.wind.mean + wind,
                ..c.world.wind
            };
            // NOTE: validated at construction; a drawn wind is finite.
            let _ = world.restart(&wind, seed);
        }
        self.actuator.reset();
        self.steps = 0;
        self.previous_action = self.actuator.hover_action();
        self.observe(obs);
    }

    /// The measured state as the controllers read it.
    #[inline]
    fn measurement(&mut self) -> Measurement<f64> {
        let s = self.plant.state();
        if self.noisy {
            let m = self.sensors.measure(s);
            Measurement {
                position: m.position.into(),
                velocity: m.velocity.into(),
                attitude: m.attitude.into(),
                body_rate: m.body_rate.into(),
            }
        } else {
            let e = s.euler();
            Measurement {
                position: s.position.into(),
                velocity: s.velocity.into(),
                attitude: [e.roll, e.pitch, e.yaw],
                body_rate: s.body_rate.into(),
            }
        }
    }

    /// Writes the observation of the current state into `obs`.
    #[inline]
    fn observe(&mut self, obs: &mut [f32]) {
        let t = self.steps as f64 * self.config.dt;
        let (p_ref, v_ref) = self.reference.at(t);
        self.observe_at(&p_ref, &v_ref, obs);
    }

    /// Writes the observation of the plant's current state against the
    /// reference `p_ref` (m), `v_ref` (m/s) into `obs`: the step has both at
    /// hand.
    #[inline]
    fn observe_at(&mut self, p_ref: &Vector3<f64>, v_ref: &Vector3<f64>, obs: &mut [f32]) {
        // NOTE: the state by reference (no 136-byte copy of it per step).
        let s = self.plant.state();
        let (position, velocity, rotation, body_rate) = if self.noisy {
            let m = self.sensors.measure(s);
            let q = UnitQuaternion::from_euler_angles(m.attitude.x, m.attitude.y, m.attitude.z);
            (m.position, m.velocity, q.to_rotation_matrix(), m.body_rate)
        } else {
            (
                s.position,
                s.velocity,
                s.attitude.to_rotation_matrix(),
                s.body_rate,
            )
        };
        observation::write(
            &Parts {
                position_error: position - p_ref,
                velocity_error: velocity - v_ref,
                rotation: rotation.matrix(),
                body_rate,
                previous_action: &self.previous_action,
            },
            self.config.max_distance,
            obs,
        );
    }

    /// Holds `action` (each component clipped to [-1, 1], NaN taken as 0)
    /// for `dt` s, writes the next observation into `obs` (length
    /// [`OBS_DIM`]) and returns the reward and the flags. A step after the
    /// end of an episode goes on from where it ended (call
    /// [`Env::reset`]).
    pub fn step(&mut self, action: &[f64; 4], obs: &mut [f32]) -> Step {
        let a = action.map(clip_action);
        // NOTE: scalars copied out, not a clone of the Arc: envs stepped on
        // several threads would contend on its counter.
        let c = &*self.config;
        let (substeps, dt, env_dt) = (c.substeps, c.plant_dt(), c.dt);
        let (max_distance, max_steps) = (c.max_distance, c.max_episode_steps);
        let before = *self.plant.state();
        let mut diverged = false;
        let zero = Measurement::default();
        for i in 0..substeps {
            let meas = if self.actuator.needs_measurement() {
                self.measurement()
            } else {
                zero
            };
            let command = self.actuator.command(&a, &meas, dt);
            if let Some(world) = &mut self.world {
                // The plant step's start, in episode time, as the closed
                // loop counts it (step number × plant step).
                let t = (self.steps * substeps + i) as f64 * dt;
                self.environment = world.sample(t, &self.plant.state().position, dt);
            }
            self.plant.step(&command, &self.environment, dt);
            if !self.plant.state().is_finite() {
                diverged = true;
                break;
            }
        }
        if diverged {
            // The state was finite before this step; keep it.
            let _ = self.plant.set_state(before);
        }
        self.steps += 1;
        let change: f64 = a
            .iter()
            .zip(&self.previous_action)
            .map(|(x, y)| (x - y) * (x - y))
            .sum();
        self.previous_action = a;

        let s = self.plant.state();
        let (p_ref, v_ref) = self.reference.at(self.steps as f64 * env_dt);
        let position_error = (s.position - p_ref).norm();
        let outcome = if diverged {
            Outcome::Diverged
        } else if self.plant.on_ground() {
            Outcome::Crashed
        } else if position_error > max_distance {
            Outcome::OutOfBounds
        } else if self.steps >= max_steps {
            Outcome::TimeLimit
        } else {
            Outcome::Running
        };
        let terminated = matches!(
            outcome,
            Outcome::Crashed | Outcome::OutOfBounds | Outcome::Diverged
        );
        let q = s.attitude;
        // cos tilt = R[2][2] = 1 - 2 (i² + j²).
        let cos_tilt = 1.0 - 2.0 * (q.i * q.i + q.j * q.j);
        let reward = self.config.reward.reward(&Terms {
            position_error,
            velocity_error: (s.velocity - v_ref).norm(),
            cos_tilt,
            body_rate: s.body_rate.norm(),
            action_change_sq: change,
            crashed: terminated,
        });
        self.observe_at(&p_ref, &v_ref, obs);
        Step {
            reward,
            terminated,
            truncated: outcome == Outcome::TimeLimit,
            outcome,
        }
    }

    /// The action that hovers the nominal vehicle (see
    /// [`Actuator::hover_action`]).
    pub fn hover_action(&self) -> [f64; 4] {
        self.actuator.hover_action()
    }

    /// The plant's true state.
    pub fn state(&self) -> &State {
        self.plant.state()
    }

    /// The vehicle of this episode (after randomization).
    pub fn params(&self) -> &quad_model::Params {
        self.plant.params()
    }

    /// The wind of the last plant step (this episode's constant wind in a
    /// calm world), world frame, m/s.
    pub fn wind(&self) -> Vector3<f64> {
        self.environment.wind
    }

    /// What acted on the vehicle over the last plant step: wind, and the
    /// disturbance force (world frame, N) and torque (body frame, N·m).
    pub fn environment(&self) -> &Environment {
        &self.environment
    }

    /// The world of a config that is not calm (its turbulence seed is
    /// this episode's).
    pub fn world(&self) -> Option<&World> {
        self.world.as_deref()
    }

    /// The reference position (m) and velocity (m/s) now.
    pub fn reference(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.reference.at(self.steps as f64 * self.config.dt)
    }

    /// Env steps since the reset.
    pub fn steps(&self) -> usize {
        self.steps
    }
}

#[cfg(test)]
#[path = "tests.rs"]
mod tests;
