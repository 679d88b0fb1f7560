//! The plant's state.

use nalgebra::{UnitQuaternion, Vector3};

/// Z-Y-X Euler angles (ARCHITECTURE.md, "Attitude and Euler angles"), rad.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Euler {
    /// Roll φ about `x_b`, rad, in (-π, π].
    pub roll: f64,
    /// Pitch θ about the once-rotated y axis, rad, in [-π/2, π/2].
    pub pitch: f64,
    /// Yaw ψ about world z, rad, in (-π, π].
    pub yaw: f64,
}

/// The full state of the plant: rigid body plus rotor speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Position of the centre of gravity in the world frame, m.
    pub position: Vector3<f64>,
    /// Velocity of the centre of gravity in the world frame, m/s.
    pub velocity: Vector3<f64>,
    /// Attitude: the rotation from body to world frame.
    pub attitude: UnitQuaternion<f64>,
    /// Body angular rates `[p, q, r]` in the body frame, rad/s.
    pub body_rate: Vector3<f64>,
    /// Rotor speed magnitudes `ω1..ω4`, rad/s (numbering in ARCHITECTURE.md).
    pub rotor_speed: [f64; 4],
}

impl State {
    /// At rest at `position`, level, facing `+x`, rotors stopped.
    pub fn at_rest(position: Vector3<f64>) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            body_rate: Vector3::zeros(),
            rotor_speed: [0.0; 4],
        }
    }

    /// On the ground at the origin, level, rotors stopped.
    pub fn on_ground() -> Self {
        Self::at_rest(Vector3::zeros())
    }

    /// Sets the attitude from Euler angles (rad, Z-Y-X).
    pub fn with_euler(mut self, roll: f64, pitch: f64, yaw: f64) -> Self {
        self.attitude = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
        self
    }

    /// Euler angles of the attitude (rad, Z-Y-X).
    pub fn euler(&self) -> Euler {
        let (roll, pitch, yaw) = self.attitude.euler_angles();
        Euler { roll, pitch, yaw }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.position.iter().all(|v| v.is_finite())
            && self.velocity.iter().all(|v| v.is_finite())
            && self.attitude.coords.iter().all(|v| v.is_finite())
            && self.body_rate.iter().all(|v| v.is_finite())
            && self.rotor_speed.iter().all(|v| v.is_finite())
    }
}

impl Default for State {
    fn default() -> Self {
        Self::on_ground()
    }
}
