//! The output formats of a run, listed once, and the one function that
//! writes a run's files: `quad run` and Python's `Result.to_csv`, `to_mcap`
//! and `to_summary` all write through [`Format::write`], so they give the
//! same bytes.

use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::{Duration, Instant};

use super::staging::{self, Staging};
use super::{OutputError, csv, mcap, summary};
use crate::flight::Flight;
use crate::scenario::Plan;

/// One output file of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// `run.csv`: the logged rows, the channels of `output.channels`.
    Csv,
    /// `run.mcap`: the log for Foxglove, per-row topics at
    /// `output.mcap_rate`.
    Mcap,
    /// `summary.json`: scenario, seed, termination, metrics, verdict.
    Summary,
}

impl Format {
    /// Every format, in the order files are listed.
    pub const ALL: [Format; 3] = [Format::Csv, Format::Mcap, Format::Summary];

    /// The name of `--format` and of the scenario's `[output]` flag: `csv`,
    /// `mcap`, `summary`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Mcap => "mcap",
            Format::Summary => "summary",
        }
    }

    /// The file's name in the output folder.
    pub fn file_name(self) -> &'static str {
        match self {
            Format::Csv => "run.csv",
            Format::Mcap => "run.mcap",
            Format::Summary => "summary.json",
        }
    }

    /// What the file holds, in a few words (for help texts).
    pub fn description(self) -> &'static str {
        match self {
            Format::Csv => "every logged channel, one row per logged step, header = channel names",
            Format::Mcap => {
                "the same log for Foxglove: vehicle and reference poses, paths, /quadsim/state"
            }
            Format::Summary => {
                "scenario, seed, termination (reason, time, message), metrics and pass/fail"
            }
        }
    }

    /// Whether the file can be written for `flight`: a summary needs
    /// metrics (at least two logged rows).
    ///
    /// # Errors
    ///
    /// [`OutputError::NoMetrics`] naming `path`.
    pub fn check(self, path: &Path, flight: &Flight) -> Result<(), OutputError> {
        match (self, &flight.evaluation.metrics) {
            (Format::Summary, Err(e)) => Err(OutputError::NoMetrics {
                path: path.to_owned(),
                reason: e.clone(),
            }),
            _ => Ok(()),
        }
    }

    /// Writes `flight`, a run of `plan`, in this format to the file at
    /// `path` (atomically: see [`atomic`](super::atomic)), with the plan's
    /// output settings (`output.channels`, `output.mcap_rate`).
    ///
    /// # Errors
    ///
    /// [`OutputError`] naming `path`.
    pub fn write(self, path: &Path, plan: &Plan, flight: &Flight) -> Result<(), OutputError> {
        self.check(path, flight)?;
        match self {
            Format::Csv => csv::write_columns(path, &flight.log, &plan.output.columns),
            Format::Mcap => {
                let options = mcap::McapOptions {
                    decimation: plan.output.mcap_decimation,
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
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Format {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Format::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Format::ALL.iter().map(|f| f.name()).collect();
                format!("unknown format `{s}`; the formats are {}", names.join(", "))
            })
    }
}

/// A set of formats.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Formats(u8);

impl Formats {
    /// Every format.
    pub const ALL: Formats = Formats((1 << Format::ALL.len()) - 1);

    /// No format.
    pub const NONE: Formats = Formats(0);

    fn bit(format: Format) -> u8 {
        1 << Format::ALL
            .iter()
            .position(|f| *f == format)
            .expect("every format is in Format::ALL")
    }

    /// Whether `format` is in the set.
    pub fn contains(self, format: Format) -> bool {
        self.0 & Self::bit(format) != 0
    }

    /// The set with `format` added (`on`) or removed.
    #[must_use]
    pub fn with(self, format: Format, on: bool) -> Self {
        if on {
            Self(self.0 | Self::bit(format))
        } else {
            Self(self.0 & !Self::bit(format))
        }
    }

    /// True when no format is in the set.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The formats in the set, in the order of [`Format::ALL`].
    pub fn iter(self) -> impl Iterator<Item = Format> {
        Format::ALL.into_iter().filter(move |f| self.contains(*f))
    }
}

impl FromIterator<Format> for Formats {
    fn from_iter<I: IntoIterator<Item = Format>>(iter: I) -> Self {
        iter.into_iter()
            .fold(Formats::NONE, |set, f| set.with(f, true))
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
/// ([`staging`](super::staging)): checks first that every one can be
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
        format.check(path, flight)?;
    }
    staging::remove_stale(dir);
    let staging = Staging::create(dir).map_err(|e| OutputError::io(dir, e))?;
    // A staged file's error names the file's final path.
    let timed = |format: Format, path: &Path| {
        let start = Instant::now();
        format
            .write(&staging.file(format.file_name()), plan, flight)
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
    let moves: Vec<(PathBuf, PathBuf)> = files
        .iter()
        .map(|(f, path)| (staging.file(f.file_name()), path.clone()))
        .collect();
    staging::commit(&moves).map_err(|(path, e)| OutputError::io(&path, e))?;
    for format in Format::ALL.into_iter().filter(|f| !formats.contains(*f)) {
        let old = dir.join(format.file_name());
        if fs::symlink_metadata(&old).is_ok_and(|m| m.is_file()) {
            fs::remove_file(&old).map_err(|e| OutputError::io(&old, e))?;
        }
    }
    Ok(written)
}
