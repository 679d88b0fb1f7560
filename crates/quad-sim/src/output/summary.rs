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

/// The summary of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Name of the scenario (its file stem or its `name` key).
    pub scenario: String,
    /// Seed of the random number generators (wind, sensor noise).
    pub seed: u64,
    /// How and when the run ended.
    pub termination: Termination,
    /// Metrics of the run (see [`crate::metrics`]).
    pub metrics: Metrics,
    /// Version of quad-sim that made the run, e.g. `"0.1.0"`.
    pub quadsim_version: String,
}

impl Summary {
    /// A summary stamped with this crate's version.
    pub fn new(scenario: impl Into<String>, seed: u64, termination: Termination, metrics: Metrics) -> Self {
        Self {
            scenario: scenario.into(),
            seed,
            termination,
            metrics,
            quadsim_version: env!("CARGO_PKG_VERSION").to_owned(),
        }
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Termination {
    /// Why it ended, a short snake_case word: `"completed"` (the scenario's
    /// end time was reached), `"diverged"` (the state left its bounds or
    /// became non-finite), `"crashed"`, ... as set by the runner.
    pub reason: String,
    /// Sim time at which the run ended, s.
    pub time: f64,
    /// Human-readable detail, empty when there is nothing to add.
    pub message: String,
}

impl Termination {
    /// The scenario ran to its end at `time` (s).
    pub fn completed(time: f64) -> Self {
        Self { reason: "completed".to_owned(), time, message: String::new() }
    }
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
            None => OutputError::Json { path: path.to_owned(), source },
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
