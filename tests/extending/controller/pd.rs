//! `[controller]` with `kind = "pd"`: the cascaded PD controller of
//! quad-pd (docs/extending.md's fixture). Every key overrides one field of
//! quad-pd's default tuning (`Config::tuned`).

use quad_controllers::quad_pd::{Config, ConfigError};
use quad_model::Params;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::model::ModelSpec;
use super::set;
use crate::{Context, ScenarioError};

/// `[controller]` with `kind = "pd"`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PdSpec {
    /// Position gain, 1/s², > 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub position: Option<f64>,
    /// Velocity gain, 1/s, > 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub velocity: Option<f64>,
    /// Attitude gain, 1/s², > 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub attitude: Option<f64>,
    /// Body-rate gain, 1/s, > 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub rate: Option<f64>,
    /// Largest roll and pitch, rad, in (0, π/2).
    #[schemars(extend("exclusiveMinimum" = 0, "exclusiveMaximum" = std::f64::consts::FRAC_PI_2))]
    pub tilt_max: Option<f64>,
    /// The controller's own model of the vehicle (the plant's where absent).
    #[serde(default)]
    pub model: ModelSpec,
}

impl PdSpec {
    /// The `[controller]` section `quad init --controller pd` writes.
    pub const STARTER: Option<&'static str> = Some(include_str!("pd.toml"));

    /// quad-pd's default tuning with these overrides and the model,
    /// validated by quad-pd and reported by TOML key.
    pub(crate) fn config(
        &self,
        cx: &Context,
        plant: &Params,
    ) -> Result<Config<f64>, ScenarioError> {
        let mut c = Config::tuned();
        set(&mut c.position, self.position);
        set(&mut c.velocity, self.velocity);
        set(&mut c.attitude, self.attitude);
        set(&mut c.rate, self.rate);
        set(&mut c.tilt_max, self.tilt_max);
        c.model = self.model.model(cx, plant)?;
        c.validate().map_err(|e| {
            let (key, value) = match e {
                ConfigError::Gain { field, value } => (field.to_string(), value),
                ConfigError::Tilt { value } => ("tilt_max".to_string(), value),
                ConfigError::Model(m) => (format!("model.{}", m.field()), m.value()),
            };
            cx.invalid(
                format!("controller.{key}"),
                value.to_string(),
                e.to_string(),
            )
        })?;
        Ok(c)
    }
}
