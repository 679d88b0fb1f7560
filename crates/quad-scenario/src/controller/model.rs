//! `[controller.model]`, shared by every controller kind: the controller's
//! own model of the vehicle, quad-control's [`ModelParams`], each absent key
//! taken from the plant (`[vehicle]`); that is how model uncertainty is
//! studied.

use quad_control::{ModelError, ModelParams};
use quad_model::Params;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::Context;
use crate::ScenarioError;

/// `[controller.model]`: the controller's model parameters; each absent
/// field takes the plant's value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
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
    /// Rotor inertia, kg·m².
    #[schemars(range(min = 0))]
    pub rotor_inertia: Option<f64>,
    /// Thrust coefficient b, N·s².
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub thrust_coefficient: Option<f64>,
    /// Rotor reaction-torque coefficient d, N·m·s².
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub torque_coefficient: Option<f64>,
    /// Lowest rotor speed command, rad/s.
    #[schemars(range(min = 0))]
    pub rotor_speed_min: Option<f64>,
    /// Highest rotor speed command, rad/s.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub rotor_speed_max: Option<f64>,
}

impl ModelSpec {
    /// The controller's model: these keys, the plant's values for the
    /// others, validated.
    pub(crate) fn model(
        &self,
        cx: &Context,
        plant: &Params,
    ) -> Result<ModelParams<f64>, ScenarioError> {
        let inertia = self
            .inertia
            .unwrap_or([plant.inertia.x, plant.inertia.y, plant.inertia.z]);
        let model = ModelParams {
            mass: self.mass.unwrap_or(plant.mass),
            gravity: self.gravity.unwrap_or(plant.gravity),
            arm_length: self.arm_length.unwrap_or(plant.arm_length),
            ixx: inertia[0],
            iyy: inertia[1],
            izz: inertia[2],
            rotor_inertia: self.rotor_inertia.unwrap_or(plant.rotor_inertia),
            thrust_coefficient: self.thrust_coefficient.unwrap_or(plant.thrust_coefficient),
            torque_coefficient: self.torque_coefficient.unwrap_or(plant.torque_coefficient),
            rotor_speed_min: self.rotor_speed_min.unwrap_or(plant.rotor_speed_min),
            rotor_speed_max: self.rotor_speed_max.unwrap_or(plant.rotor_speed_max),
        };
        model.validate().map_err(|e| {
            let value = match e {
                ModelError::CannotHover { max_thrust, .. } => {
                    format!("(max thrust {max_thrust:.3} N)")
                }
                _ => e.value().to_string(),
            };
            cx.invalid(model_key(e.field()), value, e.to_string())
        })?;
        Ok(model)
    }
}

/// The scenario key of a [`ModelParams`] field (`ixx` is `inertia[0]`).
fn model_key(field: &str) -> String {
    let f = match field {
        "ixx" => "inertia[0]",
        "iyy" => "inertia[1]",
        "izz" => "inertia[2]",
        f => f,
    };
    format!("controller.model.{f}")
}

#[cfg(test)]
mod tests {
    //! The model takes the plant's values unless overridden, and is
    //! refused by its own keys.

    use crate::testing::{plan, refused};

    #[test]
    fn absent_keys_take_the_plants_values() {
        let p = plan(&[
            "vehicle.mass=0.8",
            "controller.model.inertia=[0.01, 0.01, 0.015]",
        ]);
        let c = crate::controller::smc_config(&p);
        assert_eq!(c.model.mass, 0.8);
        assert_eq!((c.model.ixx, c.model.izz), (0.01, 0.015));
        assert_eq!(c.model.thrust_coefficient, p.setup.plant.thrust_coefficient);
    }

    #[test]
    fn model_errors_name_the_model_keys() {
        for (set, key, says) in [
            (
                "controller.model.mass=0",
                "controller.model.mass",
                "positive",
            ),
            (
                "controller.model.inertia=[0.0075, 0.0, 0.013]",
                "controller.model.inertia[1]",
                "positive",
            ),
            (
                "controller.model.rotor_inertia=-1e-6",
                "controller.model.rotor_inertia",
                "non-negative",
            ),
            (
                "controller.model.torque_coefficient=0",
                "controller.model.torque_coefficient",
                "positive",
            ),
            (
                "controller.model.rotor_speed_min=500",
                "controller.model.rotor_speed_min",
                "below",
            ),
            (
                "controller.model.rotor_speed_max=150",
                "controller.model.rotor_speed_max",
                "too low",
            ),
        ] {
            refused(&[set], key, says);
        }
    }
}
