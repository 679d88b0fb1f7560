//! Ground contact with the plane `z = 0` (the model is in `docs/model.md`,
//! "Ground contact").
//!
//! - A step that starts on the ground ([`on_ground`]) with a net vertical
//!   force at rest that is not upward is a *resting* step: position z = 0,
//!   velocity and body rates zero, roll and pitch levelled, yaw kept; only
//!   the motors evolve.
//! - Every other step is free flight. A free-flight step that ends below
//!   z = 0 is a *touchdown*: the state is projected onto the ground with the
//!   same settling (z = 0, at rest, level, yaw kept), a perfectly inelastic
//!   landing.

use nalgebra::{UnitQuaternion, Vector3};

use crate::dynamics::{vertical_force_at_rest, vertical_force_at_rest_aero};
use crate::{Environment, Params, State};

/// Height below which the vehicle counts as touching the ground, m (1 nm):
/// absorbs rounding, nothing physical.
pub const GROUND_TOLERANCE: f64 = 1e-9;

/// True when `state` touches the ground and is not moving away from it:
/// `z ≤` [`GROUND_TOLERANCE`] (m) and `vz ≤ 0` (m/s).
#[inline]
pub fn on_ground(state: &State) -> bool {
    state.position.z <= GROUND_TOLERANCE && state.velocity.z <= 0.0
}

/// True when a step starting from `state` is a resting step: on the ground,
/// and the net vertical force (N) with the rotor speeds of `state` does not
/// lift the vehicle.
#[inline]
pub(crate) fn stays_resting(params: &Params, state: &State, env: &Environment) -> bool {
    on_ground(state) && vertical_force_at_rest(params, state, env) <= 0.0
}

/// [`stays_resting`] for a vehicle with the rotor aerodynamics (their force
/// at rest, the wind's, counts).
#[inline]
pub(crate) fn stays_resting_aero(params: &Params, state: &State, env: &Environment) -> bool {
    on_ground(state) && vertical_force_at_rest_aero(params, state, env) <= 0.0
}

/// Puts the vehicle at rest on the ground: z = 0, velocity and body rates
/// zero, roll and pitch zero with the yaw kept. Rotor speeds are untouched.
#[inline]
pub(crate) fn settle(state: &mut State) {
    state.position.z = 0.0;
    state.velocity = Vector3::zeros();
    state.body_rate = Vector3::zeros();
    state.attitude = level(&state.attitude);
}

/// The attitude with roll and pitch removed and the Z-Y-X yaw kept: the
/// rotation about world z that points `x_b` at the horizontal heading of the
/// given attitude. A level attitude is returned unchanged (bit for bit).
pub fn level(attitude: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let q = attitude.quaternion();
    if q.i == 0.0 && q.j == 0.0 {
        return *attitude;
    }
    // Yaw of R_WB = Rz(ψ) Ry(θ) Rx(φ): ψ = atan2(R10, R00).
    let r00 = 1.0 - 2.0 * (q.j * q.j + q.k * q.k);
    let r10 = 2.0 * (q.i * q.j + q.w * q.k);
    let yaw = libm::atan2(r10, r00);
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
}
