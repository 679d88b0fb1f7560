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
//! seed, never on the number of threads. The base scenario is parsed once,
//! with the fixed overrides set; each run sets its values (and `sim.seed`)
//! on a copy of that document and flies it through
//! [`flight::evaluate`](quad_sim::flight::evaluate) (no log): its row is a
//! projection of that [`Evaluation`](quad_sim::Evaluation). The overrides of
//! [`RunResult::overrides`] (the fixed ones, one `KEY=VALUE` per
//! parameter, `sim.seed=<n>`) passed as `quad run BASE.toml --set ...`
//! replay the run exactly.
//!
//! A run passes when it did not diverge and met the base scenario's `[pass]`
//! criteria. A run whose sampled values the scenario rejects (e.g. a negative
//! mass from a normal law) is recorded as `invalid`, failing, with NaN
//! metrics.

pub mod boundary;
pub mod journal;
pub mod json_schema;
mod law;
pub mod output;
mod quantile;
mod row;
pub mod schema;
mod spec;
pub mod summary;
mod validate;

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

pub use law::{Law, MAX_GRID_VALUES, Parameter, literal};

/// Most worker threads a sweep starts. Runs are CPU-bound: more threads
/// than cores only add scheduling (5000 threads took 24 s for two runs).
pub const MAX_THREADS: usize = 256;
pub use row::{RunEnd, RunMetrics, RunOutcome};

