//! Physical parameters of the plant, their presets and their validation.

use nalgebra::Vector3;

/// Why a parameter set was rejected. Names the field, the value and the rule.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParamError {
    /// A value that must be a finite number is not.
    #[error("parameter `{field}` must be finite, got {value}")]
    NotFinite {
        /// Field name, as in [`Params`].
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value that must be positive (or non-negative) is not.
    #[error("parameter `{field}` must be {rule}, got {value}")]
    OutOfRange {
        /// Field name, as in [`Params`].
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What is allowed, e.g. "positive" or "at least 1".
        rule: &'static str,
    },
    /// Values that are each valid but contradict one another.
    #[error("parameter `{field}` = {value} is inconsistent: {reason}")]
    Inconsistent {
        /// Field name, as in [`Params`].
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What it contradicts.
        reason: &'static str,
    },
    /// A component of a plant state (the initial state of
    /// `Plant::new` or the argument of `Plant::set_state`) is not finite, is
    /// below the ground or is outside the rotor-speed limits.
    #[error("state `{field}` must be {rule}, got {value}")]
    InvalidState {
        /// Field name, as in [`State`](crate::State), e.g. `position.z` or
        /// `rotor_speed[2]`.
        field: &'static str,
        /// The rejected value (in the field's unit).
        value: f64,
        /// What is allowed, e.g. "finite" or "at least 0 (above the ground)".
        rule: &'static str,
    },
}

/// Physical parameters of the quadrotor. SI units; every default says where
/// it comes from. Build with a preset ([`Params::paper`], [`Params::os4`]),
/// change fields, then [`Params::validate`] (done by the plant's constructor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Total mass m, kg. Paper Table 1: 0.65.
    pub mass: f64,
    /// Gravitational acceleration g, m/s². Paper Table 1: 9.8.
    pub gravity: f64,
    /// Arm length l, centre of gravity to rotor axis, m. Paper Table 1: 0.23.
    pub arm_length: f64,
    /// Principal moments of inertia `[Ixx, Iyy, Izz]`, kg·m². Paper Table 1:
    /// 0.0075, 0.007, 0.013 (OS4 publications give Iyy = 0.0075).
    pub inertia: Vector3<f64>,
    /// Rotor inertia J_r (rotor and motor about the spin axis), kg·m².
    /// Paper Table 1: 6e-6 (OS4 publications give 6e-5).
    pub rotor_inertia: f64,
    /// Thrust coefficient b, `f_i = b ω_i²`, N·s². OS4 (the paper's ref. \[4\]):
    /// 3.13e-5.
    pub thrust_coefficient: f64,
    /// Rotor reaction-torque coefficient d, `τ_i = d ω_i²` about the rotor
    /// axis (the paper's drag factor; not the translational
    /// [`drag_coefficient`](Params::drag_coefficient)), N·m·s². OS4: 7.5e-7.
    pub torque_coefficient: f64,
    /// Lowest rotor speed the motors hold, rad/s. Default 0 (motors may stop).
    pub rotor_speed_min: f64,
    /// Highest rotor speed, rad/s. Not given by the paper; the default 400
    /// gives a thrust-to-weight ratio of about 3.1 with Table 1's mass, typical
    /// of small quadrotors (hover needs about 226 rad/s).
    pub rotor_speed_max: f64,
    /// First-order motor time constant, s; 0 means ideal motors (the rotor
    /// speed follows the command at once). Default 0: the paper models none.
    /// With [`motor_time_constant_falling`](Params::motor_time_constant_falling)
    /// set, this is the rising one (command above the rotor speed; Gazebo's
    /// `timeConstantUp`).
    pub motor_time_constant: f64,
    /// Motor time constant while the rotor slows down (command below the
    /// rotor speed; Gazebo's `timeConstantDown`), s. `None` (default): the
    /// same as [`motor_time_constant`](Params::motor_time_constant). Must be
    /// 0 exactly when that one is.
    pub motor_time_constant_falling: Option<f64>,
    /// Translational drag coefficients `[c_x, c_y, c_z]` of the paper's
    /// `½ c A_c ρ v|v|` terms (eq. 5), dimensionless. Not given by the paper;
    /// default 1.0 on each axis (a bluff body), an assumption.
    pub drag_coefficient: Vector3<f64>,
    /// Reference area A_c of the drag terms, m². Not given by the paper;
    /// default 0.02, an assumption for a 0.5 m frame.
    pub drag_area: f64,
    /// Air density ρ, kg/m³. Default 1.225, the ISA sea-level value.
    pub air_density: f64,
    /// Rotor radius R, m, used by the ground-effect model. OS4: 0.15.
    pub rotor_radius: f64,
    /// Whether the Cheeseman-Bennett ground-effect thrust gain applies.
    /// Default true.
    pub ground_effect: bool,
    /// Upper bound of the ground-effect gain, ≥ 1. Default 4/3, the gain at
    /// height R/2, below which the Cheeseman-Bennett formula is not valid.
    pub ground_effect_max_gain: f64,
    /// Rotor drag (H-force) coefficient in the rotor plane, RotorPy's `k_d`,
    /// N·s²/m (N per rad/s of rotor speed per m/s of the rotor's in-plane
    /// airspeed): `H_i = −k_d ω_i u_i` on the x_b and y_b components of the
    /// rotor's local airspeed `u_i` (docs/model.md, "Rotor aerodynamics").
    /// Default 0 (off): the paper models none. Typical 1e-6 (Crazyflie) to
    /// 1e-4 (Hummingbird).
    pub rotor_drag_coefficient: f64,
    /// Induced-inflow coefficient along the rotor axis, RotorPy's `k_z`,
    /// N·s²/m: the axial force `−k_z ω_i u_i,z` (less thrust while the rotor
    /// climbs into its own inflow). Default 0 (off).
    pub rotor_inflow_coefficient: f64,
    /// Translational-lift coefficient, RotorPy's `k_h`, N·s²/m² (N per
    /// (m/s)²): each rotor's thrust gains `k_h (u_i,x² + u_i,y²)` with its
    /// in-plane airspeed. Default 0 (off).
    pub translational_lift_coefficient: f64,
    /// Blade-flapping moment coefficient, RotorPy's `k_flap`, N·s² (N·m per
    /// rad/s per m/s): `M_i = −k_flap ω_i (u_i × z_b)`. Default 0 (off;
    /// RotorPy's own vehicles set 0 too).
    pub flapping_coefficient: f64,
    /// Parasitic (body) drag `[c_Dx, c_Dy, c_Dz]` on body axes, RotorPy's
    /// `c_D*`, N·s²/m² (N per (m/s)²): `D = −|v_b| C_D v_b` with `v_b` the
    /// body-frame airspeed. Default 0 (off); not the world-axis
    /// [`drag_coefficient`](Params::drag_coefficient) drag of the paper (a
    /// preset uses one or the other, docs/vehicles.md).
    pub parasitic_drag: Vector3<f64>,
}

