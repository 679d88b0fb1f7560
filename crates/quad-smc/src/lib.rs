#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]

pub mod guidance;
pub mod measurement;
mod real;
pub mod reference;

pub use measurement::Measurement;
pub use real::Real;
pub use reference::{AttitudeReference, PositionReference, Setpoint};
