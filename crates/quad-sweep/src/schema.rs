//! The sweep file's schema: `[sweep]`, `[[sweep.parameter]]` and
//! `[sweep.boundary]`, as written. [`Sweep::parse`](crate::Sweep::parse) validates it.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A sweep file: one `[sweep]` table.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The `[sweep]` table.
    pub sweep: SweepSpec,
}

/// `[sweep]`.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Name of the sweep (default output folder `out/<name>/`).
    pub name: String,
    /// The base scenario, relative to the sweep file.
    pub scenario: String,
    /// Random samples, a count (per grid point when grid parameters are
    /// present; with grid parameters only, absent or their number of points).
    #[schemars(range(min = 1))]
    pub runs: Option<usize>,
    /// Master seed, 0 to 2^63 − 1 (a TOML integer); every run's `sim.seed` derives from it and
    /// the run index. Default 0.
    #[serde(default)]
    #[schemars(range(max = i64::MAX))]
    pub seed: u64,
    /// Fixed overrides applied to every run, `"dotted.key" = value`.
    #[serde(default)]
    #[schemars(with = "BTreeMap<String, serde_json::Value>")]
    pub overrides: BTreeMap<String, toml::Value>,
    /// The varied parameters.
    #[serde(default)]
    pub parameter: Vec<ParameterSpec>,
    /// An optional failure-boundary search, run after the Monte Carlo runs
    /// (`quad sweep --boundary KEY ...` replaces it and runs only the
    /// search).
    pub boundary: Option<BoundarySpec>,
}

/// How a parameter is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DistributionKind {
    /// Uniform in `[low, high]`.
    Uniform,
    /// Gaussian with `mean` and `std`.
    Normal,
    /// `exp` of a uniform in `[ln low, ln high]` (`0 < low < high`).
    LogUniform,
    /// Every value of `values`, or `count` evenly spaced values from `low` to
    /// `high`; grid parameters form a Cartesian product.
    Grid,
}

/// `[[sweep.parameter]]`.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Dotted scenario key, e.g. `vehicle.mass` or `wind.mean[0]`.
    pub key: String,
    /// How the value is drawn.
    pub distribution: DistributionKind,
    /// Lower bound (uniform, log_uniform, grid with count), in the key's
    /// unit.
    pub low: Option<f64>,
    /// Upper bound (uniform, log_uniform, grid with count), in the key's
    /// unit; at least `low`.
    pub high: Option<f64>,
    /// Mean (normal), in the key's unit.
    pub mean: Option<f64>,
    /// Standard deviation (normal), in the key's unit, ≥ 0.
    #[schemars(range(min = 0))]
    pub std: Option<f64>,
    /// Explicit grid values (grid), in the key's unit.
    #[schemars(length(min = 1))]
    pub values: Option<Vec<f64>>,
    /// Number of grid values from `low` to `high` (grid).
    #[schemars(range(min = 1, max = super::MAX_GRID_VALUES))]
    pub count: Option<usize>,
}

/// `[sweep.boundary]`: bisection on one parameter between a passing and a
/// failing value.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// Dotted scenario key.
    pub key: String,
    /// The value expected to pass (e.g. no disturbance), in the key's unit.
    pub from: f64,
    /// The value expected to fail, in the key's unit; differs from `from`.
    pub to: f64,
    /// Width of the final bracket, in the key's unit (> 0); default
    /// |to - from| / 1000.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub tolerance: Option<f64>,
    /// Alternative `KEY=VALUE` overrides (e.g. controller options); the
    /// search runs once per option. Empty: once, with the base scenario.
    #[serde(default)]
    pub options: Vec<String>,
}
