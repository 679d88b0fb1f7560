//! The controller's own model of the vehicle: what every flight controller
//! knows of the airframe (mass, inertia, arm, rotor coefficients and
//! limits), and its validation.
//!
//! The model is the *controller's*. It may differ from the plant's
//! parameters: that is the model uncertainty a robust controller is meant to
//! reject. Names and units are those of quad-model's `Params` (one name per
//! physical quantity in every crate).

use core::fmt;

use crate::Real;

/// The controller's model of the vehicle (eqs. (8), (9), (14) of the paper).
///
/// Defaults ([`ModelParams::paper`]) are Table 1 of the paper, with the thrust
/// and torque coefficients of Bouabdallah's OS4 (the vehicle Table 1 is
/// "adopted from", see ERRATA.md).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ModelParams<T> {
    /// Total mass m, kg (0.65 kg, Table 1). Typical range 0.1..10 kg.
    pub mass: T,
    /// Gravitational acceleration g, m/s² (9.8 m/s², Table 1).
    pub gravity: T,
    /// Arm length l, centre of gravity to rotor axis, m (0.23 m, Table 1).
    pub arm_length: T,
    /// Roll moment of inertia Ixx, kg·m² (0.0075 kg·m², Table 1).
    pub ixx: T,
    /// Pitch moment of inertia Iyy, kg·m² (0.007 kg·m², Table 1).
    pub iyy: T,
    /// Yaw moment of inertia Izz, kg·m² (0.013 kg·m², Table 1).
    pub izz: T,
    /// Rotor (propeller + motor) moment of inertia J_r, kg·m² (6e-6 kg·m²,
    /// Table 1). Zero switches the gyroscopic compensation off.
    pub rotor_inertia: T,
    /// Thrust coefficient b, N·s² (f_i = b ω_i²; 3.13e-5 N·s², OS4).
    pub thrust_coefficient: T,
    /// Rotor reaction-torque coefficient d, N·m·s² (τ_i = d ω_i² about the
    /// rotor axis; 7.5e-7 N·m·s², OS4). The paper calls it the drag factor.
    pub torque_coefficient: T,
    /// Lowest rotor speed the controller commands, rad/s (0 rad/s).
    pub rotor_speed_min: T,
    /// Highest rotor speed the controller commands, rad/s (400 rad/s).
    pub rotor_speed_max: T,
}

impl<T: Real> ModelParams<T> {
    /// Table 1 of the paper, b and d of OS4, rotor speed 0..400 rad/s.
    pub fn paper() -> Self {
        Self {
            mass: T::lit(0.65),
            gravity: T::lit(9.8),
            arm_length: T::lit(0.23),
            ixx: T::lit(0.0075),
            iyy: T::lit(0.007),
            izz: T::lit(0.013),
            rotor_inertia: T::lit(6e-6),
            thrust_coefficient: T::lit(3.13e-5),
            torque_coefficient: T::lit(7.5e-7),
            rotor_speed_min: T::lit(0.0),
            rotor_speed_max: T::lit(400.0),
        }
    }

    /// Thrust that balances gravity, m g, N.
    pub fn hover_thrust(&self) -> T {
        self.mass * self.gravity
    }

    /// Rotor speed at which four rotors carry the weight, sqrt(m g / 4 b),
    /// rad/s.
    pub fn hover_rotor_speed(&self) -> T {
        (self.hover_thrust() / (T::lit(4.0) * self.thrust_coefficient)).fsqrt()
    }

    /// Largest collective thrust, 4 b ω_max², N.
    pub fn max_thrust(&self) -> T {
        T::lit(4.0) * self.thrust_coefficient * self.rotor_speed_max * self.rotor_speed_max
    }

    /// Smallest collective thrust, 4 b ω_min², N.
    pub fn min_thrust(&self) -> T {
        T::lit(4.0) * self.thrust_coefficient * self.rotor_speed_min * self.rotor_speed_min
    }

    /// Checks every field; the first offending one is named in the error
    /// (by its field name, e.g. `mass`, `ixx`).
    pub fn validate(&self) -> Result<(), ModelError> {
        positive("mass", self.mass)?;
        positive("gravity", self.gravity)?;
        positive("arm_length", self.arm_length)?;
        positive("ixx", self.ixx)?;
        positive("iyy", self.iyy)?;
        positive("izz", self.izz)?;
        non_negative("rotor_inertia", self.rotor_inertia)?;
        positive("thrust_coefficient", self.thrust_coefficient)?;
        positive("torque_coefficient", self.torque_coefficient)?;
        non_negative("rotor_speed_min", self.rotor_speed_min)?;
        positive("rotor_speed_max", self.rotor_speed_max)?;
        if self.rotor_speed_min >= self.rotor_speed_max {
            return Err(ModelError::RotorSpeedRange {
                min: self.rotor_speed_min.to_f64_lossy(),
                max: self.rotor_speed_max.to_f64_lossy(),
            });
        }
        if self.max_thrust() <= self.hover_thrust() {
            return Err(ModelError::CannotHover {
                max_thrust: self.max_thrust().to_f64_lossy(),
                hover_thrust: self.hover_thrust().to_f64_lossy(),
            });
        }
        Ok(())
    }
}

