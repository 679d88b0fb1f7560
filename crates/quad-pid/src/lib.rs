#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]

pub mod attitude;
pub mod body_rate;
pub mod config;
pub mod control_math;
pub mod controller;
mod error;
mod filter;
mod math;
pub mod position;
pub mod rate;

pub use attitude::AttitudeGains;
pub use body_rate::BodyRateController;
pub use config::{Config, ConfigError, Gains, Pid};
pub use controller::{Controller, TELEMETRY};
