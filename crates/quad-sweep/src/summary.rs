//! `sweep.json`: the success rate, each metric's percentiles and the worst
//! runs, computed from a [`RunSource`] in bounded memory, so that the same
//! code summarises a sweep held in memory (Python's `SweepResult`) and one
//! read back from its journal on disk (`quad sweep`, whatever its size).

use std::cmp::Ordering;

use serde::Serialize;

use super::journal::JournalError;
use super::quantile::{self, Spread};
use super::{RunEnd, RunMetrics, RunResult, Sweep};

/// How many of the worst runs `sweep.json` lists.
pub const WORST: usize = 5;

/// A sweep's runs, visited in index order as many times as a reader needs:
/// results in memory, or a journal on disk ([`super::journal::JournalRuns`]).
pub trait RunSource {
    /// Calls `f` with every run, in index order.
    ///
    /// # Errors
    ///
    /// A journal that cannot be read back.
    fn for_each(&self, f: &mut dyn FnMut(&RunResult)) -> Result<(), JournalError>;
}

impl RunSource for [RunResult] {
    fn for_each(&self, f: &mut dyn FnMut(&RunResult)) -> Result<(), JournalError> {
        self.iter().for_each(f);
        Ok(())
    }
}

/// Percentiles per metric, serialized as a JSON object in column order.
#[derive(Clone, Debug, PartialEq)]
pub struct Spreads(pub Vec<(String, Spread)>);

impl Serialize for Spreads {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// A run of the worst list.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorstRun {
    /// Run index.
    pub index: usize,
    /// Its `sim.seed`.
    pub seed: u64,
    /// `completed`, `landed`, `diverged` or `invalid`.
    pub termination: RunEnd,
    /// Whether it passed.
    pub passed: bool,
    /// Its largest position error, m.
    pub position_max_error: Option<f64>,
    /// What happened.
    pub message: String,
    /// `--set` overrides that replay it on the base scenario.
    pub overrides: Vec<String>,
}

/// `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepSummary {
    /// Sweep name.
    pub name: String,
    /// Base scenario path.
    pub scenario: String,
    /// Master seed.
    pub seed: u64,
    /// Number of runs.
    pub runs: usize,
    /// Runs that passed.
    pub passed: usize,
    /// Runs that diverged.
    pub diverged: usize,
    /// Runs whose values the scenario rejected.
    pub invalid: usize,
    /// passed / runs.
    pub success_rate: f64,
    /// The fixed overrides of every run.
    pub overrides: Vec<String>,
    /// Parameter keys, in `runs.csv` order.
    pub parameters: Vec<String>,
    /// Per metric column of `runs.csv`, in that order: percentiles.
    pub metrics: Spreads,
    /// The worst runs: invalid and diverged first, then by largest
    /// position error.
    pub worst: Vec<WorstRun>,
}

/// Rank of a run for the worst list: larger is worse.
fn badness(r: &RunResult) -> (u8, f64) {
    let class = match r.outcome.end {
        RunEnd::Invalid => 3,
        RunEnd::Diverged => 2,
        _ if !r.outcome.passed => 1,
        _ => 0,
    };
    let e = r.outcome.metrics.position_max_error;
    (class, if e.is_nan() { f64::INFINITY } else { e })
}

/// The worst-list order: worse first, then by index.
fn worse_first(a: &RunResult, b: &RunResult) -> Ordering {
    let (ca, ea) = badness(a);
    let (cb, eb) = badness(b);
    cb.cmp(&ca)
        .then(eb.total_cmp(&ea))
        .then(a.index.cmp(&b.index))
}

impl SweepSummary {
    /// Summarises the `results` of `sweep`, held in memory.
    pub fn new(sweep: &Sweep, results: &[RunResult]) -> Self {
        Self::from_source(sweep, results).expect("runs in memory are always readable")
    }

    /// Summarises the runs of `sweep` that `source` holds, reading them a
    /// few times (`quantile::spreads`) and keeping only the worst few and
    /// counters: the memory does not grow with the number of runs.
    ///
    /// # Errors
    ///
    /// The source's, when its runs cannot be read back.
    pub fn from_source<S: RunSource + ?Sized>(
        sweep: &Sweep,
        source: &S,
    ) -> Result<Self, JournalError> {
        let (mut n, mut passed, mut diverged, mut invalid) = (0, 0, 0, 0);
        let mut worst: Vec<RunResult> = Vec::with_capacity(WORST + 1);
        let mut counted = false;
        let spreads = quantile::spreads(RunMetrics::COLUMNS.len(), |f| {
            let first = !counted;
            counted = true;
            source.for_each(&mut |r| {
                if first {
                    n += 1;
                    passed += usize::from(r.outcome.passed);
                    diverged += usize::from(r.outcome.end == RunEnd::Diverged);
                    invalid += usize::from(r.outcome.end == RunEnd::Invalid);
                    let at = worst.partition_point(|w| worse_first(w, r).is_lt());
                    if at < WORST {
                        worst.insert(at, r.clone());
                        worst.truncate(WORST);
                    }
                }
                f(&r.outcome.metrics.values());
            })
        })?;
        let metrics = RunMetrics::COLUMNS
            .iter()
            .zip(spreads)
            .map(|(name, spread)| ((*name).to_string(), spread))
            .collect();
        let worst = worst
            .into_iter()
            .map(|r| WorstRun {
                index: r.index,
                seed: r.seed,
                termination: r.outcome.end,
                passed: r.outcome.passed,
                position_max_error: Some(r.outcome.metrics.position_max_error)
                    .filter(|x| x.is_finite()),
                message: r.outcome.message,
                overrides: r.overrides,
            })
            .collect();
        Ok(Self {
            name: sweep.name.clone(),
            scenario: sweep.scenario_origin(),
            seed: sweep.seed,
            runs: n,
            passed,
            diverged,
            invalid,
            success_rate: if n == 0 {
                0.0
            } else {
                passed as f64 / n as f64
            },
            overrides: sweep.overrides.clone(),
            parameters: sweep.parameters.iter().map(|p| p.key.clone()).collect(),
            metrics: Spreads(metrics),
            worst,
        })
    }
}
