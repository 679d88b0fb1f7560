#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]

pub mod environment;
pub mod params;
pub mod sensors;
pub mod state;
pub mod wind;

pub use environment::Environment;
pub use params::{ParamError, Params};
pub use state::{Euler, State};
