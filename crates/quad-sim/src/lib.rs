//! Closed-loop simulation of a quadrotor: the quad-model plant flown by the
//! quad-smc controller, with its logs, metrics and output files.

pub mod channels;
pub mod disturbance;
pub mod evaluation;
pub mod log;
pub mod metrics;
pub mod output;
pub mod pass;
pub mod runner;
pub mod scenario;
pub mod setup;
pub mod sweep;
pub mod termination;

pub use log::{Log, Row};
pub use pass::{Failure, PassCriteria};
pub use runner::{Outcome, SetupError, Simulation};
pub use scenario::{Plan, Scenario, ScenarioError};
pub use setup::{Setup, Timing};
pub use termination::{Divergence, DivergenceLimits, Termination};
