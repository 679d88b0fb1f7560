//! Behaviour of the cascaded sliding-mode controller: signs, hover, the
//! eq. (15) inversion, robustness to any input, Lyapunov descent,
//! super-twisting, configuration errors.

mod braking;
mod common;
mod config_errors;
mod finite_outputs;
mod hover;
mod lanes;
mod lyapunov;
mod rates_and_modes;
mod signs;
mod super_twisting;
mod tilt_inversion;
