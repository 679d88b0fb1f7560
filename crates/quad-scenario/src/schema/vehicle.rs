//! `[vehicle]`: the plant's parameters, a preset and overrides (names and
//! units of quad-model's `Params`).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The name of a vehicle of the library (`crate::vehicles`, one file per
/// preset under `crates/quad-scenario/presets/`); checked against the
/// library when the scenario is validated (an unknown name lists the known
/// ones, with a did-you-mean).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct VehiclePreset(pub String);

impl Default for VehiclePreset {
    fn default() -> Self {
        Self(crate::vehicles::DEFAULT.to_string())
    }
}

impl VehiclePreset {
    /// The name, as written.
    pub fn name(&self) -> &str {
        &self.0
    }
}

impl JsonSchema for VehiclePreset {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "VehiclePreset".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let one_of: Vec<serde_json::Value> = crate::vehicles::presets()
            .iter()
            .map(|p| {
                serde_json::json!({
                    "const": p.name,
                    "description": p.summary,
                    "type": "string",
                })
            })
            .collect();
        schemars::json_schema!({
            "description": "A vehicle of the library (docs/vehicles.md).",
            "oneOf": one_of,
        })
    }
}

/// `[vehicle]`: the plant's parameters: a preset of the vehicle library
/// (docs/vehicles.md, every value with its source), then any overrides; an
/// absent key keeps the preset's value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// A vehicle of the library: `"paper"` (default; Table 1 of the paper),
    /// `"os4"`, `"crazyflie-2.1"`, `"crazyflie-2.1-brushless"`,
    /// `"hummingbird"`, `"x500"` (`quad presets` lists them).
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
    /// Motor time constant, s (0 = ideal); rising and falling alike
    /// unless `motor_time_constant_falling` is set (setting this key alone
    /// makes the motors symmetric).
    #[schemars(range(min = 0))]
    pub motor_time_constant: Option<f64>,
    /// Motor time constant while the rotor slows down, s (Gazebo's
    /// `timeConstantDown`); 0 exactly when `motor_time_constant` is.
    #[schemars(range(min = 0))]
    pub motor_time_constant_falling: Option<f64>,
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
    /// Rotor drag (H-force) coefficient in the rotor plane, RotorPy's
    /// `k_d`, N·s²/m (N per rad/s of rotor speed per m/s of the rotor's
    /// in-plane airspeed); 0 = off (docs/model.md, "Rotor aerodynamics").
    #[schemars(range(min = 0))]
    pub rotor_drag_coefficient: Option<f64>,
    /// Induced-inflow coefficient along the rotor axis, RotorPy's `k_z`,
    /// N·s²/m (axial force per rad/s per m/s of axial airspeed); 0 = off.
    #[schemars(range(min = 0))]
    pub rotor_inflow_coefficient: Option<f64>,
    /// Translational-lift coefficient, RotorPy's `k_h`, N·s²/m² (thrust
    /// per (m/s)² of in-plane airspeed, per rotor); 0 = off.
    #[schemars(range(min = 0))]
    pub translational_lift_coefficient: Option<f64>,
    /// Blade-flapping moment coefficient, RotorPy's `k_flap`, N·s² (N·m
    /// per rad/s per m/s of in-plane airspeed); 0 = off.
    #[schemars(range(min = 0))]
    pub flapping_coefficient: Option<f64>,
    /// Parasitic drag on body axes `[c_Dx, c_Dy, c_Dz]`, RotorPy's `c_D*`,
    /// N·s²/m² (force `−|v_b| c_D v_b` per body axis); 0 = off. Not the
    /// world-axis `drag_coefficient` × `drag_area` drag: a vehicle uses one
    /// or the other.
    #[schemars(inner(range(min = 0)))]
    pub parasitic_drag: Option<[f64; 3]>,
}
