//! The files of a sweep: `runs.csv` (one row per run) and `sweep.json`
//! (success rate, percentiles, worst runs with their replay overrides),
//! both written atomically.

use std::fmt::Write as _;
use std::io;
use std::path::Path;

use serde::Serialize;

use super::journal::JournalError;
pub use super::quantile::{Spread, percentile};
pub use super::summary::{RunSource, Spreads, SweepSummary, WORST, WorstRun};
use super::{RunMetrics, RunResult, Sweep};
use quad_output::OutputError;
use quad_output::atomic::write_atomically_with;

/// The columns of `runs.csv`, in order: `index`, `seed`, the parameter
/// keys, `termination`, `passed`, the [`RunMetrics::COLUMNS`].
pub fn columns(sweep: &Sweep) -> Vec<String> {
    let mut c: Vec<String> = vec!["index".into(), "seed".into()];
    c.extend(sweep.parameters.iter().map(|p| p.key.clone()));
    c.extend(["termination".into(), "passed".into()]);
    c.extend(RunMetrics::COLUMNS.iter().map(|m| (*m).to_string()));
    c
}

/// The header of `runs.csv`: `index,seed,<parameter keys>,termination,passed,<metrics>`.
pub fn header(sweep: &Sweep) -> String {
    columns(sweep).join(",")
}

fn number(out: &mut String, x: f64) {
    // NaN (undefined) is an empty field; finite values round-trip.
    if !x.is_nan() {
        let _ = write!(out, "{x}");
    }
}

/// Appends `r`'s row of `runs.csv` (with its newline) to `out`.
fn row(out: &mut String, r: &RunResult) {
    let _ = write!(out, "{},{}", r.index, r.seed);
    for v in &r.values {
        out.push(',');
        number(out, *v);
    }
    let _ = write!(out, ",{},{}", r.outcome.end, u8::from(r.outcome.passed));
    for m in &r.outcome.metrics.values() {
        out.push(',');
        number(out, *m);
    }
    out.push('\n');
}

/// `runs.csv` as text.
pub fn runs_csv(sweep: &Sweep, results: &[RunResult]) -> String {
    let mut out = header(sweep);
    out.push('\n');
    for r in results {
        row(&mut out, r);
    }
    out
}

/// Writes `runs.csv` atomically, row by row from `source` (its runs are
/// never all in memory).
///
/// # Errors
///
/// [`OutputError::Io`] naming the file (or the journal the rows come
/// from, when it cannot be read back).
pub fn write_runs_csv<S: RunSource + ?Sized>(
    path: &Path,
    sweep: &Sweep,
    source: &S,
) -> Result<(), OutputError> {
    let mut failed: Option<JournalError> = None;
    let written = write_atomically_with(path, |w| {
        let mut line = header(sweep);
        line.push('\n');
        w.write_all(line.as_bytes())?;
        let mut error: Option<io::Error> = None;
        let read = source.for_each(&mut |r| {
            if error.is_none() {
                line.clear();
                row(&mut line, r);
                error = w.write_all(line.as_bytes()).err();
            }
        });
        if let Err(e) = read {
            failed = Some(e);
            return Err(io::Error::other("the journal could not be read back"));
        }
        error.map_or(Ok(()), Err)
    });
    match failed {
        Some(e) => Err(journal_error(e)),
        None => written,
    }
}

/// A journal read back for the files, as an output error naming it.
pub fn journal_error(e: JournalError) -> OutputError {
    match e {
        JournalError::Io { path, source } => OutputError::Io { path, source },
        JournalError::Invalid { path, message } => OutputError::Io {
            path,
            source: io::Error::new(io::ErrorKind::InvalidData, message),
        },
    }
}

/// Writes a sweep's `runs.csv` and `sweep.json` (`summary`) at `runs` and
/// `summary_path` (in one folder) as one set, as a run's files are
/// ([`quad_output::write_all`]): both staged, then moved in together, so
/// that the folder never holds a new `runs.csv` beside an old `sweep.json`.
///
/// # Errors
///
/// [`OutputError`] naming the final file.
pub fn write_set<S: RunSource + ?Sized>(
    runs: &Path,
    summary_path: &Path,
    sweep: &Sweep,
    source: &S,
    summary: &SweepSummary,
) -> Result<(), OutputError> {
    let dir = runs.parent().unwrap_or(Path::new("."));
    let name = |p: &Path| {
        p.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    quad_output::staging::remove_stale(dir);
    let staging =
        quad_output::staging::Staging::create(dir).map_err(|e| OutputError::io(dir, e))?;
    let (staged_runs, staged_summary) =
        (staging.file(&name(runs)), staging.file(&name(summary_path)));
    write_runs_csv(&staged_runs, sweep, source).map_err(|e| match e {
        // A journal that cannot be read is named as itself.
        OutputError::Io { ref path, .. } if path != &staged_runs => e,
        e => e.at(runs),
    })?;
    write_json(&staged_summary, summary).map_err(|e| e.at(summary_path))?;
    quad_output::staging::commit(
        &[
            (staged_runs, runs.to_owned()),
            (staged_summary, summary_path.to_owned()),
        ],
        &[],
    )
    .map_err(|(path, e)| OutputError::io(&path, e))
}

/// Writes a JSON document (`sweep.json`, `boundary.json`) atomically.
///
/// # Errors
///
/// [`OutputError`] naming the file.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), OutputError> {
    let text = serde_json::to_string_pretty(value).map_err(|source| OutputError::Json {
        path: path.to_owned(),
        source,
    })?;
    write_atomically_with(path, |w| {
        w.write_all(text.as_bytes())?;
        w.write_all(b"\n")
    })
}
