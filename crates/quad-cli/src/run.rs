//! `quad run`: load and validate, fly (metrics and pass criteria online),
//! write the files atomically, report.

use std::path::Path;
use std::time::{Duration, Instant};

use quad_output::Format;
use quad_pil_host::{PilReport, QemuOptions, Target};

use crate::Verdict;
use crate::check::{self, Loaded};
use crate::cli::RunArgs;
use crate::error::CliError;
use crate::progress::Progress;
use crate::report::Report;

/// `quad run`.
///
/// # Errors
///
/// Any [`CliError`]: bad input is reported before anything is created or
/// run; an output that cannot be written after the run.
pub fn run(args: &RunArgs) -> Result<Verdict, CliError> {
    let mut timings = Timings::new(args.timings);
    // NOTE: `--format` sets the scenario's `[output]` flags, so that the
    // validation knows which files the run writes (a run that writes
    // neither run.csv nor run.mcap keeps no log, and has no bound on it).
    let mut sets = args.overrides.set.clone();
    if let Some(chosen) = &args.format {
        for format in Format::ALL {
            let on = chosen.iter().any(|f| f.0 == format);
            sets.push(format!("output.{}={on}", format.name()));
        }
    }
    let Loaded { scenario, plan } = check::load(&args.scenario, &sets)?;
    if let Some(python) = &plan.python_controller {
        return Err(CliError::PythonController {
            scenario: args.scenario.display().to_string(),
            entry: python.entry.clone(),
            command: "run",
            path: args.scenario.display().to_string(),
        });
    }
    let formats = plan.output.formats;
    let keep_log = formats.contains(Format::Csv) || formats.contains(Format::Mcap);
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&plan.setup.name));
    // The lock is held until the files are written.
    let lock = if formats.is_empty() {
        None
    } else {
        crate::out_dir::prepare(&dir)?;
        let lock = crate::out_dir::lock(&dir)?;
        // A folder where a file goes would only be found after the flight.
        for format in formats.iter() {
            let path = dir.join(format.file_name());
            if std::fs::metadata(&path).is_ok_and(|m| m.is_dir()) {
                return Err(CliError::FolderInTheWay { path });
            }
        }
        Some(lock)
    };

    timings.lap("load and validate");
    let setup_error = |source| CliError::Setup {
        origin: args.scenario.display().to_string(),
        source,
    };
    let live = if args.live {
        Some(start_live(args, &plan).map_err(|e| match e {
            LiveStart::Setup(source) => setup_error(source),
            LiveStart::Live(e) => CliError::Live(e),
        })?)
    } else {
        None
    };
    let mut progress = Progress::new(args.quiet, plan.setup.timing.duration);
    let pil = pil_target(args)?;
    let (flight, pil_report) = match &pil {
        None if live.is_some() => {
            let live = live.as_ref().expect("checked");
            let mut recorder = live.recorder();
            let flight = plan
                .fly_watched(keep_log, &mut recorder, |f| progress.update(f))
                .map_err(setup_error)?;
            (flight, None)
        }
        None => {
            let flight = plan
                .fly_keeping(keep_log, |f| progress.update(f))
                .map_err(|source| CliError::Setup {
                    origin: args.scenario.display().to_string(),
                    source,
                })?;
            (flight, None)
        }
        Some(target) => {
            let (flight, report) = quad_pil_host::fly(&plan, target, |f| progress.update(f))?;
            (flight, Some(report))
        }
    };
    progress.finish();
    if let Some(oom) = flight.log.out_of_memory() {
        return Err(CliError::OutOfMemory(format!(
            "the log kept {} of the run's {} rows, then {} bytes more could not be allocated",
            oom.kept,
            oom.kept + oom.dropped,
            oom.chunk_bytes
        )));
    }
    timings.lap("simulate, with metrics and pass criteria");
    let evaluation = &flight.evaluation;
    let metrics = evaluation.metrics.as_ref().map_err(|e| {
        if let quad_sim::metrics::MetricsError::OutOfMemory { .. } = e {
            CliError::OutOfMemory(e.to_string().replacen("out of memory: ", "", 1))
        } else if evaluation.termination.is_diverged() {
            // Too few rows because the run diverged at once (a state that
            // overflowed in its first steps), not because it was short.
            CliError::DivergedAtOnce(evaluation.termination.to_string())
        } else {
            CliError::Metrics(e.clone())
        }
    })?;

    let written = quad_output::write_all(&dir, formats, &plan, &flight)?;
    for w in &written {
        if w.format != Format::Summary {
            timings.record(w.format.file_name(), w.elapsed);
        }
    }
    timings.lap("write the files");
    let files: Vec<_> = written.into_iter().map(|w| w.path).collect();

    let report = Report {
        headline: check::describe(&plan.setup, scenario.mission.len()),
        metrics,
        evaluation,
        criteria: &plan.pass,
        files: &files,
    };
    if let Some(note) = &evaluation.metrics_note {
        crate::stdout::eprint(&format!("note: {note}\n"));
    }
    if args.quiet {
        if !evaluation.passed {
            crate::stdout::eprint(&format!(
                "{}: {}\n{}",
                plan.setup.name,
                report.verdict(),
                report.failure_lines()
            ));
        }
    } else {
        crate::stdout::print(&report.render())?;
        if let Some(pil) = &pil_report {
            crate::stdout::print(&pil_lines(pil))?;
        }
    }
    timings.lap("report");
    timings.print();
    let verdict = if evaluation.passed {
        Verdict::Success
    } else {
        Verdict::Failed
    };
    drop(lock);
    if let Some(live) = live {
        finish_live(live, &args.view, verdict);
    }
    Ok(verdict)
}

