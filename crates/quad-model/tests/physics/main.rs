//! Physics tests of the plant: one integration-test binary, one module per
//! behaviour. References are closed forms or an independent integrator
//! (`common::reference`), never the plant's own captured output.

#[cfg(feature = "batch")]
mod allocation;
mod common;
mod convergence;
mod drag;
#[cfg(feature = "batch")]
mod fleet;
mod free_fall;
mod ground;
mod hover;
mod lanes;
mod motor;
mod rotation;
mod torque;
mod validation;
