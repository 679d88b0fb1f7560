//! `[controller]` with `kind = "se3"`: the schema of the geometric tracking
//! controller's settings (Lee, Leok and McClamroch, 2010), and their
//! validation into quad-se3's [`Config`]. Every key overrides one field of
//! quad-se3's default tuning (`Config::tuned`, docs/se3.md); keys and fields
//! have the same names.

use quad_model::Params;
use quad_se3::Config;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::model::ModelSpec;
use super::set;
use crate::{Context, ScenarioError};

/// `[controller]` with `kind = "se3"`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Se3Spec {
    /// Largest angle of the desired thrust from vertical, rad, in (0, π/2).
    #[schemars(extend("exclusiveMinimum" = 0, "exclusiveMaximum" = std::f64::consts::FRAC_PI_2))]
    pub tilt_max: Option<f64>,
    /// In-flight thrust floor, fraction of the hover thrust, in [0, 1).
    #[schemars(range(min = 0), extend("exclusiveMaximum" = 1))]
    pub min_thrust_ratio: Option<f64>,
    /// Desired angular velocity and acceleration from the change of the
    /// desired attitude (true), or RotorPy's `[0, 0, ψ̇_d]` (false).
    pub angular_feedforward: Option<bool>,
    /// Time constant of the filter of that numerical feed-forward, s, ≥ 0.
    #[schemars(range(min = 0, max = 1e3))]
    pub feedforward_time_constant: Option<f64>,
    /// Bound of each axis's integral term, m/s², > 0.
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub integral_limit: Option<f64>,
    /// Gain overrides.
    #[serde(default)]
    pub gains: Se3GainsSpec,
    /// The controller's own model of the vehicle (the plant's where absent).
    #[serde(default)]
    pub model: ModelSpec,
}

/// `[controller.gains]` of `kind = "se3"`; absent keys keep the default
/// tuning. Gains are per unit mass or inertia (Lee's `k_x = m ·
/// position_xy`, `k_R = J · attitude_*`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Se3GainsSpec {
    /// Horizontal position gain, 1/s² (k_x / m).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub position_xy: Option<f64>,
    /// Vertical position gain, 1/s².
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub position_z: Option<f64>,
    /// Horizontal velocity gain, 1/s (k_v / m).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub velocity_xy: Option<f64>,
    /// Vertical velocity gain, 1/s.
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub velocity_z: Option<f64>,
    /// Roll and pitch attitude gain, 1/s² (k_R / J).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub attitude_roll_pitch: Option<f64>,
    /// Yaw attitude gain, 1/s².
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub attitude_yaw: Option<f64>,
    /// Roll and pitch angular-velocity gain, 1/s (k_Ω / J).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub rate_roll_pitch: Option<f64>,
    /// Yaw angular-velocity gain, 1/s.
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub rate_yaw: Option<f64>,
    /// Horizontal integral gain on ∫e_x dt, 1/s³, ≥ 0 (0: Lee et al.
    /// 2010's law, without integral).
    #[schemars(range(min = 0, max = 1e4))]
    pub integral_xy: Option<f64>,
    /// Vertical integral gain, 1/s³, ≥ 0.
    #[schemars(range(min = 0, max = 1e4))]
    pub integral_z: Option<f64>,
}

impl Se3Spec {
    /// The `[controller]` section `quad init --controller se3` writes:
    /// every key, commented out, at its default (`se3.toml` beside this
    /// file; a test of quad-cli checks the values are the defaults).
    pub const STARTER: Option<&'static str> = Some(include_str!("se3.toml"));

    /// quad-se3's default tuning with these overrides and the model (the
    /// plant's values where absent), validated by quad-se3 and reported by
    /// TOML key.
    pub(crate) fn config(
        &self,
        cx: &Context,
        plant: &Params,
    ) -> Result<Config<f64>, ScenarioError> {
        let mut c = Config::tuned();
        set(&mut c.tilt_max, self.tilt_max);
        set(&mut c.min_thrust_ratio, self.min_thrust_ratio);
        set(&mut c.angular_feedforward, self.angular_feedforward);
        set(
            &mut c.feedforward_time_constant,
            self.feedforward_time_constant,
        );
        let (g, k) = (&self.gains, &mut c.gains);
        set(&mut k.position_xy, g.position_xy);
        set(&mut k.position_z, g.position_z);
        set(&mut k.velocity_xy, g.velocity_xy);
        set(&mut k.velocity_z, g.velocity_z);
        set(&mut k.attitude_roll_pitch, g.attitude_roll_pitch);
        set(&mut k.attitude_yaw, g.attitude_yaw);
        set(&mut k.rate_roll_pitch, g.rate_roll_pitch);
        set(&mut k.rate_yaw, g.rate_yaw);
        set(&mut k.integral_xy, g.integral_xy);
        set(&mut k.integral_z, g.integral_z);
        c.model = self.model.model(cx, plant)?;
        c.validate().map_err(|e| {
            cx.invalid(
                format!("controller.{}", e.field()),
                e.value().to_string(),
                e.to_string(),
            )
        })?;
        Ok(c)
    }
}
