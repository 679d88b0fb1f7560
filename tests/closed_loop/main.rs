//! Closed-loop tests: the quad-model plant flown by the quad-smc controller,
//! reproducing the paper's four experiments (Figs. 3-6) and checking the
//! controller's claims against physics.

mod allocation;
mod common;
mod env_presets;
mod env_world;
mod every_kind;
mod lyapunov;
mod reproduction;
mod robustness;
mod smoothness;
