//! Monte Carlo sweeps over a base scenario: a sweep file (`[sweep]`, see
//! [`schema`]) names the scenario, fixed overrides and the varied
//! parameters; [`Sweep::run`] flies every run in parallel (rayon) and
//! [`output`] writes `runs.csv` and `sweep.json`; [`boundary`] bisects one
//! parameter for the value at which the pass criteria start to fail.
//!
//! # Runs
//!
//! Grid parameters form a Cartesian product (first parameter slowest). Random
//! parameters (uniform, normal, log_uniform) draw `runs` samples; with grid
//! parameters too, each grid point gets `runs` random samples, so there are
//! `grid points × runs` runs. With only grid parameters `runs` must be absent
//! or equal to the number of grid points; with none at all, `runs` runs
//! differ only in their seed (and a sweep with only a `[sweep.boundary]`
//! may leave `runs` out: it has no Monte Carlo runs).
//!
//! Run `i` gets `sim.seed` = [`sample::run_seed`]`(seed, i)` and its random
//! values from a stream of its own, so results depend only on the master
//! seed, never on the number of threads. Every run is the base scenario with
//! the overrides of [`RunResult::overrides`], in order: the fixed overrides,
//! one `KEY=VALUE` per parameter, and `sim.seed=<n>`; passing them as
//! `quad run BASE.toml --set ...` replays the run exactly.
//!
//! A run passes when it did not diverge and met the base scenario's `[pass]`
//! criteria. A run whose sampled values the scenario rejects (e.g. a negative
//! mass from a normal law) is recorded as `invalid`, failing, with NaN
//! metrics.

pub mod boundary;
pub mod output;
mod row;
pub mod sample;
pub mod schema;

pub use row::{RunEnd, RunMetrics, RunOutcome};

use std::ops::Range;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::flight;
use crate::scenario::{self, ScenarioError};
use crate::simulation::{SetupError, Simulation};
use schema::{DistributionKind, ParameterSpec, SweepFile, SweepSpec};

/// A sweep could not be read, validated, run or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The sweep file or the base scenario could not be read, parsed or
    /// validated (the message names the file, line and key).
    #[error("{0}")]
    Scenario(Box<ScenarioError>),
    /// A parameter's (or the boundary's) key is not valid in the base
    /// scenario.
    #[error("{origin}: `{field}` = \"{key}\" cannot be set in the base scenario:\n{source}")]
    Key {
        /// The sweep file.
        origin: String,
        /// Where the key is in the sweep file, e.g. `sweep.parameter[1].key`.
        field: String,
        /// The key.
        key: String,
        /// What the scenario said.
        #[source]
        source: Box<ScenarioError>,
    },
    /// The base scenario was refused when its simulation was built.
    #[error("{origin}: {source}")]
    Setup {
        /// The scenario file.
        origin: String,
        /// Why.
        #[source]
        source: SetupError,
    },
    /// The worker thread pool could not be built.
    #[error("cannot start {threads} worker threads: {message}")]
    Threads {
        /// Requested threads.
        threads: usize,
        /// Why not.
        message: String,
    },
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// A range of run indices beyond the sweep's runs.
    #[error("runs {start}..{end} are not runs of this sweep: it has {runs} (indices 0..{runs})")]
    Range {
        /// First index asked for.
        start: usize,
        /// One past the last index asked for.
        end: usize,
        /// The sweep's number of runs.
        runs: usize,
    },
}

impl From<ScenarioError> for SweepError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(Box::new(e))
    }
}

/// How a parameter's values are chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Law {
    /// Uniform in `[low, high]`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Gaussian.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (≥ 0).
        std: f64,
    },
    /// Log-uniform in `[low, high]`, `0 < low`.
    LogUniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Every listed value.
    Grid(Vec<f64>),
}

impl Law {
    /// A value the scenario is checked with at load time.
    fn representative(&self) -> f64 {
        match self {
            Law::Uniform { low, high } => 0.5 * (low + high),
            Law::Normal { mean, .. } => *mean,
            Law::LogUniform { low, high } => (low * high).sqrt(),
            Law::Grid(v) => v[0],
        }
    }

