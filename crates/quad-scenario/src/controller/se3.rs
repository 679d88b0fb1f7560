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
        limit_attitude_bandwidth(&mut c.gains, plant);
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

/// The slowest motor the default attitude gains fly as they are, times
/// their natural frequency: `ω_n τ_m ≤ 0.72` (20 rad/s needs motors of 36
/// ms or faster).
pub const ATTITUDE_BANDWIDTH_LAG: f64 = 0.72;

/// The default tuning's rule for a vehicle (issue 27, docs/vehicles.md):
/// the gains are per unit mass and inertia, so the model of the preset
/// carries them to any size; but the attitude loop's natural frequency
/// (20 rad/s roll and pitch) must stay below the motors' corner
/// frequency. With the slower of the motor time constants `τ_m`, the
/// frequencies of the attitude loops are scaled by `s = min(1, 0.72 / (20
/// rad/s · τ_m))`: the attitude gains by `s²`, the rate gains by `s` (the
/// damping ratio kept). `s = 1`, the defaults bit for bit, for ideal
/// motors and for motors of 36 ms or faster (paper, os4, hummingbird,
/// x500); the Crazyflie 2.1's 72 ms motors get `s = 0.5`.
fn limit_attitude_bandwidth(k: &mut quad_se3::Gains<f64>, plant: &Params) {
    let tau = plant.motor_time_constant.max(plant.falling_time_constant());
    let omega = k.attitude_roll_pitch.sqrt();
    if tau <= 0.0 || omega * tau <= ATTITUDE_BANDWIDTH_LAG {
        return;
    }
    let s = ATTITUDE_BANDWIDTH_LAG / (omega * tau);
    k.attitude_roll_pitch *= s * s;
    k.attitude_yaw *= s * s;
    k.rate_roll_pitch *= s;
    k.rate_yaw *= s;
}

#[cfg(test)]
mod tests {
    //! The default gains follow the preset's motors by the stated rule.

    use quad_sim::controller::ControllerConfig;

    use crate::testing::plan;

    fn gains(sets: &[&str]) -> quad_se3::Gains<f64> {
        let mut all = vec!["controller.kind=\"se3\""];
        all.extend_from_slice(sets);
        match plan(&all).setup.controller {
            ControllerConfig::Se3(c) => c.gains,
            other => panic!("{}", other.kind()),
        }
    }

    #[test]
    fn attitude_gains_follow_the_motor_lag_and_overrides_win() {
        let tuned = quad_se3::Config::<f64>::tuned().gains;
        for preset in ["paper", "os4", "hummingbird", "x500"] {
            let g = gains(&[&format!("vehicle.preset=\"{preset}\"")]);
            assert_eq!(g, tuned, "{preset}");
        }
        // 72 ms motors: s = 0.72 / (20 rad/s × 0.072 s) = 0.5.
        let g = gains(&["vehicle.preset=\"crazyflie-2.1\""]);
        assert!((g.attitude_roll_pitch - 100.0).abs() < 1e-9, "{g:?}");
        assert!((g.rate_roll_pitch - 18.0).abs() < 1e-9, "{g:?}");
        assert!((g.attitude_yaw - 25.0).abs() < 1e-9, "{g:?}");
        assert!((g.rate_yaw - 9.0).abs() < 1e-9, "{g:?}");
        assert_eq!(g.position_xy, tuned.position_xy);
        let g = gains(&[
            "vehicle.preset=\"crazyflie-2.1\"",
            "controller.gains.attitude_roll_pitch=150.0",
        ]);
        assert_eq!(g.attitude_roll_pitch, 150.0);
    }
}
