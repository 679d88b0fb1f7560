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
// NOTE: `repr(C)`: the plant steps it in place as its lanes' type
// (`lanes.rs` asserts the two layouts equal).
#[repr(C)]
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
    ///
    /// Checked after every step, so without branches: `v * 0` is ±0 for a
    /// finite `v` and NaN for an infinite or NaN one, and the sum of those
    /// is zero exactly when all of them are (no overflow is possible).
    #[inline]
    pub fn is_finite(&self) -> bool {
        let zeros = |v: &[f64]| v.iter().fold(0.0, |acc, x| acc + x * 0.0);
        let sum = zeros(self.position.as_slice())
            + zeros(self.velocity.as_slice())
            + zeros(self.attitude.coords.as_slice())
            + zeros(self.body_rate.as_slice())
            + zeros(&self.rotor_speed);
        sum == 0.0
    }
}

impl Default for State {
    fn default() -> Self {
        Self::on_ground()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_finite_finds_any_non_finite_component() {
        let s = State::at_rest(Vector3::new(1.0, -2.0, 3.0)).with_euler(0.1, -0.2, 3.0);
        assert!(s.is_finite());
        let big = State {
            velocity: Vector3::new(f64::MAX, -f64::MAX, f64::MAX),
            ..s
        };
        assert!(big.is_finite(), "large finite values are finite");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for i in 0..17 {
                let mut t = s;
                match i {
                    0..=2 => t.position[i] = bad,
                    3..=5 => t.velocity[i - 3] = bad,
                    6..=9 => {
                        let mut c = t.attitude.coords;
                        c[i - 6] = bad;
                        t.attitude = UnitQuaternion::new_unchecked(nalgebra::Quaternion::from(c));
                    }
                    10..=12 => t.body_rate[i - 10] = bad,
                    _ => t.rotor_speed[i - 13] = bad,
                }
                assert!(!t.is_finite(), "component {i} = {bad}");
            }
        }
    }
}
