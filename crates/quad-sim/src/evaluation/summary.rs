//! The summary of a run, as summary.json holds it: what ran, how it ended,
//! its metrics and verdict. The evaluation owns it ([`Evaluation::summary`]
//! builds it); quad-output writes it as pretty JSON.
//!
//! [`Evaluation::summary`]: super::Evaluation::summary

use serde::{Deserialize, Serialize};

use super::pil::PilReport;
use crate::metrics::Metrics;
use crate::termination::{Termination, TerminationKind};

/// The summary of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Name of the scenario (its file stem or its `name` key).
    pub scenario: String,
    /// Seed of the random number generators (wind, sensor noise).
    pub seed: u64,
    /// How and when the run ended.
    pub termination: TerminationRecord,
    /// Metrics of the run (see [`crate::metrics`]).
    pub metrics: Metrics,
    /// The run did not diverge and met every pass criterion (`[pass]`).
    #[serde(default = "passed_default")]
    pub passed: bool,
    /// The pass criteria that failed, one sentence each (empty when passed
    /// or when the scenario sets none).
    #[serde(default)]
    pub failures: Vec<String>,
    /// Version of quad-sim that made the run, e.g. `"0.1.0"`.
    pub quadsim_version: String,
    /// A processor-in-the-loop run's report: the board, the link and the
    /// timing of its updates (`quad-pil-host`'s `PilReport`). Absent from other runs'
    /// files.
    // NOTE: written with its keys in alphabetical order, nested tables
    // too, as summary.json has always had them (the report used to travel
    // as a `serde_json::Value`, whose maps are sorted): the files stay
    // byte-identical.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "keys_sorted"
    )]
    pub pil: Option<PilReport>,
}

fn passed_default() -> bool {
    true
}

impl Summary {
    /// Records the pass criteria that failed (see [`crate::pass`]); a run
    /// with failures has not passed.
    pub fn with_failures(mut self, failures: &[crate::pass::Failure]) -> Self {
        self.failures = failures.iter().map(ToString::to_string).collect();
        self.passed &= failures.is_empty();
        self
    }

    /// A summary stamped with this crate's version.
    pub fn new(
        scenario: impl Into<String>,
        seed: u64,
        termination: TerminationRecord,
        metrics: Metrics,
    ) -> Self {
        let passed = termination.reason != TerminationKind::Diverged;
        Self {
            scenario: scenario.into(),
            seed,
            termination,
            metrics,
            passed,
            failures: Vec::new(),
            quadsim_version: env!("CARGO_PKG_VERSION").to_owned(),
            pil: None,
        }
    }
}

/// How a run ended, as written in the summary: the serializable form of
/// [`Termination`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TerminationRecord {
    /// Why it ended: `"completed"`, `"landed"` or `"diverged"`.
    pub reason: TerminationKind,
    /// Sim time at which the run ended, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub time: f64,
    /// Human-readable detail: the `Display` of [`Termination`].
    pub message: String,
}

impl TerminationRecord {
    /// The record of `termination`, the run having ended at `time` (s).
    pub fn new(termination: &Termination, time: f64) -> Self {
        Self {
            reason: termination.kind(),
            time,
            message: termination.to_string(),
        }
    }
}

/// serde_json writes NaN as `null`; read it back as NaN.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Serializes `value` with the keys of every table in alphabetical order.
fn keys_sorted<S: serde::Serializer, T: Serialize>(value: &T, s: S) -> Result<S::Ok, S::Error> {
    serde_json::to_value(value)
        .map_err(serde::ser::Error::custom)?
        .serialize(s)
}
