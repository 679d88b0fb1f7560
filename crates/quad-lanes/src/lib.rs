#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]

mod lane;
mod real;
#[cfg(feature = "simd")]
mod simd;

pub use lane::{Lane, Mask};
pub use real::{Real, clip};
#[cfg(feature = "simd")]
pub use simd::{f32x8, f32x16, f64x4, f64x8};
