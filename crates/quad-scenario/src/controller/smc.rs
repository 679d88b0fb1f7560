//! `[controller]` with `kind = "smc"`: the schema of the paper's
//! sliding-mode controller's settings, and their validation into quad-smc's
//! [`Config`].

use quad_model::Params;
use quad_smc::{Config, ReferenceDerivative, Switching};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::model::ModelSpec;
use crate::Context;
use crate::ScenarioError;

/// A named configuration of the sliding-mode controller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SmcPreset {
    /// Table 2 gains, sign switching, no feed-forward (quad-smc `Config::paper`).
    Paper,
    /// Tuned gains that meet the paper's settling claims, boundary layers,
    /// feed-forward (quad-smc `Config::tuned`).
    #[default]
    Tuned,
}

/// `[controller]` with `kind = "smc"` (the default): the paper's
/// sliding-mode controller.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SmcSpec {
    /// `"tuned"` (default) or `"paper"`.
    #[serde(default)]
    pub preset: SmcPreset,
    /// Use the reference's derivatives (true) or the paper's `ẋ_d = 0` (false).
    pub feedforward: Option<bool>,
    /// Largest tilt the position loop may command, rad, in (0, π/2).
    #[schemars(extend("exclusiveMinimum" = 0, "exclusiveMaximum" = std::f64::consts::FRAC_PI_2))]
    pub tilt_max: Option<f64>,
    /// Time constant of the filtered derivative of φ_d, θ_d, s; 0 = raw
    /// difference; absent = preset. Use `attitude_reference_derivative =
    /// "zero"` for the paper's choice.
    #[schemars(range(min = 0))]
    pub attitude_reference_time_constant: Option<f64>,
    /// `"zero"` (the paper) or `"filtered"`.
    pub attitude_reference_derivative: Option<ReferenceDerivativeKind>,
    /// How far the allocation may lower the collective thrust to fit a yaw
    /// torque, fraction of m g, in [0, 10] (tuned 0.2, paper 0).
    #[schemars(range(min = 0, max = 10))]
    pub yaw_trade_lower: Option<f64>,
    /// How far the allocation may raise the collective thrust for yaw,
    /// fraction of m g, in [0, 1 − 0.2) (tuned 0.05, paper 0).
    #[schemars(range(min = 0), extend("exclusiveMaximum" = 0.8))]
    pub yaw_trade_raise: Option<f64>,
    /// Braking acceleration of the yaw loop's surface, rad/s², in [0, 1e4]
    /// (0: the paper's linear surface; tuned 10).
    #[schemars(range(min = 0, max = 1e4))]
    pub yaw_braking: Option<f64>,
    /// Gain overrides per loop.
    #[serde(default)]
    pub gains: GainsSpec,
    /// Switching function per loop.
    #[serde(default)]
    pub switching: SwitchingSpecs,
    /// The controller's own model of the vehicle: the plant's parameters
    /// unless overridden here (that is how model uncertainty is studied).
    #[serde(default)]
    pub model: ModelSpec,
}

/// Source of the attitude-reference derivative in position mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceDerivativeKind {
    /// Zero (the paper).
    Zero,
    /// Filtered finite difference.
    Filtered,
}

/// `[controller.gains]`: per-loop overrides of the preset's gains.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    /// Roll loop (Table 2: k1, k2).
    #[serde(default)]
    pub roll: AxisGainsSpec,
    /// Pitch loop (k3, k4).
    #[serde(default)]
    pub pitch: AxisGainsSpec,
    /// Yaw loop (k5, k6).
    #[serde(default)]
    pub yaw: AxisGainsSpec,
    /// Altitude loop (k7, k8).
    #[serde(default)]
    pub z: AxisGainsSpec,
    /// x loop (k9, k10).
    #[serde(default)]
    pub x: AxisGainsSpec,
    /// y loop (k11, k12).
    #[serde(default)]
    pub y: AxisGainsSpec,
}

/// Gains of one loop; absent fields keep the preset's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AxisGainsSpec {
    /// Sliding-surface slope λ, 1/s (Table 2's odd k).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub slope: Option<f64>,
    /// Linear reaching gain κ, 1/s (Table 2's even k).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub linear: Option<f64>,
    /// Switching gain η, in the unit of ṡ (rad/s² or m/s²).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub switching: Option<f64>,
}

/// `[controller.switching]`: switching function per loop group.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SwitchingSpecs {
    /// Roll, pitch and yaw.
    pub attitude: Option<SwitchingSpec>,
    /// Altitude.
    pub altitude: Option<SwitchingSpec>,
    /// x and y.
    pub position: Option<SwitchingSpec>,
}

/// The kinds of switching function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SwitchingKind {
    /// sign(s), the paper.
    Sign,
    /// sat(s/φ), boundary layer φ.
    Sat,
    /// tanh(s/φ).
    Tanh,
    /// Super-twisting (attitude only).
    SuperTwisting,
}

