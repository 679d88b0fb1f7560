//! The one function that writes a run's files: `quad run` and Python's
//! `Result.to_csv`, `to_mcap` and `to_summary` all write through [`write`],
//! so they give the same bytes; [`write_all`] writes a set of them.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use quad_scenario::Plan;
pub use quad_scenario::format::{Format, Formats};
use quad_sim::flight::Flight;

use crate::staging::{self, Staging};
use crate::{OutputError, csv, mcap, summary};

/// Whether the file of `format` can be written for `flight`: a summary needs
/// metrics (at least two logged rows).
///
/// # Errors
///
/// [`OutputError::NoMetrics`] naming `path`.
pub fn check(format: Format, path: &Path, flight: &Flight) -> Result<(), OutputError> {
    match (format, &flight.evaluation.metrics) {
        (Format::Summary, Err(e)) => Err(OutputError::NoMetrics {
            path: path.to_owned(),
            reason: e.clone(),
        }),
        _ => Ok(()),
    }
}

/// Writes `flight`, a run of `plan`, in `format` to the file at
/// `path` (atomically: see [`atomic`](crate::atomic)), with the plan's
/// output settings (`output.channels`, `output.mcap_rate`,
/// `output.mcap_encoding`).
///
/// # Errors
///
/// [`OutputError`] naming `path`.
pub fn write(format: Format, path: &Path, plan: &Plan, flight: &Flight) -> Result<(), OutputError> {
    check(format, path, flight)?;
    match format {
        Format::Csv => csv::write_columns(path, &flight.log, &plan.output.columns),
        Format::Mcap => {
            let options = mcap::McapOptions {
                decimation: plan.output.mcap_decimation,
                vehicle: Some(mcap::scene::Geometry::of(&plan.setup.plant)),
                encoding: plan.output.mcap_encoding,
                ..mcap::McapOptions::default()
            };
            mcap::write_with(path, &flight.log, &options)
        }
        Format::Summary => {
            let mut record = flight
                .evaluation
                .summary(&plan.setup)
                .expect("checked: the run has metrics");
            record.pil.clone_from(&flight.pil);
            summary::write(path, &record)
        }
    }
}

/// A file written, and how long it took.
#[derive(Clone, Debug)]
pub struct Written {
    /// The format.
    pub format: Format,
    /// Its path.
    pub path: PathBuf,
    /// Time to write it (the CSV and MCAP files are written in parallel).
    pub elapsed: Duration,
}

/// Writes the files `formats` of `flight`, a run of `plan`, into `dir`
/// (which must exist), under their [`Format::file_name`]s, as one set
/// ([`staging`](crate::staging)): checks first that every one can be
/// written, writes the logs (every format but the summary) in parallel,
/// one thread each, then the summary, all into a staging folder, and moves
/// them into place only when all are written. The files of the formats
/// not in `formats` that a previous run left are removed, so that the
/// folder holds this run's files only. On an error the folder keeps the
/// previous run's files as they were.
///
/// # Errors
///
/// The first [`OutputError`], naming its file.
pub fn write_all(
    dir: &Path,
    formats: Formats,
    plan: &Plan,
    flight: &Flight,
) -> Result<Vec<Written>, OutputError> {
    let files: Vec<(Format, PathBuf)> = formats
        .iter()
        .map(|f| (f, dir.join(f.file_name())))
        .collect();
    for (format, path) in &files {
        check(*format, path, flight)?;
    }
    staging::remove_stale(dir);
    let staging = Staging::create(dir).map_err(|e| OutputError::io(dir, e))?;
    // A staged file's error names the file's final path.
    let timed = |format: Format, path: &Path| {
        let start = Instant::now();
        write(format, &staging.file(format.file_name()), plan, flight)
            .map_err(|e| e.at(path))
            .map(|()| Written {
                format,
                path: path.to_owned(),
                elapsed: start.elapsed(),
            })
    };
    let (parallel, last): (Vec<_>, Vec<_>) = files.iter().partition(|(f, _)| *f != Format::Summary);
    let mut written = std::thread::scope(|s| {
        let jobs: Vec<_> = parallel
            .iter()
            .skip(1)
            .map(|(f, p)| s.spawn(|| timed(*f, p)))
            .collect();
        let first = parallel.first().map(|(f, p)| timed(*f, p));
        let mut results: Vec<Result<Written, OutputError>> = first.into_iter().collect();
        for job in jobs {
            results.push(
                job.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            );
        }
        results.into_iter().collect::<Result<Vec<_>, _>>()
    })?;
    for (format, path) in last {
        written.push(timed(*format, path)?);
    }
    // NOTE: summary.json is last in `Format::ALL`, so it is moved last:
    // when it is this run's, every file beside it is this run's too.
    let moves: Vec<(PathBuf, PathBuf)> = files
        .iter()
        .map(|(f, path)| (staging.file(f.file_name()), path.clone()))
        .collect();
    // The files of the formats this run does not write are the previous
    // run's: removed before any move, not after the summary.
    let stale: Vec<PathBuf> = Format::ALL
        .into_iter()
        .filter(|f| !formats.contains(*f))
        .map(|f| dir.join(f.file_name()))
        .filter(|old| fs::symlink_metadata(old).is_ok_and(|m| m.is_file()))
        .collect();
    staging::commit(&moves, &stale).map_err(|(path, e)| OutputError::io(&path, e))?;
    Ok(written)
}
