//! The vehicle's surroundings: `[wind]` (mean, gusts, Dryden turbulence),
//! `[[disturbance]]` (forces and torques in time windows) and `[noise]`
//! (sensor noise and bias).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `[wind]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WindSpec {
    /// Mean wind `[x, y, z]`, m/s, world frame.
    #[serde(default)]
    pub mean: [f64; 3],
    /// Discrete 1 - cos gusts (`[[wind.gust]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gust: Vec<GustSpec>,
    /// Dryden turbulence (`[wind.dryden]`); absent = none.
    pub dryden: Option<DrydenSpec>,
}

/// One `[[wind.gust]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GustSpec {
    /// Start time, s.
    pub start: f64,
    /// Duration, s (> 0).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub duration: f64,
    /// Peak velocity `[x, y, z]`, m/s, world frame.
    pub peak: [f64; 3],
}

/// `[wind.dryden]`: either explicit `sigma` and `length_scale`, or the
/// MIL-F-8785C low-altitude model from `wind_speed_20ft` and `altitude`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DrydenSpec {
    /// Standard deviation per world axis `[σx, σy, σz]`, m/s.
    #[schemars(inner(range(min = 0)))]
    pub sigma: Option<[f64; 3]>,
    /// Length scale per world axis `[Lx, Ly, Lz]`, m.
    #[schemars(extend("items" = {"type": "number", "format": "double", "exclusiveMinimum": 0}))]
    pub length_scale: Option<[f64; 3]>,
    /// Wind speed at 20 ft (6.1 m), m/s (MIL-F-8785C form).
    #[schemars(range(min = 0))]
    pub wind_speed_20ft: Option<f64>,
    /// Altitude for the MIL-F-8785C scales, m.
    pub altitude: Option<f64>,
    /// Airspeed V that turns length scales into time scales, m/s (> 0);
    /// default the mean wind speed, at least 1 m/s.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub airspeed: Option<f64>,
}

/// One `[[disturbance]]` window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Start time, s.
    pub start: f64,
    /// End time, s (> start).
    pub end: f64,
    /// Force `[x, y, z]`, N, world frame.
    #[serde(default)]
    pub force: [f64; 3],
    /// Torque `[x, y, z]`, N·m, body frame.
    #[serde(default)]
    pub torque: [f64; 3],
}

/// `[estimator]`: what stands between the sensors and the controller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSpec {
    /// `"none"` (default: the controller reads the sensors) or
    /// `"complementary"` (quad-control's `Estimator`).
    #[serde(default)]
    pub kind: EstimatorKind,
    /// Crossover of the position filter, 1/s (> 0): below it the position
    /// sensor, above it the integrated velocity sensor. Default 2.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub position_gain: Option<f64>,
    /// Time constant of the velocity low-pass, s (≥ 0; 0: raw velocity).
    /// Default 0.005 (one outer period at 200 Hz).
    #[schemars(range(min = 0))]
    pub velocity_time_constant: Option<f64>,
}

/// The estimator's kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    /// The controller reads the sensors.
    #[default]
    None,
    /// Complementary position filter and velocity low-pass.
    Complementary,
}

/// `[noise]`: per sensor channel.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Position, m.
    #[serde(default)]
    pub position: ChannelNoise,
    /// Velocity, m/s.
    #[serde(default)]
    pub velocity: ChannelNoise,
    /// Euler angles, rad.
    #[serde(default)]
    pub attitude: ChannelNoise,
    /// Body rates, rad/s.
    #[serde(default)]
    pub body_rate: ChannelNoise,
}

/// Noise of one channel.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ChannelNoise {
    /// Standard deviation per axis, in the channel's unit (≥ 0).
    #[serde(default)]
    #[schemars(inner(range(min = 0)))]
    pub sigma: [f64; 3],
    /// Constant bias per axis, in the channel's unit.
    #[serde(default)]
    pub bias: [f64; 3],
}
