//! What a flight controller's inner update produces: the rotor speed
//! commands and what they mean.

use crate::Status;

/// One inner update's result, the same for every controller.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Command<T> {
    /// Rotor speed commands ω1..ω4, rad/s, within the controller's model
    /// limits (rotors numbered as in ARCHITECTURE.md).
    pub rotor_speed: [T; 4],
    /// `[U1 N, τφ N·m, τθ N·m, τψ N·m]` these rotor commands produce by the
    /// controller's model (eq. (8) with ARCHITECTURE.md's signs, see
    /// [`crate::allocation::wrench`]): the demand after the rotor limits.
    pub u: [T; 4],
    /// The attitude the controller was steering to, Z-Y-X Euler angles
    /// `[φ_d, θ_d, ψ_d]`, rad (zero with the motors off).
    pub attitude_reference: [T; 3],
    /// Saturation and fault flags.
    pub status: Status,
}