/// Why the live view did not start.
enum LiveStart {
    Setup(quad_sim::SetupError),
    Live(quad_live::LiveError),
}

/// Starts the live view of `plan`'s run and says where on stderr.
fn start_live(args: &RunArgs, plan: &quad_scenario::Plan) -> Result<quad_live::Live, LiveStart> {
    let layout = quad_sim::Simulation::new(plan.setup.clone())
        .map_err(LiveStart::Setup)?
        .layout();
    let live = quad_live::Live::start(
        &plan.setup.name,
        &layout,
        quad_live::Geometry::of(&plan.setup.plant),
        args.view.port,
        args.view.speed,
    )
    .map_err(LiveStart::Live)?;
    crate::stdout::eprint(&format!(
        "live: serving the run at {} (Foxglove: Open connection, Foxglove WebSocket; \
         layout docs/foxglove/quadsim-layout.json)\n",
        live.url()
    ));
    Ok(live)
}

/// Sends the rest of the run at the view's pace, then serves its last
/// state for `--live-linger` or until a signal (which then exits with the
/// run's code: its files are written).
fn finish_live(live: quad_live::Live, view: &crate::cli::LiveArgs, verdict: Verdict) {
    crate::signals::serving_after_run(match verdict {
        Verdict::Failed => 1,
        _ => 0,
    });
    let until = match view.live_linger {
        Some(d) => format!("for {} s", d.as_secs_f64()),
        None => "until Ctrl-C".into(),
    };
    crate::stdout::eprint(&format!(
        "live: the run is over and its files are written; its rows are sent at the view's pace, \
         then its last state is served at {} {until}\n",
        live.url()
    ));
    live.finish(view.live_linger);
}

/// Where `--pil` or `--pil-host` fly the flight software, if they do.
fn pil_target(args: &RunArgs) -> Result<Option<Target>, CliError> {
    if args.pil_host {
        return Ok(Some(Target::Host));
    }
    if !args.pil {
        return Ok(None);
    }
    Ok(Some(Target::Qemu(QemuOptions {
        qemu: args.qemu.clone(),
        image: args
            .pil_image
            .clone()
            .unwrap_or_else(quad_pil_host::default_image),
        timeout: args.pil_timeout,
    })))
}

/// The report's processor-in-the-loop lines: the board and its timing.
fn pil_lines(pil: &PilReport) -> String {
    let mut s = format!(
        "\nProcessor in the loop: {}, {} ticks ({} with the outer loop)\n",
        pil.board.board, pil.ticks, pil.outer_ticks
    );
    if let Some(t) = &pil.timing {
        for (name, u) in [
            ("guidance + outer", &t.outer),
            ("inner", &t.inner),
            ("whole tick", &t.tick),
        ] {
            s += &format!(
                "  {name:<17} {:>6} instructions mean, {:>6} worst (tick {}), {:.1} / {:.1} us at 168 MHz\n",
                u.instructions_mean,
                u.instructions_max,
                u.worst_tick,
                u.time_mean_us,
                u.time_max_us
            );
        }
        s += &format!(
            "  missed deadlines  {} of {} ticks (inner period {} instructions at 168 MHz)\n",
            t.missed_deadlines, pil.ticks, t.deadline_instructions
        );
    }
    s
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
            crate::stdout::eprint(&format!(
                "timing: {name:<28} {:>8.2} ms\n",
                d.as_secs_f64() * 1e3
            ));
        }
        crate::stdout::eprint(&format!(
            "timing: {:<28} {:>8.2} ms\n",
            "total (after process start)",
            self.start.elapsed().as_secs_f64() * 1e3
        ));
        if let Some(kb) = peak_rss_kb() {
            crate::stdout::eprint(&format!(
                "timing: {:<28} {:>8.1} MB\n",
                "peak memory (VmHWM)",
                kb as f64 / 1024.0
            ));
        }
    }
}

/// The process's peak resident memory, kB (Linux's `VmHWM`), for
/// `--timings` and crates/quad-cli/benches/memory.sh.
fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
