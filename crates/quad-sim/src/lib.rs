//! The closed loop of quadsim: the quad-model plant flown by a flight
//! controller (any quad-control `FlightController`) at fixed rates, with
//! guidance, a [`World`] (wind, disturbances) and sensors; each logged row handed to a
//! [`Recorder`]: the [`Log`] that keeps it, the [`Evaluator`] that folds it
//! into metrics and pass criteria online.
//!
//! Start at [`flight::fly`]: a validated [`Setup`] and its
//! [`EvaluationPlan`] flown into a [`Flight`]
//! (log and [`Evaluation`]). quad-scenario makes both from a scenario file;
//! quad-output writes a flight's files; quad-sweep and quad-env fly many.

pub mod channels;
pub mod controller;
pub mod disturbance;
pub mod evaluation;
pub mod flight;
pub mod log;
pub mod metrics;
pub mod pass;
pub mod record;
pub mod sampling;
pub mod setup;
pub mod simulation;
pub mod termination;
pub mod text;
pub mod world;

pub use evaluation::{Evaluation, EvaluationPlan, Evaluator};
pub use flight::Flight;
pub use log::Log;
pub use pass::{Criterion, Failure, PassCriteria};
pub use record::Recorder;
pub use setup::{Setup, Timing};
pub use simulation::{ControllerFault, SetupError, Simulation};
pub use termination::{Divergence, DivergenceLimits, Termination, TerminationKind};
pub use world::{World, WorldConfig};
