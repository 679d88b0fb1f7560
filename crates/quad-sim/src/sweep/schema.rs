//! The sweep file's schema: `[sweep]`, `[[sweep.parameter]]` and
//! `[sweep.boundary]`, as written. [`super::Sweep::from_spec`] validates it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A sweep file: one `[sweep]` table.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The `[sweep]` table.
    pub sweep: SweepSpec,
}

/// `[sweep]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Name of the sweep (default output folder `out/<name>/`).
    pub name: String,
    /// The base scenario, relative to the sweep file.
    pub scenario: String,
    /// Random samples (per grid point when grid parameters are present).
    pub runs: Option<usize>,
    /// Master seed; every run's `sim.seed` derives from it and the run index.
    #[serde(default)]
    pub seed: u64,
    /// Fixed overrides applied to every run, `"dotted.key" = value`.
    #[serde(default)]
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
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
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Dotted scenario key, e.g. `vehicle.mass` or `wind.mean[0]`.
    pub key: String,
    /// How the value is drawn.
    pub distribution: DistributionKind,
    /// Lower bound (uniform, log_uniform, grid with count).
    pub low: Option<f64>,
    /// Upper bound (uniform, log_uniform, grid with count).
    pub high: Option<f64>,
    /// Mean (normal).
    pub mean: Option<f64>,
    /// Standard deviation (normal).
    pub std: Option<f64>,
    /// Explicit grid values (grid).
    pub values: Option<Vec<f64>>,
    /// Number of grid values from `low` to `high` (grid).
    pub count: Option<usize>,
}

/// `[sweep.boundary]`: bisection on one parameter between a passing and a
/// failing value.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// Dotted scenario key.
    pub key: String,
    /// The value expected to pass (e.g. no disturbance).
    pub from: f64,
    /// The value expected to fail.
    pub to: f64,
    /// Width of the final bracket [default: |to - from| / 1000].
    pub tolerance: Option<f64>,
    /// Alternative `KEY=VALUE` overrides (e.g. controller options); the
    /// search runs once per option. Empty: once, with the base scenario.
    #[serde(default)]
    pub options: Vec<String>,
}