/// The shortest motor lag [`Params::validate`] accepts but 0, s: a lag
/// much faster than the plant step makes RK4 on the motors unstable (the
/// scenario also requires at least half of its plant step).
pub const MIN_MOTOR_TIME_CONSTANT: f64 = 1e-4;

impl Params {
    /// Table 1 of the paper, with b and d from the OS4 vehicle the paper
    /// cites, and the defaults documented on each field for what the paper
    /// does not give. The paper's value of J_r (6e-6 kg·m²) is kept.
    pub fn paper() -> Self {
        Self {
            mass: 0.65,
            gravity: 9.8,
            arm_length: 0.23,
            inertia: Vector3::new(0.0075, 0.007, 0.013),
            rotor_inertia: 6e-6,
            thrust_coefficient: 3.13e-5,
            torque_coefficient: 7.5e-7,
            rotor_speed_min: 0.0,
            rotor_speed_max: 400.0,
            motor_time_constant: 0.0,
            motor_time_constant_falling: None,
            drag_coefficient: Vector3::new(1.0, 1.0, 1.0),
            drag_area: 0.02,
            air_density: 1.225,
            rotor_radius: 0.15,
            ground_effect: true,
            ground_effect_max_gain: 4.0 / 3.0,
            rotor_drag_coefficient: 0.0,
            rotor_inflow_coefficient: 0.0,
            translational_lift_coefficient: 0.0,
            flapping_coefficient: 0.0,
            parasitic_drag: Vector3::new(0.0, 0.0, 0.0),
        }
    }

    /// The OS4 vehicle as its own publications give it (Bouabdallah, 2007):
    /// Table 1 with Iyy = 0.0075 kg·m² and J_r = 6e-5 kg·m².
    pub fn os4() -> Self {
        Self {
            inertia: Vector3::new(0.0075, 0.0075, 0.013),
            rotor_inertia: 6e-5,
            ..Self::paper()
        }
    }

