//! A power-law wind shear: a horizontal wind whose speed grows with height,
//! `v(z) = v_ref (z / z_ref)^α` for z > 0 (none at or below the ground);
//! docs/extending.md's wind-model fixture.

use nalgebra::Vector3;

use super::{WindError, check_finite, check_positive};

/// A power-law shear.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShearConfig {
    /// The horizontal wind at `height`, world frame, m/s (z ignored).
    pub reference: Vector3<f64>,
    /// The height of `reference`, m (> 0).
    pub height: f64,
    /// The exponent α, in [0, 1] (1/7 over open ground).
    pub exponent: f64,
}

impl ShearConfig {
    /// Checks every field; errors name `shear.<field>`.
    pub fn validate(&self) -> Result<(), WindError> {
        check_finite("shear.reference.x", self.reference.x)?;
        check_finite("shear.reference.y", self.reference.y)?;
        check_positive("shear.height", self.height)?;
        if !(0.0..=1.0).contains(&self.exponent) {
            return Err(WindError::OutOfRange {
                field: "shear.exponent",
                value: self.exponent,
                rule: "in [0, 1]",
            });
        }
        Ok(())
    }

    /// The wind at height `z`, m.
    #[inline]
    pub fn velocity(&self, z: f64) -> Vector3<f64> {
        if z <= 0.0 {
            return Vector3::zeros();
        }
        let k = (z / self.height).powf(self.exponent);
        Vector3::new(self.reference.x * k, self.reference.y * k, 0.0)
    }
}
