#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]

pub mod attitude;
pub mod config;
pub mod controller;
pub mod sliding;
pub mod tilt;

pub use config::{
    AxisGains, Config, ConfigError, Gains, LoopSwitching, ReferenceDerivative, Switching,
};
pub use controller::{Controller, Loops, Output, TELEMETRY};
pub use sliding::{AxisState, SlidingAxis};