    fn draw(&self, stream: &mut sample::Stream) -> f64 {
        match *self {
            Law::Uniform { low, high } => (low + stream.unit() * (high - low)).clamp(low, high),
            Law::Normal { mean, std } => mean + std * stream.normal(),
            Law::LogUniform { low, high } => {
                let (a, b) = (low.ln(), high.ln());
                (a + stream.unit() * (b - a)).exp().clamp(low, high)
            }
            Law::Grid(_) => unreachable!("grid values are not drawn"),
        }
    }
}

/// One varied parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Dotted scenario key.
    pub key: String,
    /// Its law.
    pub law: Law,
}

/// The failure-boundary search of a sweep (`[sweep.boundary]` or `quad
/// sweep --boundary`).
#[derive(Clone, Debug, PartialEq)]
pub struct Boundary {
    /// Dotted scenario key.
    pub key: String,
    /// Value expected to pass.
    pub from: f64,
    /// Value expected to fail.
    pub to: f64,
    /// Width of the final bracket (> 0).
    pub tolerance: f64,
    /// Alternative overrides, one search each (empty: one search).
    pub options: Vec<String>,
}

/// A validated sweep, with its base scenario's text.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// Name (default output folder).
    pub name: String,
    /// The sweep file, for messages.
    pub origin: String,
    /// The base scenario's path (relative to the sweep file, resolved).
    pub scenario: PathBuf,
    source: String,
    text: String,
    dir: PathBuf,
    /// Master seed.
    pub seed: u64,
    /// Fixed overrides of every run, `KEY=VALUE`.
    pub overrides: Vec<String>,
    /// Varied parameters, in file order.
    pub parameters: Vec<Parameter>,
    /// Random samples per grid point.
    pub samples: usize,
    /// The boundary search, if configured.
    pub boundary: Option<Boundary>,
}

/// Changes to a sweep file given on the command line.
#[derive(Clone, Debug, Default)]
pub struct Adjustments {
    /// Replaces `sweep.runs`.
    pub runs: Option<usize>,
    /// Replaces `sweep.seed`.
    pub seed: Option<u64>,
    /// More fixed overrides, after the file's.
    pub overrides: Vec<String>,
    /// Replaces `[sweep.boundary]`.
    pub boundary: Option<schema::BoundarySpec>,
}

/// The result of one run: a row of `runs.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Run index, from 0.
    pub index: usize,
    /// Its `sim.seed`.
    pub seed: u64,
    /// Parameter values, in the order of [`Sweep::parameters`].
    pub values: Vec<f64>,
    /// How it ended, what happened, the verdict and the metrics.
    pub outcome: RunOutcome,
    /// The overrides that replay the run on the base scenario.
    pub overrides: Vec<String>,
}

/// A value as a TOML literal that parses back to the same `f64`.
pub fn literal(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        // Debug prints the shortest text that round-trips, with a `.0` or
        // an exponent, always a TOML float.
        format!("{x:?}")
    }
}

/// `a/b/../c` as `a/c` (lexically: for messages and replay commands).
fn normalize(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            c => out.push(c),
        }
    }
    if out.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        out
    }
}

fn flatten(prefix: &str, value: &toml::Value, out: &mut Vec<String>) {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                flatten(&format!("{prefix}.{k}"), v, out);
            }
        }
        v => out.push(format!("{prefix}={v}")),
    }
}