    /// The motor time constant while the rotor slows down, s:
    /// [`motor_time_constant_falling`](Params::motor_time_constant_falling)
    /// or, where that is `None`, [`motor_time_constant`](Params::motor_time_constant).
    #[inline]
    pub fn falling_time_constant(&self) -> f64 {
        match self.motor_time_constant_falling {
            Some(t) => t,
            None => self.motor_time_constant,
        }
    }

    /// Lumped drag gains `½ c A_c ρ` per world axis, N·s²/m²: the drag force
    /// on axis `i` is `-k_i v_i |v_i|` for the air-relative velocity `v`.
    pub fn drag_gain(&self) -> Vector3<f64> {
        self.drag_coefficient * (0.5 * self.drag_area * self.air_density)
    }

    /// Whether any rotor-aerodynamics coefficient (RotorPy's `k_d`, `k_z`,
    /// `k_h`, `k_flap`, `c_D*`) is non-zero: the plant then steps its
    /// aerodynamic model; otherwise the model without them, instruction for
    /// instruction.
    pub fn has_aerodynamics(&self) -> bool {
        let c = self.parasitic_drag;
        self.rotor_drag_coefficient != 0.0
            || self.rotor_inflow_coefficient != 0.0
            || self.translational_lift_coefficient != 0.0
            || self.flapping_coefficient != 0.0
            || c.x != 0.0
            || c.y != 0.0
            || c.z != 0.0
    }

    /// Rotor speed at which the four rotors together carry the weight,
    /// `sqrt(m g / 4 b)`, rad/s (out of ground effect).
    pub fn hover_rotor_speed(&self) -> f64 {
        libm::sqrt(self.mass * self.gravity / (4.0 * self.thrust_coefficient))
    }

    /// The physically sane range of each field, beyond its sign: a value
    /// outside it (a wind tunnel of 1e308 kg/m³, a motor lag of 1e-308 s)
    /// overflows the state within a step. Each is `(field, value, lowest,
    /// highest, what is allowed)`, wide enough for any multicopter from a
    /// gram to ten tonnes, so that together they keep every term of one
    /// step finite.
    fn sane_ranges(&self) -> [(&'static str, f64, f64, f64, &'static str); 27] {
        let i = self.inertia;
        let c = self.drag_coefficient;
        let cd = self.parasitic_drag;
        const ROTOR_AERO: &str = "from 0 to 1 N·s²/m (RotorPy's vehicles: 1e-6 to 1e-4)";
        const PARASITIC: &str = "from 0 to 100 N·s²/m² (RotorPy's Hummingbird: 0.005 to 0.01)";
        const INERTIA: &str = "from 1e-9 to 1e6 kg·m²";
        const DRAG: &str = "from 0 to 10 (a bluff body is about 1)";
        [
            ("mass", self.mass, 1e-3, 1e4, "from 0.001 kg to 10000 kg"),
            (
                "gravity",
                self.gravity,
                0.0,
                100.0,
                "at most 100 m/s² (Earth's is 9.8)",
            ),
            (
                "arm_length",
                self.arm_length,
                1e-3,
                100.0,
                "from 0.001 m to 100 m",
            ),
            ("inertia.x", i.x, 1e-9, 1e6, INERTIA),
            ("inertia.y", i.y, 1e-9, 1e6, INERTIA),
            ("inertia.z", i.z, 1e-9, 1e6, INERTIA),
            (
                "rotor_inertia",
                self.rotor_inertia,
                0.0,
                1.0,
                "from 0 to 1 kg·m²",
            ),
            (
                "thrust_coefficient",
                self.thrust_coefficient,
                0.0,
                1.0,
                "at most 1 N·s²",
            ),
            (
                "torque_coefficient",
                self.torque_coefficient,
                0.0,
                1.0,
                "at most 1 N·m·s²",
            ),
            (
                "rotor_speed_min",
                self.rotor_speed_min,
                0.0,
                1e5,
                "from 0 to 1e5 rad/s",
            ),
            (
                "rotor_speed_max",
                self.rotor_speed_max,
                0.0,
                1e5,
                "at most 1e5 rad/s (about 1 million rpm)",
            ),
            ("drag_coefficient.x", c.x, 0.0, 10.0, DRAG),
            ("drag_coefficient.y", c.y, 0.0, 10.0, DRAG),
            ("drag_coefficient.z", c.z, 0.0, 10.0, DRAG),
            ("drag_area", self.drag_area, 0.0, 100.0, "from 0 to 100 m²"),
            (
                "air_density",
                self.air_density,
                0.0,
                100.0,
                "from 0 to 100 kg/m³ (air at sea level is 1.225)",
            ),
            (
                "rotor_radius",
                self.rotor_radius,
                1e-3,
                100.0,
                "from 0.001 m to 100 m",
            ),
            (
                "ground_effect_max_gain",
                self.ground_effect_max_gain,
                1.0,
                10.0,
                "from 1 to 10 (the Cheeseman-Bennett gain at R/2 is 4/3)",
            ),
            (
                "motor_time_constant",
                self.motor_time_constant,
                0.0,
                100.0,
                "0 (ideal motors) or from 1e-4 s to 100 s",
            ),
            (
                "motor_time_constant_falling",
                self.falling_time_constant(),
                0.0,
                100.0,
                "0 (ideal motors) or from 1e-4 s to 100 s",
            ),
            (
                "rotor_drag_coefficient",
                self.rotor_drag_coefficient,
                0.0,
                1.0,
                ROTOR_AERO,
            ),
            (
                "rotor_inflow_coefficient",
                self.rotor_inflow_coefficient,
                0.0,
                1.0,
                ROTOR_AERO,
            ),
            (
                "translational_lift_coefficient",
                self.translational_lift_coefficient,
                0.0,
                1.0,
                "from 0 to 1 N·s²/m² (RotorPy's Hummingbird: 3.39e-3)",
            ),
            (
                "flapping_coefficient",
                self.flapping_coefficient,
                0.0,
                1.0,
                "from 0 to 1 N·s²",
            ),
            ("parasitic_drag.x", cd.x, 0.0, 100.0, PARASITIC),
            ("parasitic_drag.y", cd.y, 0.0, 100.0, PARASITIC),
            ("parasitic_drag.z", cd.z, 0.0, 100.0, PARASITIC),
        ]
    }

