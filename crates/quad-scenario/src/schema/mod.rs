//! The scenario file's schema: one typed struct per TOML table, in files by
//! section (`vehicle`, `mission`, `environment`; the controllers' sections
//! are in `crate::controller`). Every field says its unit; unknown keys are
//! rejected (`deny_unknown_fields`). The commented starter file (`quad
//! init`) is `scenarios/starter.toml`.
//!
//! Read a scenario with [`super::Document`] (or `scenario::parse`): the
//! sections whose schema depends on a tag, `[controller]` (by `kind`) and
//! each `[[mission]]` segment (by `type`), are read by their kind there; the
//! derived `Deserialize` of [`Scenario`] accepts them as they are and leaves
//! them at their defaults.

mod environment;
mod mission;
mod vehicle;

use schemars::JsonSchema;
use serde::de::IgnoredAny;
use serde::{Deserialize, Deserializer, Serialize};

pub use self::environment::*;
pub use self::mission::*;
pub use self::vehicle::*;
pub use crate::controller::ControllerSpec;

/// Accepts any value and gives the default: the field is read by its tag's
/// kind (see the module doc).
fn by_kind<'de, D: Deserializer<'de>, T: Default>(d: D) -> Result<T, D::Error> {
    IgnoredAny::deserialize(d)?;
    Ok(T::default())
}

/// A whole scenario file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name of the run: the output folder `out/<name>/` and the summary.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Duration, step sizes, loop rates, seed.
    #[serde(default)]
    pub sim: Sim,
    /// The plant: a preset and overrides.
    #[serde(default)]
    pub vehicle: Vehicle,
    /// The flight controller: `kind` (default `"smc"`), its settings and
    /// its own model of the vehicle.
    #[serde(default, deserialize_with = "by_kind")]
    pub controller: ControllerSpec,
    /// A Python controller instead (`controller.kind = "python"`), read with
    /// `[controller]`; `controller` is then the default one, whose model
    /// of the vehicle the Python controller's commands are bounded by.
    #[serde(skip)]
    #[schemars(skip)]
    pub python_controller: Option<crate::controller::PythonController>,
    /// Initial state (on the ground at the origin by default).
    #[serde(default)]
    pub initial: Initial,
    /// The mission: segments flown in order (`[[mission]]`).
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "by_kind"
    )]
    pub mission: Vec<SegmentSpec>,
    /// Wind: mean, gusts, Dryden turbulence.
    #[serde(default)]
    pub wind: WindSpec,
    /// Disturbance forces and torques in time windows (`[[disturbance]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub disturbance: Vec<DisturbanceSpec>,
    /// Sensor noise and bias.
    #[serde(default)]
    pub noise: NoiseSpec,
    /// A state estimator between the sensors and the controller (none by
    /// default).
    #[serde(default, skip_serializing_if = "is_default")]
    pub estimator: EstimatorSpec,
    /// Which files to write, which channels, decimation.
    #[serde(default)]
    pub output: OutputSpec,
    /// Pass criteria that set the exit code.
    #[serde(default)]
    pub pass: PassSpec,
    /// When a run counts as diverged.
    #[serde(default)]
    pub limits: LimitsSpec,
}

/// `[sim]`: timing and seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Sim {
    /// Length of the run, s (> 0). Default 10.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub duration: f64,
    /// Plant (RK4) step, s (> 0). Default 0.001 (1 kHz).
    #[schemars(extend("exclusiveMinimum" = 0), range(max = crate::MAX_PLANT_DT))]
    pub plant_dt: f64,
    /// Attitude (inner) loop rate, Hz; must divide the plant rate 1/plant_dt.
    /// Default 1000.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub inner_rate: f64,
    /// Position and altitude (outer) loop and guidance rate, Hz; must divide
    /// the inner rate. Default 200.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub outer_rate: f64,
    /// Master seed of wind turbulence and sensor noise, 0 to 2^63 − 1 (a
    /// TOML integer). Default 0.
    #[schemars(range(max = i64::MAX))]
    pub seed: u64,
    /// Stop the run once the mission has landed. Default false.
    pub stop_when_landed: bool,
}

