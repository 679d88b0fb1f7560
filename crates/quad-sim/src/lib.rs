//! Closed-loop simulation of a quadrotor: the quad-model plant flown by a
//! flight controller (any quad-control `FlightController`; the scenarios'
//! `[controller]`), with guidance, wind and sensors, its logs, metrics,
//! pass criteria, output files and Monte Carlo sweeps.
//!
//! Start at [`flight::fly`]: a validated [`Plan`] (from
//! [`scenario::plan_file`]) flown into a [`Flight`] (log and
//! [`Evaluation`]), whose files [`output::write_all`] writes.

pub mod channels;
pub mod controller;
pub mod disturbance;
pub mod env;
pub mod evaluation;
pub mod flight;
pub mod json_schema;
pub mod log;
pub mod metrics;
pub mod output;
pub mod pass;
pub mod pil;
pub mod record;
pub mod scenario;
pub mod setup;
pub mod simulation;
pub mod sweep;
pub mod termination;

pub use evaluation::{Evaluation, Evaluator};
pub use flight::Flight;
pub use log::Log;
pub use pass::{Criterion, Failure, PassCriteria};
pub use record::Recorder;
pub use scenario::{Plan, Scenario, ScenarioError};
pub use setup::{Setup, Timing};
pub use simulation::{SetupError, Simulation};
pub use termination::{Divergence, DivergenceLimits, Termination, TerminationKind};
