//! The JSON summary of a run: what ran, how it ended, and its metrics.
//!
//! Pretty-printed by serde_json, snake_case field names, a trailing newline.
//! Non-finite numbers are written as `null` (JSON has no NaN) and read back
//! as NaN; `None` values are `null`.

use std::io::{self, Write};
use std::path::Path;

pub use quad_sim::evaluation::{Summary, TerminationRecord};

use crate::OutputError;
use crate::atomic::write_atomically;

/// Writes `summary` as pretty JSON to the file at `path`, atomically (see
/// [`atomic`](crate::atomic)).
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
    use quad_sim::Termination;
    use quad_sim::channels::{CORE_COUNT, Layout, PHASE, T, Z, Z_REF};
    use quad_sim::log::Log;
    use quad_sim::metrics::{MetricsConfig, compute};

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
