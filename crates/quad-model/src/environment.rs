//! Exogenous inputs of one plant step: wind and disturbances.

use nalgebra::Vector3;

/// What acts on the vehicle besides its rotors and gravity. Sampled at the
/// start of a plant step and held constant over it (zero-order hold, like the
/// rotor command).
#[derive(Clone, Copy, Debug, PartialEq)]
// NOTE: `repr(C)`: the plant steps it in place as its lanes' type
// (`lanes.rs` asserts the two layouts equal).
#[repr(C)]
pub struct Environment {
    /// Wind velocity in the world frame, m/s. Aerodynamic drag acts on the
    /// velocity of the vehicle relative to this air.
    pub wind: Vector3<f64>,
    /// External disturbance force in the world frame (the paper's
    /// `d_x, d_y, d_z`), N.
    pub force: Vector3<f64>,
    /// External disturbance torque in the body frame (the paper's
    /// `d_φ, d_θ, d_ψ`), N·m.
    pub torque: Vector3<f64>,
}

impl Environment {
    /// Still air, no disturbance.
    pub const CALM: Self = Self {
        wind: Vector3::new(0.0, 0.0, 0.0),
        force: Vector3::new(0.0, 0.0, 0.0),
        torque: Vector3::new(0.0, 0.0, 0.0),
    };
}

impl Default for Environment {
    fn default() -> Self {
        Self::CALM
    }
}