impl<T: Real> Default for ModelParams<T> {
    fn default() -> Self {
        Self::paper()
    }
}

/// Why a [`ModelParams`] was rejected. Every variant names the field.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter that must be positive and finite is not.
    NotPositive {
        /// The field, e.g. `mass`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter that must be non-negative and finite is not.
    Negative {
        /// The field, e.g. `rotor_inertia`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// `rotor_speed_min` is not below `rotor_speed_max`.
    RotorSpeedRange {
        /// `rotor_speed_min`, rad/s.
        min: f64,
        /// `rotor_speed_max`, rad/s.
        max: f64,
    },
    /// Four rotors at full speed cannot lift the model's weight.
    CannotHover {
        /// 4 b ω_max², N.
        max_thrust: f64,
        /// m g, N.
        hover_thrust: f64,
    },
}

impl ModelError {
    /// The field the error is about (`rotor_speed_min` for the range,
    /// `rotor_speed_max` for a vehicle that cannot hover).
    pub fn field(&self) -> &'static str {
        match *self {
            Self::NotPositive { field, .. } | Self::Negative { field, .. } => field,
            Self::RotorSpeedRange { .. } => "rotor_speed_min",
            Self::CannotHover { .. } => "rotor_speed_max",
        }
    }

    /// The offending value, in the field's unit (NaN when the error is not
    /// about one value).
    pub fn value(&self) -> f64 {
        match *self {
            Self::NotPositive { value, .. } | Self::Negative { value, .. } => value,
            Self::RotorSpeedRange { min, .. } => min,
            Self::CannotHover { .. } => f64::NAN,
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NotPositive { field, value } => {
                write!(
                    f,
                    "`model.{field}` must be positive and finite, got {value}"
                )
            }
            Self::Negative { field, value } => {
                write!(
                    f,
                    "`model.{field}` must be non-negative and finite, got {value}"
                )
            }
            Self::RotorSpeedRange { min, max } => write!(
                f,
                "`model.rotor_speed_min` ({min} rad/s) must be below `model.rotor_speed_max` ({max} rad/s)"
            ),
            Self::CannotHover {
                max_thrust,
                hover_thrust,
            } => write!(
                f,
                "`model.rotor_speed_max` too low: maximum thrust {max_thrust} N does not exceed the weight {hover_thrust} N"
            ),
        }
    }
}

impl core::error::Error for ModelError {}

fn positive<T: Real>(field: &'static str, value: T) -> Result<(), ModelError> {
    if value.is_finite() && value > T::zero() {
        Ok(())
    } else {
        Err(ModelError::NotPositive {
            field,
            value: value.to_f64_lossy(),
        })
    }
}

fn non_negative<T: Real>(field: &'static str, value: T) -> Result<(), ModelError> {
    if value.is_finite() && value >= T::zero() {
        Ok(())
    } else {
        Err(ModelError::Negative {
            field,
            value: value.to_f64_lossy(),
        })
    }
}

#[cfg(test)]
mod tests {
    //! Validation names the first bad field; the paper's model flies.

    use super::*;

    #[test]
    fn paper_model_is_valid_and_hovers_at_225_6_rad_per_s() {
        let m = ModelParams::<f64>::paper();
        assert_eq!(m.validate(), Ok(()));
        let w = m.hover_rotor_speed();
        // 4 b w² = m g.
        assert!((4.0 * 3.13e-5 * w * w - 0.65 * 9.8).abs() < 1e-12);
        assert!((w - 225.6).abs() < 0.05, "{w}");
    }

    #[test]
    fn each_rule_names_its_field() {
        let bad = |f: fn(&mut ModelParams<f64>)| {
            let mut m = ModelParams::paper();
            f(&mut m);
            m.validate().unwrap_err()
        };
        assert_eq!(bad(|m| m.mass = -1.0).field(), "mass");
        assert_eq!(bad(|m| m.izz = f64::NAN).field(), "izz");
        assert_eq!(bad(|m| m.rotor_inertia = -1e-6).field(), "rotor_inertia");
        assert_eq!(
            bad(|m| m.torque_coefficient = 0.0).field(),
            "torque_coefficient"
        );
        assert!(matches!(
            bad(|m| m.rotor_speed_min = 500.0),
            ModelError::RotorSpeedRange { .. }
        ));
        // 4 b w² = 4 · 3.13e-5 · 200² = 5.0 N < m g = 6.37 N.
        assert!(matches!(
            bad(|m| m.rotor_speed_max = 200.0),
            ModelError::CannotHover { .. }
        ));
    }
}
