#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]

#[cfg(feature = "batch")]
pub mod batch;
pub mod dynamics;
pub mod environment;
pub mod ground;
pub mod integrator;
pub mod lanes;
pub mod motor;
pub mod params;
pub mod plant;
pub mod sensors;
pub mod state;
pub mod wind;

pub use dynamics::{AeroWrench, Model, StateDerivative, Wrench, aero_wrench, derivative};
pub use environment::Environment;
pub use params::{ParamError, Params};
pub use plant::{Plant, step};
pub use state::{Euler, State};
