#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]

pub mod allocation;
pub mod command;
pub mod controller;
pub mod estimator;
pub mod measurement;
pub mod model;
pub mod rotation;
pub mod setpoint;
pub mod status;
pub mod telemetry;

pub use command::Command;
pub use controller::FlightController;
pub use estimator::{Estimator, EstimatorConfig};
pub use measurement::Measurement;
pub use model::{ModelError, ModelParams};
pub use quad_lanes::{Lane, Mask, Real, clip};
pub use setpoint::{AttitudeReference, PositionReference, Setpoint};
pub use status::Status;
pub use telemetry::Channel;