/// One switching function: `{ kind = "sat", boundary_layer = 0.2 }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SwitchingSpec {
    /// `"sign"`, `"sat"`, `"tanh"` or `"super_twisting"`.
    pub kind: SwitchingKind,
    /// Boundary layer φ (sat, tanh), in the unit of s (rad/s or m/s), > 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub boundary_layer: Option<f64>,
    /// Super-twisting α, (unit of s)^½/s, > 0.
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub alpha: Option<f64>,
    /// Super-twisting β, unit of s per s², > 0.
    #[schemars(extend("exclusiveMinimum" = 0), range(max = 1e4))]
    pub beta: Option<f64>,
}

impl SmcSpec {
    /// The `[controller]` section `quad init --controller smc` writes:
    /// `None`, the starter's own (`scenarios/starter.toml` is written for
    /// the default kind).
    pub const STARTER: Option<&'static str> = None;

    /// The sliding-mode controller's configuration: the preset, these
    /// overrides, the model (the plant's values where absent), validated by
    /// quad-smc and reported by TOML key.
    pub(crate) fn config(
        &self,
        cx: &Context,
        plant: &Params,
    ) -> Result<Config<f64>, ScenarioError> {
        let mut config = match self.preset {
            SmcPreset::Paper => Config::paper(),
            SmcPreset::Tuned => Config::tuned(),
        };
        if let Some(f) = self.feedforward {
            config.feedforward = f;
        }
        if let Some(t) = self.tilt_max {
            config.tilt_max = t;
        }
        if let Some(v) = self.yaw_trade_lower {
            config.yaw_trade_lower = v;
        }
        if let Some(v) = self.yaw_trade_raise {
            config.yaw_trade_raise = v;
        }
        if let Some(v) = self.yaw_braking {
            config.yaw_braking = v;
        }
        match (
            self.attitude_reference_derivative,
            self.attitude_reference_time_constant,
        ) {
            (Some(ReferenceDerivativeKind::Zero), Some(_)) => {
                return Err(cx.invalid(
                    "controller.attitude_reference_time_constant",
                    "",
                    "is only used with attitude_reference_derivative = \"filtered\"",
                ));
            }
            (Some(ReferenceDerivativeKind::Zero), None) => {
                config.attitude_reference_derivative = ReferenceDerivative::Zero;
            }
            (Some(ReferenceDerivativeKind::Filtered), tc) | (None, tc @ Some(_)) => {
                let time_constant = tc.unwrap_or(0.02);
                cx.non_negative("controller.attitude_reference_time_constant", time_constant)?;
                config.attitude_reference_derivative =
                    ReferenceDerivative::Filtered { time_constant };
            }
            (None, None) => {}
        }
        let g = &self.gains;
        for (spec, axis) in [
            (&g.roll, &mut config.gains.roll),
            (&g.pitch, &mut config.gains.pitch),
            (&g.yaw, &mut config.gains.yaw),
            (&g.z, &mut config.gains.z),
            (&g.x, &mut config.gains.x),
            (&g.y, &mut config.gains.y),
        ] {
            if let Some(v) = spec.slope {
                axis.slope = v;
            }
            if let Some(v) = spec.linear {
                axis.linear = v;
            }
            if let Some(v) = spec.switching {
                axis.switching = v;
            }
        }
        let sw = &self.switching;
        for (key, spec, slot) in [
            (
                "controller.switching.attitude",
                &sw.attitude,
                &mut config.switching.attitude,
            ),
            (
                "controller.switching.altitude",
                &sw.altitude,
                &mut config.switching.altitude,
            ),
            (
                "controller.switching.position",
                &sw.position,
                &mut config.switching.position,
            ),
        ] {
            if let Some(spec) = spec {
                *slot = switching(cx, key, spec)?;
            }
        }
        config.model = self.model.model(cx, plant)?;
        config.validate().map_err(|e| {
            use quad_smc::ConfigError as E;
            let (key, value) = match e {
                E::NotPositive { field, value }
                | E::Negative { field, value }
                | E::OutOfRange { field, value, .. } => {
                    (format!("controller.{field}"), value.to_string())
                }
                E::GainNotPositive { axis, gain, value }
                | E::GainTooLarge { axis, gain, value } => {
                    (format!("controller.gains.{axis}.{gain}"), value.to_string())
                }
                E::SuperTwistingNotAllowed { field } => {
                    (format!("controller.{field}"), "\"super_twisting\"".into())
                }
                _ => ("controller".into(), String::new()),
            };
            cx.invalid(key, value, e.to_string())
        })?;
        Ok(config)
    }
}