impl Default for Sim {
    fn default() -> Self {
        Self {
            duration: 10.0,
            plant_dt: 0.001,
            inner_rate: 1000.0,
            outer_rate: 200.0,
            seed: 0,
            stop_when_landed: false,
        }
    }
}

/// `[initial]`: initial state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// Position `[x, y, z]`, m, world frame (z ≥ 0). Default on the ground at
    /// the origin.
    pub position: [f64; 3],
    /// Velocity `[vx, vy, vz]`, m/s, world frame.
    pub velocity: [f64; 3],
    /// Euler angles `[roll, pitch, yaw]`, rad (Z-Y-X).
    pub attitude: [f64; 3],
    /// Body rates `[p, q, r]`, rad/s.
    pub body_rate: [f64; 3],
    /// Rotor speeds: `"stopped"` (default) or `"hover"` (sqrt(m g / 4 b)).
    pub rotors: InitialRotors,
}

impl Default for Initial {
    fn default() -> Self {
        Self {
            position: [0.0; 3],
            velocity: [0.0; 3],
            attitude: [0.0; 3],
            body_rate: [0.0; 3],
            rotors: InitialRotors::Stopped,
        }
    }
}

/// Initial rotor speeds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum InitialRotors {
    /// All at zero.
    #[default]
    Stopped,
    /// All at the hover speed of the plant.
    Hover,
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Write `run.csv`. Default true.
    pub csv: bool,
    /// Write `run.mcap`. Default true.
    pub mcap: bool,
    /// Write `summary.json`. Default true.
    pub summary: bool,
    /// Log every n-th plant step (≥ 1). Default 1.
    #[schemars(range(min = 1))]
    pub decimation: u32,
    /// Rate of the per-row MCAP topics (`/tf`, `/reference/pose`,
    /// `/quadsim/state`), Hz (> 0). Default 100: smooth in Foxglove, a tenth
    /// of the file of a 1 kHz log. The CSV keeps every logged row.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub mcap_rate: f64,
    /// Encoding of `run.mcap`'s messages: `"protobuf"` (Foxglove's SDK, the
    /// default) or `"json"` (hand-written JSON under JSON schemas, about
    /// 2.3 times the size).
    pub mcap_encoding: crate::format::McapEncoding,
    /// CSV columns to write (default all); `t` is always first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub channels: Option<Vec<String>>,
    /// Start of the window the metrics are computed over, s. Default 0.
    #[schemars(range(min = 0))]
    pub metrics_from: f64,
}

impl OutputSpec {
    /// The flag of `format`: whether to write its file. One key per
    /// [`Format`](crate::format::Format), named by its `name`.
    pub fn flag(&self, format: crate::format::Format) -> bool {
        use crate::format::Format;
        match format {
            Format::Csv => self.csv,
            Format::Mcap => self.mcap,
            Format::Summary => self.summary,
        }
    }
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            csv: true,
            mcap: true,
            summary: true,
            decimation: 1,
            mcap_rate: 100.0,
            mcap_encoding: crate::format::McapEncoding::Protobuf,
            channels: None,
            metrics_from: 0.0,
        }
    }
}

/// `[pass]`: criteria checked after the run from `after` on; any one
/// failing makes the exit code 1.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PassSpec {
    /// Time from which the criteria apply, s. Default 0.
    #[serde(default)]
    #[schemars(range(min = 0))]
    pub after: f64,
    /// Largest distance to the position reference, m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_position_error: Option<f64>,
    /// Largest altitude error, m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_altitude_error: Option<f64>,
    /// Largest roll, pitch or yaw error, rad.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_attitude_error: Option<f64>,
    /// Largest tilt, rad.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_tilt: Option<f64>,
    /// The mission must end landed.
    pub landed: Option<bool>,
}

/// `[limits]`: divergence detection.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Largest tilt before the run is stopped as a flip, rad. Default 80°.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_tilt: Option<f64>,
    /// Largest distance to the reference, m. Default 50.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_position_error: Option<f64>,
    /// Largest speed, m/s. Default 50.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_speed: Option<f64>,
    /// Largest body rate, rad/s. Default 50.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_body_rate: Option<f64>,
}

/// For `skip_serializing_if`: a table at its default is left out, so a
/// scenario that does not use it serializes as before.
fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}