    /// Checks every field: finite, of the right sign, within its physically
    /// sane range, and consistent with the others.
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = [
            ("mass", self.mass),
            ("gravity", self.gravity),
            ("arm_length", self.arm_length),
            ("inertia.x", self.inertia.x),
            ("inertia.y", self.inertia.y),
            ("inertia.z", self.inertia.z),
            ("thrust_coefficient", self.thrust_coefficient),
            ("torque_coefficient", self.torque_coefficient),
            ("rotor_speed_max", self.rotor_speed_max),
            ("rotor_radius", self.rotor_radius),
        ];
        let non_negative = [
            ("rotor_inertia", self.rotor_inertia),
            ("rotor_speed_min", self.rotor_speed_min),
            ("motor_time_constant", self.motor_time_constant),
            ("motor_time_constant_falling", self.falling_time_constant()),
            ("drag_coefficient.x", self.drag_coefficient.x),
            ("drag_coefficient.y", self.drag_coefficient.y),
            ("drag_coefficient.z", self.drag_coefficient.z),
            ("drag_area", self.drag_area),
            ("air_density", self.air_density),
            ("rotor_drag_coefficient", self.rotor_drag_coefficient),
            ("rotor_inflow_coefficient", self.rotor_inflow_coefficient),
            (
                "translational_lift_coefficient",
                self.translational_lift_coefficient,
            ),
            ("flapping_coefficient", self.flapping_coefficient),
            ("parasitic_drag.x", self.parasitic_drag.x),
            ("parasitic_drag.y", self.parasitic_drag.y),
            ("parasitic_drag.z", self.parasitic_drag.z),
        ];
        for (field, value) in positive.iter().chain(&non_negative).copied() {
            if !value.is_finite() {
                return Err(ParamError::NotFinite { field, value });
            }
        }
        if !self.ground_effect_max_gain.is_finite() {
            return Err(ParamError::NotFinite {
                field: "ground_effect_max_gain",
                value: self.ground_effect_max_gain,
            });
        }
        for (field, value) in positive {
            if value <= 0.0 {
                return Err(ParamError::OutOfRange {
                    field,
                    value,
                    rule: "positive",
                });
            }
        }
        for (field, value) in non_negative {
            if value < 0.0 {
                return Err(ParamError::OutOfRange {
                    field,
                    value,
                    rule: "non-negative",
                });
            }
        }
        if self.ground_effect_max_gain < 1.0 {
            return Err(ParamError::OutOfRange {
                field: "ground_effect_max_gain",
                value: self.ground_effect_max_gain,
                rule: "at least 1",
            });
        }
        for (field, value, low, high, rule) in self.sane_ranges() {
            if !(low..=high).contains(&value) {
                return Err(ParamError::OutOfRange { field, value, rule });
            }
        }
        for (field, tau) in [
            ("motor_time_constant", self.motor_time_constant),
            ("motor_time_constant_falling", self.falling_time_constant()),
        ] {
            if tau != 0.0 && !(MIN_MOTOR_TIME_CONSTANT..=100.0).contains(&tau) {
                return Err(ParamError::OutOfRange {
                    field,
                    value: tau,
                    rule: "0 (ideal motors) or from 1e-4 s to 100 s (real motors take 10 to 100 ms)",
                });
            }
        }
        if (self.motor_time_constant == 0.0) != (self.falling_time_constant() == 0.0) {
            return Err(ParamError::Inconsistent {
                field: "motor_time_constant_falling",
                value: self.falling_time_constant(),
                reason: "must be 0 (ideal motors) exactly when motor_time_constant is",
            });
        }
        if self.rotor_speed_min >= self.rotor_speed_max {
            return Err(ParamError::Inconsistent {
                field: "rotor_speed_min",
                value: self.rotor_speed_min,
                reason: "must be below rotor_speed_max",
            });
        }
        if self.hover_rotor_speed() <= self.rotor_speed_min {
            return Err(ParamError::Inconsistent {
                field: "rotor_speed_min",
                value: self.rotor_speed_min,
                reason: "is at or above the hover rotor speed sqrt(m g / 4 b): the vehicle cannot descend",
            });
        }
        let max_thrust =
            4.0 * self.thrust_coefficient * self.rotor_speed_max * self.rotor_speed_max;
        if max_thrust <= self.mass * self.gravity {
            return Err(ParamError::Inconsistent {
                field: "rotor_speed_max",
                value: self.rotor_speed_max,
                reason: "four rotors at this speed cannot lift the vehicle (4 b ω_max² ≤ m g)",
            });
        }
        let i = self.inertia;
        for (field, value, others) in [
            ("inertia.x", i.x, i.y + i.z),
            ("inertia.y", i.y, i.x + i.z),
            ("inertia.z", i.z, i.x + i.y),
        ] {
            if value > others {
                return Err(ParamError::Inconsistent {
                    field,
                    value,
                    reason: "a principal moment of inertia cannot exceed the sum of the other two",
                });
            }
        }
        Ok(())
    }
}

