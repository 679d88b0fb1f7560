//! `[controller]` with `kind = "pid"`: the schema of the PX4-style cascaded
//! PID controller's settings, and their validation into quad-pid's
//! [`Config`]. Every key overrides one field of quad-pid's default tuning
//! (`Config::tuned`, docs/pid.md); keys and fields have the same names.

use quad_model::Params;
use quad_pid::{Config, Pid};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::model::ModelSpec;
use super::set;
use crate::{Context, ScenarioError};

/// `[controller]` with `kind = "pid"`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// Largest angle of the thrust vector from vertical, rad, in (0, π/2).
    #[schemars(extend("exclusiveMinimum" = 0, "exclusiveMaximum" = std::f64::consts::FRAC_PI_2))]
    pub tilt_max: Option<f64>,
    /// Largest horizontal velocity set-point, m/s (PX4 `MPC_XY_VEL_MAX`).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub max_horizontal_speed: Option<f64>,
    /// Largest vertical velocity set-point, m/s (PX4 `MPC_Z_VEL_MAX_UP`).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub max_vertical_speed: Option<f64>,
    /// Largest roll and pitch rate set-point, rad/s (PX4 `MC_ROLLRATE_MAX`).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub max_roll_pitch_rate: Option<f64>,
    /// Largest yaw rate set-point, rad/s (PX4 `MC_YAWRATE_MAX`).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub max_yaw_rate: Option<f64>,
    /// In-flight thrust floor, fraction of the hover thrust, in [0, 1).
    #[schemars(range(min = 0), extend("exclusiveMaximum" = 1))]
    pub min_thrust_ratio: Option<f64>,
    /// Time constant of the first-order filter of the D terms, s, ≥ 0.
    #[schemars(range(min = 0, max = 1e4))]
    pub derivative_time_constant: Option<f64>,
    /// Use the reference's velocity, acceleration and yaw rate (true).
    pub feedforward: Option<bool>,
    /// Gain overrides.
    #[serde(default)]
    pub gains: PidGainsSpec,
    /// The controller's own model of the vehicle (the plant's where absent).
    #[serde(default)]
    pub model: ModelSpec,
}

/// `[controller.gains]` of `kind = "pid"`; absent keys keep the default
/// tuning.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PidGainsSpec {
    /// Horizontal position P, 1/s (PX4 `MPC_XY_P`).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub position_xy: Option<f64>,
    /// Vertical position P, 1/s (PX4 `MPC_Z_P`).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub position_z: Option<f64>,
    /// Horizontal velocity PID (PX4 `MPC_XY_VEL_*_ACC`).
    #[serde(default)]
    pub velocity_xy: PidAxisSpec,
    /// Vertical velocity PID (PX4 `MPC_Z_VEL_*_ACC`).
    #[serde(default)]
    pub velocity_z: PidAxisSpec,
    /// Roll attitude P, 1/s (PX4 `MC_ROLL_P`).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub roll: Option<f64>,
    /// Pitch attitude P, 1/s (PX4 `MC_PITCH_P`).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub pitch: Option<f64>,
    /// Yaw attitude P, 1/s (PX4 `MC_YAW_P`).
    #[schemars(range(min = 0, max = 1e4))]
    pub yaw: Option<f64>,
    /// Roll-rate PID (PX4 `MC_ROLLRATE_*`).
    #[serde(default)]
    pub roll_rate: PidAxisSpec,
    /// Pitch-rate PID (PX4 `MC_PITCHRATE_*`).
    #[serde(default)]
    pub pitch_rate: PidAxisSpec,
    /// Yaw-rate PID (PX4 `MC_YAWRATE_*`).
    #[serde(default)]
    pub yaw_rate: PidAxisSpec,
}

/// One PID: `{ p = 1.8, i = 0.4, d = 0.2, integral_limit = 3.0 }`; absent
/// keys keep the default tuning. Velocity loops: p 1/s, i 1/s², d 1,
/// integral_limit m/s². Rate loops: p 1/s, i 1/s², d 1, integral_limit
/// rad/s² (angular acceleration per rate error, times the model's inertia).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PidAxisSpec {
    /// Proportional gain.
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub p: Option<f64>,
    /// Integral gain.
    #[schemars(range(min = 0, max = 1e4))]
    pub i: Option<f64>,
    /// Derivative gain (on the measurement).
    #[schemars(range(min = 0, max = 1e4))]
    pub d: Option<f64>,
    /// Bound of the integral term.
    #[schemars(range(min = 0, max = 1e4))]
    pub integral_limit: Option<f64>,
}

impl PidAxisSpec {
    fn apply(&self, pid: &mut Pid<f64>) {
        set(&mut pid.p, self.p);
        set(&mut pid.i, self.i);
        set(&mut pid.d, self.d);
        set(&mut pid.integral_limit, self.integral_limit);
    }
}

