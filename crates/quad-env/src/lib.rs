//! Reinforcement-learning environments: the vehicle, an action mode, a task
//! (hover, trajectory tracking, recovery), the observation, the reward, the
//! termination and the domain randomization, stepped one env at a time
//! ([`Env`]) or many at once on every core ([`VecEnv`]). Python's
//! `quadsim.gym` (Gymnasium `Env` and `VectorEnv`) is a thin layer over these
//! types; docs/rl.md documents the layout, the reward terms and the
//! distributions.
//!
//! One env step holds the action for [`EnvConfig::dt`] seconds, in
//! [`EnvConfig::substeps`] plant steps; the low-level loops of the thrust
//! modes (quad-pid's body-rate loop, the sliding-mode controller's attitude
//! loop through the [`FlightController`](quad_control::FlightController)
//! trait) run at every plant step. Nothing in a step allocates.

mod action;
mod batch;
mod config;
mod observation;
mod pool;
mod randomize;
mod reward;
mod single;
mod task;

pub use action::{ActionMode, Actuator};
pub use batch::{Seeds, VecEnv};
pub use config::{EnvConfig, EnvError, InitialSpread, Trajectory};
pub use observation::{OBS_DIM, observation_bounds};
pub use randomize::Randomization;
pub use reward::RewardWeights;
pub use single::{Env, Outcome, Step};
pub use task::Task;

/// Components of an action (all modes), each in [-1, 1].
pub const ACTION_DIM: usize = 4;