use boundary::Boundary;
use quad_scenario::{Document, KeyPath, Override, ScenarioError};
use quad_sim::sampling as sample;
use quad_sim::simulation::SetupError;
use schema::SweepFile;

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
    Output(#[from] quad_output::OutputError),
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

/// A validated sweep, with its base scenario parsed once.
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
    /// The base scenario with the fixed overrides set: every run starts
    /// from a copy.
    base: Document,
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

/// The key every run sets last.
fn seed_key() -> KeyPath {
    KeyPath::parse("sim.seed").expect("a valid key")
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
        Self::build(text, file, origin, dir, scenario, source, adjust)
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
        let source = scenario_source.to_string();
        Self::build(text, file, origin, dir, scenario, source, adjust)
    }

    /// The sweep document with the `adjust`ments of runs, seed and boundary.
    fn document(text: &str, origin: &str, adjust: &Adjustments) -> Result<SweepFile, SweepError> {
        let mut file: SweepFile = quad_scenario::parse_document(text, origin)?;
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
        text: &str,
        file: SweepFile,
        origin: &str,
        dir: &Path,
        scenario: PathBuf,
        source: String,
        adjust: &Adjustments,
    ) -> Result<Self, SweepError> {
        let parts = spec::Parts::of(file.sweep, text, origin)?;
        let mut overrides = parts.overrides;
        overrides.extend(adjust.overrides.iter().cloned());
        let scenario_origin = scenario.display().to_string();
        // The base, parsed once, located for the load-time errors.
        let mut located = Document::parse(&source, &scenario_origin)?;
        located.apply(&Override::parse_all(&overrides)?)?;
        let sweep = Self {
            name: parts.name,
            origin: origin.to_string(),
            scenario,
            source,
            text: text.to_string(),
            dir: dir.to_path_buf(),
            seed: parts.seed,
            overrides,
            parameters: parts.parameters,
            samples: parts.samples,
            boundary: parts.boundary,
            base: located.clone().without_spans(),
        };
        sweep.validate(&located)?;
        Ok(sweep)
    }

    /// The Python controller the base scenario names (`controller.kind =
    /// "python"`), which its runs fly: quad-py's sweeps build it, `quad
    /// sweep` refuses the sweep.
    pub fn python_controller(&self) -> Option<quad_scenario::controller::PythonController> {
        self.base.scenario().ok().and_then(|s| s.python_controller)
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

    /// Number of grid points (1 without grid parameters).
    pub fn grid_points(&self) -> usize {
        spec::grid_points(&self.parameters).unwrap_or(usize::MAX)
    }

    /// Total number of Monte Carlo runs (0 for a sweep with only a
    /// boundary search).
    pub fn runs(&self) -> usize {
        self.grid_points().saturating_mul(self.samples)
    }

    /// The parameter values of run `index`.
    pub fn values(&self, index: usize) -> Vec<f64> {
        let mut point = index / self.samples.max(1);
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

    /// The overrides that replay run `index`: fixed, parameters, `sim.seed`.
    pub fn run_overrides(&self, index: usize) -> (u64, Vec<f64>, Vec<String>) {
        let seed = sample::run_seed(self.seed, index);
        let values = self.values(index);
        let set = self.replay(&values, seed);
        (seed, values, set)
    }

    fn replay(&self, values: &[f64], seed: u64) -> Vec<String> {
        let mut set = self.overrides.clone();
        set.extend(
            self.parameters
                .iter()
                .zip(values)
                .map(|(p, v)| format!("{}={}", p.key, literal(*v))),
        );
        set.push(format!("sim.seed={seed}"));
        set
    }

    /// Flies run `index`.
    pub fn run_one(&self, index: usize) -> RunResult {
        let seed = sample::run_seed(self.seed, index);
        let values = self.values(index);
        let outcome = self.fly(|doc| {
            for (p, v) in self.parameters.iter().zip(&values) {
                doc.set_value(&p.path, toml::Value::Float(*v))?;
            }
            doc.set_value(&seed_key(), toml::Value::Integer(seed as i64))
        });
        RunResult {
            index,
            seed,
            overrides: self.replay(&values, seed),
            values,
            outcome,
        }
    }

    /// [`Sweep::run_one`] with `evaluate` flying run `index`'s plan instead
    /// of [`quad_scenario::Plan::evaluate`]: a run with another controller
    /// (a Python one, built for the run by quad-py). A run whose plan does
    /// not validate is a row of its error, as in [`Sweep::run_one`]; an
    /// error of `evaluate` ends the sweep.
    ///
    /// # Errors
    ///
    /// `evaluate`'s.
    pub fn run_one_with<E>(
        &self,
        index: usize,
        evaluate: impl FnOnce(&quad_scenario::Plan) -> Result<quad_sim::Evaluation, E>,
    ) -> Result<RunResult, E> {
        let seed = sample::run_seed(self.seed, index);
        let values = self.values(index);
        let mut doc = self.base.clone();
        let planned = (|| {
            for (p, v) in self.parameters.iter().zip(&values) {
                doc.set_value(&p.path, toml::Value::Float(*v))?;
            }
            doc.set_value(&seed_key(), toml::Value::Integer(seed as i64))?;
            doc.plan()
        })();
        let outcome = match planned {
            Ok(plan) => RunOutcome::of(&evaluate(&plan)?),
            Err(e) => RunOutcome::invalid(e.to_string()),
        };
        Ok(RunResult {
            index,
            seed,
            overrides: self.replay(&values, seed),
            values,
            outcome,
        })
    }

    /// Flies the base scenario (with the fixed overrides) after `set` has
    /// set its values on a copy of it.
    pub(crate) fn fly(
        &self,
        set: impl FnOnce(&mut Document) -> Result<(), ScenarioError>,
    ) -> RunOutcome {
        let mut doc = self.base.clone();
        let plan = match set(&mut doc).and_then(|()| doc.plan()) {
            Ok(plan) => plan,
            Err(e) => return RunOutcome::invalid(e.to_string()),
        };
        match plan.evaluate() {
            Ok(evaluation) => RunOutcome::of(&evaluation),
            Err(e) => RunOutcome::invalid(e.to_string()),
        }
    }

    /// Flies the base scenario with `overrides` (`KEY=VALUE`, after the
    /// fixed ones), as `quad run BASE --set ...` would.
    pub fn evaluate(&self, overrides: &[String]) -> RunOutcome {
        match Override::parse_all(overrides) {
            Ok(sets) => self.fly(|doc| doc.apply(&sets)),
            Err(e) => RunOutcome::invalid(e.to_string()),
        }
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
        let never = AtomicBool::new(false);
        Ok(self
            .run_range_until(range, threads, progress, &never)?
            .expect("`never` is never set"))
    }

    /// [`Sweep::run_range`], but `Ok(None)` once `stop` is set (by another
    /// thread: a Ctrl-C handler): runs not yet started are skipped, the
    /// ones in flight finish (a run is milliseconds to seconds).
    ///
    /// # Errors
    ///
    /// See [`Sweep::run_range`].
    pub fn run_range_until(
        &self,
        range: Range<usize>,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
        stop: &AtomicBool,
    ) -> Result<Option<Vec<RunResult>>, SweepError> {
        let mut all = Vec::new();
        let done = self.run_batches(range.clone(), range.len(), threads, progress, stop, |b| {
            all = b;
            Ok::<_, SweepError>(())
        })?;
        Ok(done.then_some(all))
    }

    /// Flies the runs `range` as [`Sweep::run_range_until`] does, `batch`
    /// runs at a time on one pool of `threads` workers, handing each
    /// finished batch (in index order) to `each`: what `quad sweep` journals
    /// and what lets a huge run count start at once. Returns `false` when
    /// `stop` was set (the batch in flight is dropped).
    ///
    /// # Errors
    ///
    /// See [`Sweep::run_range`]; and `each`'s error, which ends the runs.
    pub fn run_batches<E: From<SweepError>>(
        &self,
        range: Range<usize>,
        batch: usize,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
        stop: &AtomicBool,
        mut each: impl FnMut(Vec<RunResult>) -> Result<(), E>,
    ) -> Result<bool, E> {
        if range.start > range.end || range.end > self.runs() {
            return Err(SweepError::Range {
                start: range.start,
                end: range.end,
                runs: self.runs(),
            }
            .into());
        }
        let pool = match threads {
            None => None,
            Some(n) if n == 0 || n > MAX_THREADS => {
                return Err(SweepError::Threads {
                    threads: n,
                    message: format!("the thread count must be 1 to {MAX_THREADS}"),
                }
                .into());
            }
            Some(n) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| SweepError::Threads {
                        threads: n,
                        message: e.to_string(),
                    })?,
            ),
        };
        let mut from = range.start;
        while from < range.end {
            let to = from.saturating_add(batch.max(1)).min(range.end);
            let fly = || {
                (from..to)
                    .into_par_iter()
                    .map(|i| {
                        if stop.load(Ordering::Relaxed) {
                            return None;
                        }
                        let r = self.run_one(i);
                        progress();
                        Some(r)
                    })
                    .collect::<Option<Vec<_>>>()
            };
            let runs = match &pool {
                Some(pool) => pool.install(fly),
                None => fly(),
            };
            let Some(runs) = runs else {
                return Ok(false);
            };
            each(runs)?;
            from = to;
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests;