impl Default for Params {
    fn default() -> Self {
        Self::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid() {
        Params::paper().validate().unwrap();
        Params::os4().validate().unwrap();
    }

    #[test]
    fn negative_mass_is_rejected_by_name() {
        let p = Params {
            mass: -1.0,
            ..Params::paper()
        };
        let e = p.validate().unwrap_err();
        assert_eq!(
            e,
            ParamError::OutOfRange {
                field: "mass",
                value: -1.0,
                rule: "positive"
            }
        );
        assert_eq!(e.to_string(), "parameter `mass` must be positive, got -1");
    }

    #[test]
    fn nan_is_rejected_by_name() {
        let p = Params {
            drag_area: f64::NAN,
            ..Params::paper()
        };
        assert!(matches!(
            p.validate(),
            Err(ParamError::NotFinite {
                field: "drag_area",
                ..
            })
        ));
    }

    /// Issue 28, item 9: values that overflow the state in one step (an
    /// air density of 1e308, a motor lag of 1e-308 s, a mass of 1e-308 kg)
    /// are refused by name with their range; every sane value is accepted.
    #[test]
    fn values_that_overflow_a_step_are_refused_with_their_range() {
        type Set = fn(&mut Params, f64);
        let fields: [(&str, Set); 8] = [
            ("air_density", |p, v| p.air_density = v),
            ("motor_time_constant", |p, v| p.motor_time_constant = v),
            ("mass", |p, v| p.mass = v),
            ("drag_area", |p, v| p.drag_area = v),
            ("drag_coefficient.y", |p, v| p.drag_coefficient.y = v),
            ("ground_effect_max_gain", |p, v| {
                p.ground_effect_max_gain = v
            }),
            ("gravity", |p, v| p.gravity = v),
            ("rotor_speed_max", |p, v| p.rotor_speed_max = v),
        ];
        for (field, set) in fields {
            for v in [1e308, 1e30] {
                let mut p = Params::paper();
                set(&mut p, v);
                match p.validate() {
                    Err(ParamError::OutOfRange { field: f, rule, .. }) => {
                        assert_eq!(f, field, "{v}");
                        assert!(rule.contains(" to ") || rule.contains("at most"), "{rule}");
                    }
                    other => panic!("{field} = {v}: {other:?}"),
                }
            }
        }
        for (field, set) in [fields[0], fields[1], fields[2]] {
            let mut p = Params::paper();
            set(&mut p, 1e-308);
            let refused = p.validate();
            if field == "air_density" {
                // A near-vacuum is sane.
                assert_eq!(refused, Ok(()));
            } else {
                assert!(
                    matches!(refused, Err(ParamError::OutOfRange { field: f, .. }) if f == field),
                    "{field}: {refused:?}"
                );
            }
        }
        let mut p = Params::paper();
        p.motor_time_constant = 0.02;
        p.air_density = 0.5;
        p.mass = 2.0;
        p.rotor_speed_max = 1000.0;
        assert_eq!(p.validate(), Ok(()));
    }

    /// Issue 27: the rotor aerodynamics' coefficients are refused by name
    /// when negative, not finite or beyond their sane range; all zero (the
    /// presets' default) is no aerodynamics at all.
    #[test]
    fn aerodynamic_coefficients_out_of_range_are_refused_by_name() {
        type Set = fn(&mut Params, f64);
        let fields: [(&str, Set); 7] = [
            ("rotor_drag_coefficient", |p, v| {
                p.rotor_drag_coefficient = v
            }),
            ("rotor_inflow_coefficient", |p, v| {
                p.rotor_inflow_coefficient = v
            }),
            ("translational_lift_coefficient", |p, v| {
                p.translational_lift_coefficient = v
            }),
            ("flapping_coefficient", |p, v| p.flapping_coefficient = v),
            ("parasitic_drag.x", |p, v| p.parasitic_drag.x = v),
            ("parasitic_drag.y", |p, v| p.parasitic_drag.y = v),
            ("parasitic_drag.z", |p, v| p.parasitic_drag.z = v),
        ];
        assert!(!Params::paper().has_aerodynamics());
        for (field, set) in fields {
            for (v, rule) in [(-1e-6, "non-negative"), (1e30, " to ")] {
                let mut p = Params::paper();
                set(&mut p, v);
                match p.validate() {
                    Err(ParamError::OutOfRange {
                        field: f, rule: r, ..
                    }) => {
                        assert_eq!(f, field, "{v}");
                        assert!(r.contains(rule), "{field} = {v}: {r}");
                    }
                    other => panic!("{field} = {v}: {other:?}"),
                }
            }
            let mut p = Params::paper();
            set(&mut p, f64::NAN);
            assert!(
                matches!(p.validate(), Err(ParamError::NotFinite { field: f, .. }) if f == field),
                "{field}"
            );
            let mut p = Params::paper();
            set(&mut p, 1e-4);
            assert_eq!(p.validate(), Ok(()), "{field}");
            assert!(p.has_aerodynamics(), "{field}");
        }
    }

    #[test]
    fn rotors_that_cannot_lift_are_rejected() {
        // Hover needs about 226 rad/s with Table 1's mass.
        let p = Params {
            rotor_speed_max: 200.0,
            ..Params::paper()
        };
        assert!(matches!(
            p.validate(),
            Err(ParamError::Inconsistent {
                field: "rotor_speed_max",
                ..
            })
        ));
    }

    #[test]
    fn inertia_violating_triangle_inequality_is_rejected() {
        let p = Params {
            inertia: Vector3::new(0.001, 0.001, 0.013),
            ..Params::paper()
        };
        assert!(matches!(
            p.validate(),
            Err(ParamError::Inconsistent {
                field: "inertia.z",
                ..
            })
        ));
    }

    #[test]
    fn hover_speed_matches_closed_form() {
        let p = Params::paper();
        let w = p.hover_rotor_speed();
        assert!((4.0 * p.thrust_coefficient * w * w - p.mass * p.gravity).abs() < 1e-12);
    }
}
