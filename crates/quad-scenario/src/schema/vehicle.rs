//! `[vehicle]`: the plant's parameters, a preset and overrides (names and
//! units of quad-model's `Params`).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A named parameter set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum VehiclePreset {
    /// Table 1 of the paper with b, d of the OS4 (quad-model `Params::paper`).
    #[default]
    Paper,
    /// The OS4 as its own publications give it (Iyy = 0.0075, Jr = 6e-5).
    Os4,
}

/// `[vehicle]`: the plant's parameters: a preset, then any overrides; an
/// absent key keeps the preset's value (quad-model's `Params::paper` and
/// `Params::os4`, their values and sources on each field).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// `"paper"` (default) or `"os4"`.
    #[serde(default)]
    pub preset: VehiclePreset,
    /// Mass, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub mass: Option<f64>,
    /// Gravity, m/s².
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub gravity: Option<f64>,
    /// Arm length, m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub arm_length: Option<f64>,
    /// `[Ixx, Iyy, Izz]`, kg·m².
    #[schemars(extend("items" = {"type": "number", "format": "double", "exclusiveMinimum": 0}))]
    pub inertia: Option<[f64; 3]>,
    /// Rotor inertia J_r, kg·m².
    #[schemars(range(min = 0))]
    pub rotor_inertia: Option<f64>,
    /// Thrust coefficient b, N·s² (thrust b ω² per rotor).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub thrust_coefficient: Option<f64>,
    /// Rotor reaction-torque coefficient d, N·m·s² (torque d ω² per rotor
    /// about its axis; not the translational `drag_coefficient`).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub torque_coefficient: Option<f64>,
    /// Lowest rotor speed, rad/s.
    #[schemars(range(min = 0))]
    pub rotor_speed_min: Option<f64>,
    /// Highest rotor speed, rad/s.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub rotor_speed_max: Option<f64>,
    /// Motor time constant, s (0 = ideal).
    #[schemars(range(min = 0))]
    pub motor_time_constant: Option<f64>,
    /// Translational drag coefficients `[c_x, c_y, c_z]`, dimensionless.
    #[schemars(inner(range(min = 0)))]
    pub drag_coefficient: Option<[f64; 3]>,
    /// Drag reference area A_c, m².
    #[schemars(range(min = 0))]
    pub drag_area: Option<f64>,
    /// Air density, kg/m³.
    #[schemars(range(min = 0))]
    pub air_density: Option<f64>,
    /// Rotor radius, m (ground effect).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub rotor_radius: Option<f64>,
    /// Ground-effect thrust gain on or off.
    pub ground_effect: Option<bool>,
    /// Upper bound of the ground-effect gain, ≥ 1.
    #[schemars(range(min = 1))]
    pub ground_effect_max_gain: Option<f64>,
}
