//! Behaviour of the shared parts of every flight controller: the rotor
//! allocation inverts eq. (8) and keeps its priorities within the limits;
//! the estimator matches its closed forms.

mod allocation;
mod estimator;
mod lanes;
mod yaw_trade;
