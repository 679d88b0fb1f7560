//! Target-independent parts of the firmware images, shared with the host
//! check: the closed-loop mission (f32 controller and guidance flying the f64
//! plant), its report, and the synthetic measurement of the controller-only
//! images. `no_std`, no heap; the same source runs on the Cortex-M4F and on
//! the host, so their outputs can be compared line by line.

#![no_std]

pub mod closed_loop;
pub mod report;
pub mod synthetic;