impl Sweep {
    /// Reads the sweep file at `path` and its base scenario, applies the
    /// command-line `adjust`ments and validates everything (every key is
    /// tried on the base scenario).
    ///
    /// # Errors
    ///
    /// [`SweepError::Scenario`] (the file, the line, the key),
    /// [`SweepError::Key`] or [`SweepError::Setup`].
    pub fn load(path: &Path, adjust: &Adjustments) -> Result<Self, SweepError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: origin.clone(),
            message: e.to_string(),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, &origin, base, adjust)
    }

    /// Parses sweep text; `origin` names it, `dir` is the folder the base
    /// scenario's path is relative to.
    ///
    /// # Errors
    ///
    /// See [`Sweep::load`].
    pub fn parse(
        text: &str,
        origin: &str,
        dir: &Path,
        adjust: &Adjustments,
    ) -> Result<Self, SweepError> {
        let file = Self::document(text, origin, adjust)?;
        let scenario = normalize(&dir.join(&file.sweep.scenario));
        let source = std::fs::read_to_string(&scenario).map_err(|e| ScenarioError::Io {
            path: scenario.display().to_string(),
            message: format!("{e} (the base scenario `sweep.scenario` of {origin})"),
        })?;
        Self::build((text, file), origin, dir, scenario, source, adjust)
    }

    /// Like [`Sweep::parse`], with the base scenario's TOML text given as
    /// `scenario_source` instead of read from disk: nothing is read, so a
    /// sweep can be rebuilt where its files are not (another process or
    /// machine) from [`Sweep::text`], [`Sweep::origin`], [`Sweep::dir`] and
    /// [`Sweep::scenario_source`] (and the same `adjust`). `dir` only names
    /// the base scenario (`dir` joined with `sweep.scenario`) in messages,
    /// summaries and replay commands, as [`Sweep::parse`] would.
    ///
    /// # Errors
    ///
    /// See [`Sweep::load`].
    pub fn from_texts(
        text: &str,
        origin: &str,
        dir: &Path,
        scenario_source: &str,
        adjust: &Adjustments,
    ) -> Result<Self, SweepError> {
        let file = Self::document(text, origin, adjust)?;
        let scenario = normalize(&dir.join(&file.sweep.scenario));
        Self::build(
            (text, file),
            origin,
            dir,
            scenario,
            scenario_source.to_string(),
            adjust,
        )
    }

    /// The sweep document with the `adjust`ments of runs, seed and boundary.
    fn document(text: &str, origin: &str, adjust: &Adjustments) -> Result<SweepFile, SweepError> {
        let mut file: SweepFile = scenario::parse_document(text, origin)?;
        if let Some(runs) = adjust.runs {
            file.sweep.runs = Some(runs);
        }
        if let Some(seed) = adjust.seed {
            file.sweep.seed = seed;
        }
        if adjust.boundary.is_some() {
            file.sweep.boundary = adjust.boundary.clone();
        }
        Ok(file)
    }

    fn build(
        (text, file): (&str, SweepFile),
        origin: &str,
        dir: &Path,
        scenario: PathBuf,
        source: String,
        adjust: &Adjustments,
    ) -> Result<Self, SweepError> {
        let mut sweep = Self::from_spec(file.sweep, origin, scenario, source)?;
        sweep.text = text.to_string();
        sweep.dir = dir.to_path_buf();
        sweep.overrides.extend(adjust.overrides.iter().cloned());
        sweep.validate()?;
        Ok(sweep)
    }

    fn from_spec(
        spec: SweepSpec,
        origin: &str,
        scenario: PathBuf,
        source: String,
    ) -> Result<Self, SweepError> {
        let invalid = |key: String, value: String, allowed: &str| -> SweepError {
            ScenarioError::Invalid {
                origin: origin.to_string(),
                key,
                value,
                allowed: allowed.to_string(),
            }
            .into()
        };
        if spec.name.trim().is_empty() || spec.name.contains(['/', '\\']) {
            return Err(invalid(
                "sweep.name".into(),
                format!("{:?}", spec.name),
                "must be a non-empty name without path separators",
            ));
        }
        let mut overrides = Vec::new();
        for (k, v) in &spec.overrides {
            flatten(k, v, &mut overrides);
        }
        let mut parameters = Vec::new();
        for (i, p) in spec.parameter.iter().enumerate() {
            parameters.push(Parameter {
                key: p.key.trim().to_string(),
                law: law(p, &format!("sweep.parameter[{i}]"), &invalid)?,
            });
        }
        let grid: usize = parameters
            .iter()
            .filter_map(|p| match &p.law {
                Law::Grid(v) => Some(v.len()),
                _ => None,
            })
            .product();
        let any_grid = parameters.iter().any(|p| matches!(p.law, Law::Grid(_)));
        let any_random = parameters.iter().any(|p| !matches!(p.law, Law::Grid(_)));
        let samples = match (any_grid, any_random, spec.runs) {
            (_, _, Some(0)) => {
                return Err(invalid(
                    "sweep.runs".into(),
                    "0".into(),
                    "must be at least 1",
                ));
            }
            (true, false, None) => 1,
            (true, false, Some(n)) if n == grid => 1,
            (true, false, Some(n)) => {
                return Err(invalid(
                    "sweep.runs".into(),
                    n.to_string(),
                    &format!(
                        "must be absent or equal to the number of grid points ({grid}) when every parameter is a grid"
                    ),
                ));
            }
            (_, _, Some(n)) => n,
            // A boundary-only sweep: no Monte Carlo runs.
            (false, false, None) if spec.boundary.is_some() => 0,
            (_, _, None) => {
                return Err(ScenarioError::Invalid {
                    origin: origin.to_string(),
                    key: "sweep.runs".into(),
                    value: "missing".into(),
                    allowed: "is required with random parameters (or none): the number of samples"
                        .into(),
                }
                .into());
            }
        };
        let boundary = spec
            .boundary
            .map(|b| -> Result<Boundary, SweepError> {
                if !(b.from.is_finite() && b.to.is_finite()) || b.from == b.to {
                    return Err(invalid(
                        "sweep.boundary.to".into(),
                        literal(b.to),
                        "must be finite and differ from `from`",
                    ));
                }
                let tolerance = b.tolerance.unwrap_or((b.to - b.from).abs() / 1000.0);
                if !(tolerance > 0.0 && tolerance.is_finite()) {
                    return Err(invalid(
                        "sweep.boundary.tolerance".into(),
                        literal(tolerance),
                        "must be a positive number",
                    ));
                }
                Ok(Boundary {
                    key: b.key.trim().to_string(),
                    from: b.from,
                    to: b.to,
                    tolerance,
                    options: b.options,
                })
            })
            .transpose()?;
        Ok(Self {
            name: spec.name,
            origin: origin.to_string(),
            scenario,
            source,
            text: String::new(),
            dir: PathBuf::new(),
            seed: spec.seed,
            overrides,
            parameters,
            samples,
            boundary,
        })
    }

    /// The base scenario's path as text (for errors and replay commands).
    pub fn scenario_origin(&self) -> String {
        self.scenario.display().to_string()
    }

    /// The sweep file's text, as read or given.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The folder the sweep's `scenario` path is relative to (the sweep
    /// file's folder).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The base scenario's TOML text, as read when the sweep was loaded
    /// (with [`Sweep::from_texts`], it rebuilds the sweep without files).
    pub fn scenario_source(&self) -> &str {
        &self.source
    }

    /// Tries the base scenario with the fixed overrides, then with each key.
    fn validate(&self) -> Result<(), SweepError> {
        let origin = self.scenario_origin();
        let plan = scenario::parse(&self.source, &origin, &self.overrides)?.plan(&origin)?;
        Simulation::new(plan.setup).map_err(|source| SweepError::Setup {
            origin: origin.clone(),
            source,
        })?;
        let mut keys: Vec<(String, String, f64)> = self
            .parameters
            .iter()
            .enumerate()
            .map(|(i, p)| {
                (
                    format!("sweep.parameter[{i}].key"),
                    p.key.clone(),
                    p.law.representative(),
                )
            })
            .collect();
        if let Some(b) = &self.boundary {
            keys.push(("sweep.boundary.key".into(), b.key.clone(), b.from));
            for (i, option) in b.options.iter().enumerate() {
                let mut set = self.overrides.clone();
                set.push(option.clone());
                scenario::parse(&self.source, &origin, &set)
                    .and_then(|s| s.plan(&origin))
                    .map_err(|e| SweepError::Key {
                        origin: self.origin.clone(),
                        field: format!("sweep.boundary.options[{i}]"),
                        key: option.clone(),
                        source: Box::new(e),
                    })?;
            }
        }
        for (field, key, value) in keys {
            let mut set = self.overrides.clone();
            set.push(format!("{key}={}", literal(value)));
            scenario::parse(&self.source, &origin, &set)
                .and_then(|s| s.plan(&origin))
                .map_err(|e| SweepError::Key {
                    origin: self.origin.clone(),
                    field,
                    key,
                    source: Box::new(e),
                })?;
        }
        Ok(())
    }

    /// Number of grid points (1 without grid parameters).
    pub fn grid_points(&self) -> usize {
        self.parameters
            .iter()
            .filter_map(|p| match &p.law {
                Law::Grid(v) => Some(v.len()),
                _ => None,
            })
            .product()
    }

    /// Total number of Monte Carlo runs (0 for a sweep with only a
    /// boundary search).
    pub fn runs(&self) -> usize {
        self.grid_points() * self.samples
    }

    /// The parameter values of run `index`.
    pub fn values(&self, index: usize) -> Vec<f64> {
        let mut point = index / self.samples;
        let mut values = vec![0.0; self.parameters.len()];
        // Mixed radix, last grid parameter fastest.
        for (i, p) in self.parameters.iter().enumerate().rev() {
            if let Law::Grid(v) = &p.law {
                values[i] = v[point % v.len()];
                point /= v.len();
            }
        }
        let mut stream = sample::Stream::for_run(self.seed, index);
        for (i, p) in self.parameters.iter().enumerate() {
            if !matches!(p.law, Law::Grid(_)) {
                values[i] = p.law.draw(&mut stream);
            }
        }
        values
    }

    /// The overrides of run `index`: fixed, parameters, `sim.seed`.
    pub fn run_overrides(&self, index: usize) -> (u64, Vec<f64>, Vec<String>) {
        let seed = sample::run_seed(self.seed, index);
        let values = self.values(index);
        let mut set = self.overrides.clone();
        set.extend(
            self.parameters
                .iter()
                .zip(&values)
                .map(|(p, v)| format!("{}={}", p.key, literal(*v))),
        );
        set.push(format!("sim.seed={seed}"));
        (seed, values, set)
    }

    /// Flies run `index`.
    pub fn run_one(&self, index: usize) -> RunResult {
        let (seed, values, overrides) = self.run_overrides(index);
        RunResult {
            index,
            seed,
            values,
            outcome: self.evaluate(&overrides),
            overrides,
        }
    }

    /// Flies the base scenario with `overrides`.
    pub fn evaluate(&self, overrides: &[String]) -> RunOutcome {
        evaluate(&self.source, &self.scenario_origin(), overrides)
    }

    /// Flies every run in parallel on `threads` worker threads (the global
    /// rayon pool when `None`), calling `progress` after each run; returns
    /// the results in run order.
    ///
    /// # Errors
    ///
    /// [`SweepError::Threads`] when the pool cannot be built.
    pub fn run(
        &self,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<RunResult>, SweepError> {
        self.run_range(0..self.runs(), threads, progress)
    }

    /// Flies the runs `range` (indices, within `0..`[`Sweep::runs`]) as
    /// [`Sweep::run`] does. A run depends only on the master seed and its
    /// index, so the batches `0..a`, `a..b`, ..., `..runs()` put end to
    /// end give exactly the rows of [`Sweep::run`], whatever the split and
    /// wherever each batch ran.
    ///
    /// # Errors
    ///
    /// [`SweepError::Range`] when `range` goes past the last run (or ends
    /// before it starts), [`SweepError::Threads`] when the pool cannot be
    /// built.
    pub fn run_range(
        &self,
        range: Range<usize>,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<RunResult>, SweepError> {
        if range.start > range.end || range.end > self.runs() {
            return Err(SweepError::Range {
                start: range.start,
                end: range.end,
                runs: self.runs(),
            });
        }
        let all = || {
            range
                .clone()
                .into_par_iter()
                .map(|i| {
                    let r = self.run_one(i);
                    progress();
                    r
                })
                .collect()
        };
        match threads {
            None => Ok(all()),
            Some(n) => {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| SweepError::Threads {
                        threads: n,
                        message: e.to_string(),
                    })?;
                Ok(pool.install(all))
            }
        }
    }
}

