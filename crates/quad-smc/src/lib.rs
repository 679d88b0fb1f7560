#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]

pub mod allocation;
pub mod attitude;
pub mod config;
pub mod controller;
pub mod guidance;
pub mod measurement;
mod real;
pub mod reference;
pub mod sliding;
pub mod tilt;

pub use config::{
    AxisGains, Config, ConfigError, Gains, LoopSwitching, ModelParams, ReferenceDerivative,
    Switching,
};
pub use controller::{Controller, Loops, Output, Status};
pub use measurement::Measurement;
pub use real::Real;
pub use reference::{AttitudeReference, PositionReference, Setpoint};
pub use sliding::{AxisState, SlidingAxis};
