//! What the controller and guidance read from the vehicle's sensors.

use crate::Real;

/// The measured (estimated) state of the vehicle, as a flight controller's
/// state estimator would deliver it. Frames and angles are those of
/// ARCHITECTURE.md: world frame z up, Z-Y-X Euler angles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Measurement<T> {
    /// Position of the centre of gravity in the world frame `[x, y, z]`, m.
    pub position: [T; 3],
    /// Velocity in the world frame `[vx, vy, vz]`, m/s.
    pub velocity: [T; 3],
    /// Euler angles `[roll φ, pitch θ, yaw ψ]`, rad (Z-Y-X order).
    pub attitude: [T; 3],
    /// Body angular rates `[p, q, r]` (gyroscope), rad/s.
    pub body_rate: [T; 3],
}

impl<T: Real> Measurement<T> {
    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.velocity)
            .chain(&self.attitude)
            .chain(&self.body_rate)
            .all(|v| v.is_finite())
    }
}
