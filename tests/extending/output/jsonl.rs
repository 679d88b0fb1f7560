//! `run.jsonl`: the logged rows as JSON lines, one object per row keyed by
//! channel name in file order; docs/extending.md's output-format fixture.

use std::path::Path;

use quad_sim::Log;

use crate::{OutputError, atomic};

/// Writes every row of `log` to `path` (atomically), its values in the
/// shortest form that reads back to the same `f64` (every row is finite).
///
/// # Errors
///
/// [`OutputError`] naming `path`.
pub fn write(path: &Path, log: &Log) -> Result<(), OutputError> {
    let layout = *log.layout();
    let columns: Vec<(&str, usize)> = layout
        .names()
        .into_iter()
        .zip(layout.file_order())
        .collect();
    atomic::write_atomically_with(path, |w| {
        for row in log.rows() {
            w.write_all(b"{")?;
            for (k, (name, i)) in columns.iter().enumerate() {
                if k > 0 {
                    w.write_all(b",")?;
                }
                write!(w, "\"{name}\":{:?}", row[*i])?;
            }
            w.write_all(b"}\n")?;
        }
        Ok(())
    })
}
