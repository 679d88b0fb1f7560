//! External disturbance forces and torques applied in time windows.

use nalgebra::Vector3;

/// A force and torque that act on the vehicle while `start ≤ t < end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbance {
    /// Start time, s.
    pub start: f64,
    /// End time, s (> start).
    pub end: f64,
    /// Force in the world frame (the paper's `d_x, d_y, d_z`), N.
    pub force: Vector3<f64>,
    /// Torque in the body frame (the paper's `d_φ, d_θ, d_ψ`), N·m.
    pub torque: Vector3<f64>,
}

impl Disturbance {
    /// True while the window is open at time `t`, s.
    #[inline]
    pub fn is_active(&self, t: f64) -> bool {
        self.start <= t && t < self.end
    }
}

/// The sum of the force (world, N) and torque (body, N·m) of every
/// disturbance active at `t`.
#[inline]
pub fn total(disturbances: &[Disturbance], t: f64) -> (Vector3<f64>, Vector3<f64>) {
    disturbances
        .iter()
        .filter(|d| d.is_active(t))
        .fold((Vector3::zeros(), Vector3::zeros()), |(f, m), d| {
            (f + d.force, m + d.torque)
        })
}
