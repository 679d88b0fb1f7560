//! The JSON summary of a run: what ran, how it ended, and its metrics.
//!
//! Pretty-printed by serde_json, snake_case field names, a trailing newline.
//! Non-finite numbers are written as `null` (JSON has no NaN) and read back
//! as NaN; `None` values are `null`.

use std::io::{self, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::OutputError;
use super::atomic::write_atomically;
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
    /// timing of its updates (see [`crate::pil`]). Absent from other runs'
    /// files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pil: Option<serde_json::Value>,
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

/// Writes `summary` as pretty JSON to the file at `path`, atomically (see
/// [`atomic`](super::atomic)).
///
/// # Errors
///
/// [`OutputError::Json`] or [`OutputError::Io`] naming `path`.
pub fn write(path: &Path, summary: &Summary) -> Result<(), OutputError> {
    write_atomically(path, |w| {
        write_to(w, summary).map_err(|source| match source.io_error_kind() {
            Some(_) => OutputError::io(path, source.into()),
            None => OutputError::Json {
                path: path.to_owned(),
                source,
            },
        })
    })
}

/// Writes `summary` as pretty JSON, with a trailing newline, to `w`.
///
/// # Errors
///
/// The serializer's error, which wraps the errors of `w`.
pub fn write_to(mut w: impl Write, summary: &Summary) -> serde_json::Result<()> {
    serde_json::to_writer_pretty(&mut w, summary)?;
    w.write_all(b"\n").map_err(serde_json::Error::io)?;
    w.flush().map_err(serde_json::Error::io)
}

/// Reads a summary written by [`write_to`].
///
/// # Errors
///
/// The deserializer's error (I/O or malformed JSON).
pub fn read_from(r: impl io::Read) -> serde_json::Result<Summary> {
    serde_json::from_reader(r)
}

#[cfg(test)]
mod tests {
    //! The summary is pretty JSON that reads back equal.

    use super::*;
    use crate::channels::{CORE_COUNT, Layout, PHASE, T, Z, Z_REF};
    use crate::log::Log;
    use crate::metrics::{MetricsConfig, compute};

    fn summary() -> Summary {
        let mut log = Log::with_capacity(Layout::new(&[]), 1001);
        for k in 0..1001 {
            let t = k as f64 * 1e-3;
            let mut row = [0.0; CORE_COUNT];
            row[T] = t;
            row[Z_REF] = 1.0;
            // Climbing from 1 mm, hovering (phase 2): airborne.
            row[Z] = 1.0 - 0.999 * (-t / 0.1).exp();
            row[PHASE] = 2.0;
            log.push(&row);
        }
        let metrics = compute(&log, &MetricsConfig::default()).unwrap();
        Summary::new(
            "hover",
            42,
            TerminationRecord::new(&Termination::Completed, 1.0),
            metrics,
        )
    }

    #[test]
    fn summary_round_trips_through_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        let s = summary();
        write(&path, &s).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("{\n  \"scenario\": \"hover\""), "{text}");
        assert!(text.ends_with("}\n"));
        assert!(text.contains("\"reason\": \"completed\""), "{text}");
        assert!(text.contains("\"message\": \"completed: "), "{text}");
        let mut back = read_from(text.as_bytes()).unwrap();
        // Not in the file: the sweep's column.
        assert!(back.metrics.position_max_error.is_nan());
        back.metrics.position_max_error = s.metrics.position_max_error;
        assert_eq!(back, s);
    }
}