fn law(
    p: &ParameterSpec,
    at: &str,
    invalid: &dyn Fn(String, String, &str) -> SweepError,
) -> Result<Law, SweepError> {
    let need = |v: Option<f64>, name: &str| -> Result<f64, SweepError> {
        match v {
            Some(x) if x.is_finite() => Ok(x),
            Some(x) => Err(invalid(
                format!("{at}.{name}"),
                literal(x),
                "must be a finite number",
            )),
            None => Err(invalid(
                format!("{at}.{name}"),
                "missing".into(),
                &format!(
                    "is required by distribution = {:?}",
                    name_of(p.distribution)
                ),
            )),
        }
    };
    let refuse = |present: bool, name: &str| -> Result<(), SweepError> {
        if present {
            Err(invalid(
                format!("{at}.{name}"),
                String::new(),
                &format!(
                    "is not used by distribution = {:?}",
                    name_of(p.distribution)
                ),
            ))
        } else {
            Ok(())
        }
    };
    let ordered = |low: f64, high: f64| -> Result<(), SweepError> {
        if low <= high {
            Ok(())
        } else {
            Err(invalid(
                format!("{at}.high"),
                literal(high),
                &format!("must be at least low = {}", literal(low)),
            ))
        }
    };
    Ok(match p.distribution {
        DistributionKind::Uniform | DistributionKind::LogUniform => {
            refuse(p.mean.is_some(), "mean")?;
            refuse(p.std.is_some(), "std")?;
            refuse(p.values.is_some(), "values")?;
            refuse(p.count.is_some(), "count")?;
            let (low, high) = (need(p.low, "low")?, need(p.high, "high")?);
            ordered(low, high)?;
            if p.distribution == DistributionKind::Uniform {
                Law::Uniform { low, high }
            } else {
                if low <= 0.0 {
                    return Err(invalid(
                        format!("{at}.low"),
                        literal(low),
                        "must be positive for log_uniform",
                    ));
                }
                Law::LogUniform { low, high }
            }
        }
        DistributionKind::Normal => {
            refuse(p.low.is_some(), "low")?;
            refuse(p.high.is_some(), "high")?;
            refuse(p.values.is_some(), "values")?;
            refuse(p.count.is_some(), "count")?;
            let (mean, std) = (need(p.mean, "mean")?, need(p.std, "std")?);
            if std < 0.0 {
                return Err(invalid(
                    format!("{at}.std"),
                    literal(std),
                    "must not be negative",
                ));
            }
            Law::Normal { mean, std }
        }
        DistributionKind::Grid => {
            refuse(p.mean.is_some(), "mean")?;
            refuse(p.std.is_some(), "std")?;
            match (&p.values, p.count) {
                (Some(values), None) if p.low.is_none() && p.high.is_none() => {
                    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
                        return Err(invalid(
                            format!("{at}.values"),
                            "[]".into(),
                            "must list at least one finite value",
                        ));
                    }
                    Law::Grid(values.clone())
                }
                (None, Some(count)) => {
                    let (low, high) = (need(p.low, "low")?, need(p.high, "high")?);
                    ordered(low, high)?;
                    if count == 0 {
                        return Err(invalid(
                            format!("{at}.count"),
                            "0".into(),
                            "must be at least 1",
                        ));
                    }
                    Law::Grid(
                        (0..count)
                            .map(|i| {
                                if count == 1 {
                                    low
                                } else {
                                    low + (high - low) * i as f64 / (count - 1) as f64
                                }
                            })
                            .collect(),
                    )
                }
                _ => {
                    return Err(invalid(
                        format!("{at}.values"),
                        String::new(),
                        "a grid needs either `values = [...]` or `low`, `high` and `count`",
                    ));
                }
            }
        }
    })
}

fn name_of(d: DistributionKind) -> &'static str {
    match d {
        DistributionKind::Uniform => "uniform",
        DistributionKind::Normal => "normal",
        DistributionKind::LogUniform => "log_uniform",
        DistributionKind::Grid => "grid",
    }
}

/// Parses `source` with `overrides`, plans, flies and evaluates it.
pub fn evaluate(source: &str, origin: &str, overrides: &[String]) -> RunOutcome {
    let plan = match scenario::parse(source, origin, overrides).and_then(|s| s.plan(origin)) {
        Ok(p) => p,
        Err(e) => return RunOutcome::invalid(e.to_string()),
    };
    match flight::evaluate(&plan) {
        Ok(evaluation) => RunOutcome::of(&evaluation),
        Err(e) => RunOutcome::invalid(e.to_string()),
    }
}

#[cfg(test)]
mod tests;
