//! Closed-loop simulation of a quadrotor: the quad-model plant flown by the
//! quad-smc controller, with its logs, metrics and output files.

pub mod channels;
pub mod log;
pub mod metrics;
pub mod output;

pub use log::{Log, Row};
