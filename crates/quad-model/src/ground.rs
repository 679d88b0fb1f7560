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

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quad_lanes::Lane;

use crate::State;
use crate::lanes::{LaneState, PlantLane, PlantScalar, Vec3, map_quaternion};

/// Height below which the vehicle counts as touching the ground, m (1 nm):
/// absorbs rounding, nothing physical.
pub const GROUND_TOLERANCE: f64 = 1e-9;

/// True when `state` touches the ground and is not moving away from it:
/// `z ≤` [`GROUND_TOLERANCE`] (m) and `vz ≤ 0` (m/s).
#[inline]
pub fn on_ground(state: &State) -> bool {
    state.position.z <= GROUND_TOLERANCE && state.velocity.z <= 0.0
}

/// [`on_ground`] per lane.
#[inline(always)]
pub(crate) fn on_ground_lanes<L: Lane>(state: &LaneState<L>) -> L::Mask {
    state.position.z.le(L::lit(GROUND_TOLERANCE)) & state.velocity.z.le(L::zero())
}

/// Puts the lanes of `mask` at rest on the ground: z = 0, velocity and body
/// rates zero, roll and pitch zero with the yaw kept ([`level`], lane by
/// lane: touchdowns are rare). Rotor speeds are untouched.
#[inline]
pub(crate) fn settle<L: PlantLane>(state: &mut LaneState<L>, mask: L::Mask) {
    let zero = L::zero();
    state.position.z = L::select(mask, zero, state.position.z);
    state.velocity = Vec3::select(mask, Vec3::zeros(), state.velocity);
    state.body_rate = Vec3::select(mask, Vec3::zeros(), state.body_rate);
    state.attitude = map_quaternion(&state.attitude, mask, level_quaternion::<L::Scalar>);
}

/// The attitude with roll and pitch removed and the Z-Y-X yaw kept: the
/// rotation about world z that points `x_b` at the horizontal heading of the
/// given attitude. A level attitude is returned unchanged (bit for bit).
pub fn level(attitude: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::new_unchecked(level_quaternion(*attitude.quaternion()))
}

/// [`level`] of a unit quaternion, in `f64` or `f32`.
fn level_quaternion<T: PlantScalar>(q: Quaternion<T>) -> Quaternion<T> {
    let (zero, one, two) = (T::lit(0.0), T::lit(1.0), T::lit(2.0));
    if q.i == zero && q.j == zero {
        return q;
    }
    // Yaw of R_WB = Rz(ψ) Ry(θ) Rx(φ): ψ = atan2(R10, R00).
    let r00 = one - two * (q.j * q.j + q.k * q.k);
    let r10 = two * (q.i * q.j + q.w * q.k);
    let yaw = T::ground_atan2(r10, r00);
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw).into_inner()
}