impl PidSpec {
    /// The `[controller]` section `quad init --controller pid` writes:
    /// every key, commented out, at its default (`pid.toml` beside this
    /// file; a test of quad-cli checks the values are the defaults).
    pub const STARTER: Option<&'static str> = Some(include_str!("pid.toml"));

    /// quad-pid's default tuning with these overrides and the model (the
    /// plant's values where absent), validated by quad-pid and reported by
    /// TOML key.
    pub(crate) fn config(
        &self,
        cx: &Context,
        plant: &Params,
    ) -> Result<Config<f64>, ScenarioError> {
        let mut c = Config::tuned();
        set(&mut c.tilt_max, self.tilt_max);
        set(&mut c.max_horizontal_speed, self.max_horizontal_speed);
        set(&mut c.max_vertical_speed, self.max_vertical_speed);
        set(&mut c.max_roll_pitch_rate, self.max_roll_pitch_rate);
        set(&mut c.max_yaw_rate, self.max_yaw_rate);
        set(&mut c.min_thrust_ratio, self.min_thrust_ratio);
        set(
            &mut c.derivative_time_constant,
            self.derivative_time_constant,
        );
        set(&mut c.feedforward, self.feedforward);
        follow_rotor_drag(&mut c.gains, plant);
        let g = &self.gains;
        set(&mut c.gains.position_xy, g.position_xy);
        set(&mut c.gains.position_z, g.position_z);
        g.velocity_xy.apply(&mut c.gains.velocity_xy);
        g.velocity_z.apply(&mut c.gains.velocity_z);
        set(&mut c.gains.roll, g.roll);
        set(&mut c.gains.pitch, g.pitch);
        set(&mut c.gains.yaw, g.yaw);
        g.roll_rate.apply(&mut c.gains.roll_rate);
        g.pitch_rate.apply(&mut c.gains.pitch_rate);
        g.yaw_rate.apply(&mut c.gains.yaw_rate);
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

/// How much faster the default horizontal velocity integral gets per unit
/// of the rotor drag's rate `D`, s (see [`follow_rotor_drag`]).
pub const ROTOR_DRAG_INTEGRAL_TIME: f64 = 4.0;

/// The default tuning's rule for a vehicle with rotor drag (issue 27,
/// docs/vehicles.md): RotorPy's rotor drag `k_d` makes the wind a force on
/// the vehicle, `m D w` in the rotor plane with `D = 4 k_d ω_hover / m`
/// (1/s; 0.45 for the Hummingbird, 0.22 for the Crazyflie 2.1), which only
/// the velocity loop's integral rejects. Its gain `velocity_xy.i` is
/// scaled by `1 + 4 s · D` (the factor chosen from the runs:
/// full-mission.toml's take-off in its 2.2 m/s wind leaves the Hummingbird
/// 0.33 m off its path with the default 0.4 1/s², 0.27 m with this rule).
/// `D = 0`, the defaults bit for bit, for every vehicle without rotor drag.
fn follow_rotor_drag(k: &mut quad_pid::Gains<f64>, plant: &Params) {
    let drag_rate = 4.0 * plant.rotor_drag_coefficient * plant.hover_rotor_speed() / plant.mass;
    if drag_rate > 0.0 {
        k.velocity_xy.i *= 1.0 + ROTOR_DRAG_INTEGRAL_TIME * drag_rate;
    }
}

#[cfg(test)]
mod tests {
    //! The default gains follow the preset's rotor drag by the stated rule.

    use quad_sim::controller::ControllerConfig;

    use crate::testing::plan;

    fn gains(sets: &[&str]) -> quad_pid::Gains<f64> {
        let mut all = vec!["controller.kind=\"pid\""];
        all.extend_from_slice(sets);
        match plan(&all).setup.controller {
            ControllerConfig::Pid(c) => c.gains,
            other => panic!("{}", other.kind()),
        }
    }

    #[test]
    fn the_velocity_integral_follows_the_rotor_drag_and_overrides_win() {
        let tuned = quad_pid::Config::<f64>::tuned().gains;
        for preset in ["paper", "os4", "crazyflie-2.1-brushless", "x500"] {
            let g = gains(&[&format!("vehicle.preset=\"{preset}\"")]);
            assert_eq!(g, tuned, "{preset}");
        }
        // The Hummingbird: D = 4 k_d ω_hover / m.
        let p = crate::vehicles::find("hummingbird").unwrap().params;
        let d = 4.0 * p.rotor_drag_coefficient * p.hover_rotor_speed() / p.mass;
        assert!((d - 0.4466).abs() < 1e-3, "{d}");
        let g = gains(&["vehicle.preset=\"hummingbird\""]);
        assert_eq!(g.velocity_xy.i, tuned.velocity_xy.i * (1.0 + 4.0 * d));
        assert_eq!(g.velocity_xy.p, tuned.velocity_xy.p);
        assert_eq!(g.position_xy, tuned.position_xy);
        let g = gains(&[
            "vehicle.preset=\"hummingbird\"",
            "controller.gains.velocity_xy.i=0.5",
        ]);
        assert_eq!(g.velocity_xy.i, 0.5);
    }
}
