//! `quad run`: load and validate, run, compute metrics and check the pass
//! criteria, write the files atomically, report.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use quad_sim::Log;
use quad_sim::evaluation;
use quad_sim::output::summary::{self, Summary};
use quad_sim::output::{OutputError, csv, mcap};
use quad_sim::scenario::OutputPlan;

use crate::Verdict;
use crate::check::{self, Loaded};
use crate::cli::{Format, RunArgs};
use crate::error::CliError;
use crate::progress::Progress;
use crate::report::Report;

/// File names inside the output folder.
const CSV: &str = "run.csv";
const MCAP: &str = "run.mcap";
const SUMMARY: &str = "summary.json";

/// `quad run`.
///
/// # Errors
///
/// Any [`CliError`]: bad input is reported before anything is created or
/// run; an output that cannot be written after the run.
pub fn run(args: &RunArgs) -> Result<Verdict, CliError> {
    let mut timings = Timings::new(args.timings);
    let Loaded {
        scenario,
        plan,
        simulation,
    } = check::load(&args.scenario, &args.overrides.set)?;
    let mut output = plan.output.clone();
    if let Some(formats) = &args.format {
        output.csv = formats.contains(&Format::Csv);
        output.mcap = formats.contains(&Format::Mcap);
        output.summary = formats.contains(&Format::Summary);
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&plan.setup.name));
    let files = Files::new(&dir, &output);
    if files.any() {
        std::fs::create_dir_all(&dir).map_err(|source| CliError::CreateDir {
            path: dir.clone(),
            source,
        })?;
    }

    timings.lap("load and validate");
    let mut progress = Progress::new(args.quiet, plan.setup.timing.duration);
    let outcome = simulation.run_with_progress(|f| progress.update(f));
    progress.finish();
    timings.lap("simulate");

    let (metrics, window_note) = evaluation::compute_metrics(&outcome.log, output.metrics_from)?;
    let failures = plan.pass.evaluate(&outcome.log, &outcome.termination);
    timings.lap("metrics and pass criteria");
    let written = files.write(&outcome.log, &mut timings, || {
        Summary::new(
            plan.setup.name.clone(),
            plan.setup.seed,
            evaluation::termination_record(&outcome),
            metrics.clone(),
        )
        .with_failures(&failures)
    })?;

    let report = Report {
        headline: check::describe(&plan.setup, scenario.mission.len()),
        metrics: &metrics,
        termination: &outcome.termination,
        criteria: &plan.pass,
        failures: &failures,
        files: &written,
    };
    if let Some(note) = window_note {
        eprintln!("note: {note}");
    }
    if args.quiet {
        if !report.passed() {
            eprintln!("{}: {}", plan.setup.name, report.verdict());
            eprint!("{}", report.failure_lines());
        }
    } else {
        print_ignoring_broken_pipe(&report.render());
    }
    timings.lap("report");
    timings.print();
    Ok(if report.passed() {
        Verdict::Success
    } else {
        Verdict::Failed
    })
}

/// Wall time per phase, printed on stderr with the hidden `--timings`.
struct Timings {
    enabled: bool,
    start: Instant,
    last: Instant,
    laps: Vec<(&'static str, Duration)>,
}

impl Timings {
    fn new(enabled: bool) -> Self {
        let now = Instant::now();
        Self {
            enabled,
            start: now,
            last: now,
            laps: Vec::new(),
        }
    }

    /// Ends the phase `name` now.
    fn lap(&mut self, name: &'static str) {
        let now = Instant::now();
        self.laps.push((name, now - self.last));
        self.last = now;
    }

    /// Records a phase timed elsewhere (on another thread).
    fn record(&mut self, name: &'static str, d: Duration) {
        self.laps.push((name, d));
    }

    fn print(&self) {
        if !self.enabled {
            return;
        }
        for (name, d) in &self.laps {
            eprintln!("timing: {name:<28} {:>8.2} ms", d.as_secs_f64() * 1e3);
        }
        eprintln!(
            "timing: {:<28} {:>8.2} ms",
            "total (after process start)",
            self.start.elapsed().as_secs_f64() * 1e3
        );
    }
}

/// The output files of a run.
struct Files {
    csv: Option<PathBuf>,
    mcap: Option<PathBuf>,
    summary: Option<PathBuf>,
    /// CSV columns (`output.channels`).
    columns: Vec<usize>,
    /// Log rows per MCAP message on the per-row topics (`output.mcap_rate`).
    mcap_decimation: usize,
}

impl Files {
    fn new(dir: &Path, output: &OutputPlan) -> Self {
        let path = |on: bool, name: &str| on.then(|| dir.join(name));
        Self {
            csv: path(output.csv, CSV),
            mcap: path(output.mcap, MCAP),
            summary: path(output.summary, SUMMARY),
            columns: output.columns.clone(),
            mcap_decimation: output.mcap_decimation,
        }
    }

    fn any(&self) -> bool {
        self.csv.is_some() || self.mcap.is_some() || self.summary.is_some()
    }

    /// Writes the files (CSV and MCAP on two threads), each atomically;
    /// returns the paths written.
    fn write(
        &self,
        log: &Log,
        timings: &mut Timings,
        summary: impl FnOnce() -> Summary,
    ) -> Result<Vec<PathBuf>, CliError> {
        let timed = |f: &dyn Fn() -> Result<(), OutputError>| {
            let start = Instant::now();
            f().map(|()| start.elapsed())
        };
        let (csv_result, mcap_result) = std::thread::scope(|s| {
            let mcap_job = self.mcap.as_deref().map(|p| {
                let options = mcap::McapOptions {
                    decimation: self.mcap_decimation,
                    ..Default::default()
                };
                s.spawn(move || timed(&|| mcap::write_with(p, log, &options)))
            });
            let csv_result = self
                .csv
                .as_deref()
                .map(|p| timed(&|| csv::write_columns(p, log, &self.columns)));
            let mcap_result = mcap_job.map(|job| {
                job.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            });
            (csv_result, mcap_result)
        });
        if let Some(d) = csv_result.transpose()? {
            timings.record("  run.csv (parallel)", d);
        }
        if let Some(d) = mcap_result.transpose()? {
            timings.record("  run.mcap (parallel)", d);
        }
        timings.lap("csv and mcap");
        if let Some(path) = &self.summary {
            summary::write(path, &summary())?;
            timings.lap("summary.json");
        }
        Ok([&self.csv, &self.mcap, &self.summary]
            .into_iter()
            .flatten()
            .cloned()
            .collect())
    }
}

/// Prints to stdout; a closed pipe (`quad run ... | head`) is not an error.
fn print_ignoring_broken_pipe(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}