fn switching(
    cx: &Context,
    key: &str,
    spec: &SwitchingSpec,
) -> Result<Switching<f64>, ScenarioError> {
    let layer = || -> Result<f64, ScenarioError> {
        let v = spec.boundary_layer.ok_or_else(|| {
            cx.missing(
                format!("{key}.boundary_layer"),
                "is required for \"sat\" and \"tanh\" (in the unit of s, > 0)",
            )
        })?;
        cx.positive(&format!("{key}.boundary_layer"), v)
    };
    let extra = |name: &str, present: bool| -> Result<(), ScenarioError> {
        if present {
            Err(cx.invalid(
                format!("{key}.{name}"),
                "",
                format!("does not apply to kind = \"{}\"", spec.kind.name()),
            ))
        } else {
            Ok(())
        }
    };
    Ok(match spec.kind {
        SwitchingKind::Sign => {
            extra("boundary_layer", spec.boundary_layer.is_some())?;
            extra("alpha", spec.alpha.is_some())?;
            extra("beta", spec.beta.is_some())?;
            Switching::Sign
        }
        SwitchingKind::Sat | SwitchingKind::Tanh => {
            extra("alpha", spec.alpha.is_some())?;
            extra("beta", spec.beta.is_some())?;
            let boundary_layer = layer()?;
            if spec.kind == SwitchingKind::Sat {
                Switching::Saturation { boundary_layer }
            } else {
                Switching::Tanh { boundary_layer }
            }
        }
        SwitchingKind::SuperTwisting => {
            extra("boundary_layer", spec.boundary_layer.is_some())?;
            let get = |name: &str, v: Option<f64>| {
                v.ok_or_else(|| {
                    cx.missing(
                        format!("{key}.{name}"),
                        "is required for \"super_twisting\" (> 0)",
                    )
                })
                .and_then(|v| cx.positive(&format!("{key}.{name}"), v))
            };
            Switching::SuperTwisting {
                alpha: get("alpha", spec.alpha)?,
                beta: get("beta", spec.beta)?,
            }
        }
    })
}

impl SwitchingKind {
    /// The `kind` value: `"sign"`, `"sat"`, `"tanh"`, `"super_twisting"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Sign => "sign",
            Self::Sat => "sat",
            Self::Tanh => "tanh",
            Self::SuperTwisting => "super_twisting",
        }
    }
}

#[cfg(test)]
mod tests {
    //! The sliding-mode controller's settings are refused by key.

    use crate::testing::{accepted, plan, refused};

    #[test]
    fn presets_and_gains() {
        let c = crate::controller::smc_config(&plan(&[
            "controller.preset=\"paper\"",
            "controller.gains.z.switching=3.0",
        ]));
        assert_eq!(c.gains.z.switching, 3.0);
        assert!(!c.feedforward);
        for (set, key, says) in [
            (
                "controller.gains.roll.slope=-1",
                "controller.gains.roll.slope",
                "positive",
            ),
            (
                "controller.gains.y.linear=0",
                "controller.gains.y.linear",
                "positive",
            ),
            (
                "controller.gains.z.switching=1e9",
                "controller.gains.z.switching",
                "at most",
            ),
            ("controller.tilt_max=2.0", "controller.tilt_max", "(0, π/2)"),
        ] {
            refused(&[set], key, says);
        }
    }

    #[test]
    fn attitude_reference_derivative() {
        accepted(&["controller.attitude_reference_derivative=\"filtered\""]);
        accepted(&["controller.attitude_reference_time_constant=0.05"]);
        refused(
            &[
                "controller.attitude_reference_derivative=\"zero\"",
                "controller.attitude_reference_time_constant=0.05",
            ],
            "controller.attitude_reference_time_constant",
            "only used with",
        );
        refused(
            &["controller.attitude_reference_time_constant=-1"],
            "controller.attitude_reference_time_constant",
            "≥ 0",
        );
    }

    #[test]
    fn switching_functions_take_their_own_parameters() {
        let sw = |s: &str| format!("controller.switching.attitude={{ {s} }}");
        accepted(&[&sw("kind = \"tanh\", boundary_layer = 0.1")]);
        accepted(&[&sw("kind = \"super_twisting\", alpha = 5.0, beta = 20.0")]);
        for (set, key, says) in [
            (
                sw("kind = \"sat\""),
                "controller.switching.attitude.boundary_layer",
                "required",
            ),
            (
                sw("kind = \"sat\", boundary_layer = 0.0"),
                "controller.switching.attitude.boundary_layer",
                "positive",
            ),
            (
                sw("kind = \"sign\", boundary_layer = 0.1"),
                "controller.switching.attitude.boundary_layer",
                "does not apply",
            ),
            (
                sw("kind = \"sat\", boundary_layer = 0.1, alpha = 1.0"),
                "controller.switching.attitude.alpha",
                "does not apply",
            ),
            (
                sw("kind = \"super_twisting\", alpha = 5.0"),
                "controller.switching.attitude.beta",
                "required",
            ),
            (
                sw("kind = \"super_twisting\", alpha = 0.0, beta = 1.0"),
                "controller.switching.attitude.alpha",
                "positive",
            ),
            (
                sw("kind = \"super_twisting\", alpha = 5.0, beta = 1.0, boundary_layer = 0.1"),
                "controller.switching.attitude.boundary_layer",
                "does not apply",
            ),
            (
                sw("kind = \"super_twisting\", alpha = 2e4, beta = 1.0"),
                "controller.switching.attitude",
                "≤ 1e4",
            ),
        ] {
            refused(&[&set], key, says);
        }
        refused(
            &[
                "controller.switching.altitude={ kind = \"super_twisting\", alpha = 1.0, beta = 1.0 }",
            ],
            "controller.switching.altitude",
            "only available for the attitude loop",
        );
    }
}
