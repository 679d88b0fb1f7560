//! `quad sweep`: Monte Carlo runs of a base scenario in parallel, then
//! `runs.csv` and `sweep.json`; or, with a boundary, a bisection for the
//! parameter value at which the pass criteria start to fail
//! (`boundary.json`).

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use quad_sweep::boundary::{BoundaryResult, Status};
use quad_sweep::journal::{Journal, JournalError};
use quad_sweep::output::{self, SweepSummary};
use quad_sweep::schema::BoundarySpec;
use quad_sweep::{Adjustments, Sweep};

use crate::Verdict;
use crate::cli::SweepArgs;

/// File names inside the output folder.
const RUNS: &str = "runs.csv";
const SUMMARY: &str = "sweep.json";
const BOUNDARY: &str = "boundary.json";

/// `quad sweep`. Failed runs are data: the verdict is always success once
/// the sweep has run.
///
/// # Errors
///
/// A bad sweep file, base scenario or argument, or an output that cannot be
/// written (exit code 2).
pub fn sweep(args: &SweepArgs) -> anyhow::Result<Verdict> {
    let boundary = match (&args.boundary, args.from, args.to) {
        (Some(key), Some(from), Some(to)) => {
            // Checked here: the sweep file's validation would blame its
            // `[sweep.boundary]` keys for the arguments' values.
            if let Err(e) =
                quad_sweep::boundary::check_bracket(from, to, args.tolerance, "`--from`")
            {
                anyhow::bail!(
                    "--{} {}: {}",
                    e.field,
                    if e.value.is_finite() {
                        quad_sim::text::Short(e.value).to_string()
                    } else {
                        quad_sweep::literal(e.value) // nan, inf, -inf
                    },
                    e.message
                );
            }
            Some(BoundarySpec {
                key: key.clone(),
                from,
                to,
                tolerance: args.tolerance,
                options: args.option.clone(),
            })
        }
        (None, None, None) => None,
        _ => anyhow::bail!("--boundary KEY needs --from A and --to B (and the other way round)"),
    };
    if let Some(n) = args.threads
        && !(1..=quad_sweep::MAX_THREADS).contains(&n)
    {
        anyhow::bail!(
            "--threads {n}: must be 1 to {} (runs are CPU-bound; one per core is the default)",
            quad_sweep::MAX_THREADS
        );
    }
    if args.runs == Some(0) {
        // Checked here: the sweep file's validation would blame its own
        // `runs = ...` line for the argument's value.
        anyhow::bail!("--runs 0: must be at least 1 (the number of Monte Carlo samples)");
    }
    let only_boundary = boundary.is_some();
    let adjust = Adjustments {
        runs: args.runs,
        seed: args.seed,
        overrides: args.overrides.set.clone(),
        boundary,
    };
    let sweep = Sweep::load(&args.sweep, &adjust)?;
    if let Some(python) = sweep.python_controller() {
        return Err(crate::error::CliError::PythonController {
            scenario: sweep.scenario_origin(),
            entry: python.entry,
            command: "sweep",
            path: args.sweep.display().to_string(),
        }
        .into());
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&sweep.name));
    crate::out_dir::prepare(&dir)?;
    // Held for the sweep's life: its journal and files are its own.
    let _lock = crate::out_dir::lock(&dir)?;
    let base = replay_base(&sweep.scenario);
    let mut text = String::new();
    if args.resume && (only_boundary || sweep.runs() == 0) {
        anyhow::bail!(
            "--resume finishes the Monte Carlo runs of a sweep; this one has none to resume"
        );
    }
    if !only_boundary && sweep.runs() > 0 {
        match monte_carlo(&sweep, args, &dir, &base)? {
            Some(report) => text += &report,
            None => return Ok(Verdict::Interrupted),
        }
    }
    if let Some(b) = &sweep.boundary {
        let start = Instant::now();
        let results = sweep.search(b);
        let elapsed = start.elapsed().as_secs_f64();
        output::write_json(&dir.join(BOUNDARY), &results)?;
        text += &describe_boundary(&results, &base, elapsed, &dir.join(BOUNDARY));
    }
    if !args.quiet {
        crate::stdout::print(&text)?;
    }
    Ok(Verdict::Success)
}

/// Runs per batch between two journal appends: a stop loses at most the
/// batch in flight (a fraction of a second of runs on two cores).
const BATCH: usize = 256;

/// Set by SIGINT or SIGTERM; a second signal ends the process at once.
static STOP: AtomicBool = AtomicBool::new(false);

/// The Monte Carlo runs in batches, each appended to the journal; `None`
/// when a signal stopped them (what is done is kept, and said).
fn monte_carlo(
    sweep: &Sweep,
    args: &SweepArgs,
    dir: &Path,
    base: &str,
) -> anyhow::Result<Option<String>> {
    let n = sweep.runs();
    crate::signals::stop_gently(&STOP);
    let (mut journal, mut done) = if args.resume {
        Journal::resume(dir, sweep).map_err(|e| match e {
            JournalError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => anyhow::anyhow!(
                "--resume: no journal in `{}` (a sweep removes it when it completes; run without --resume)",
                dir.display()
            ),
            e => anyhow::anyhow!("--resume: {e}"),
        })?
    } else {
        // The runs an interrupted sweep kept are not thrown away unasked.
        let kept = dir.join(quad_sweep::journal::FILE);
        if !args.force && std::fs::symlink_metadata(&kept).is_ok() {
            anyhow::bail!(
                "`{}` holds the runs of a sweep that did not finish\n\
                 help: finish it with the same command and --resume, or pass --force to throw \
                 its runs away and start again",
                kept.display()
            );
        }
        (Journal::create(dir, sweep)?, 0)
    };
    let bar = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = ProgressBar::with_draw_target(Some(n as u64), ProgressDrawTarget::stderr());
        let style =
            ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs (eta {eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> ");
        bar.set_style(style);
        bar.set_prefix("sweeping");
        bar
    });
    if let Some(bar) = &bar {
        bar.set_position(done as u64);
    }
    let start = Instant::now();
    let resumed = done;
    let completed = sweep.run_batches(
        resumed..n,
        BATCH,
        args.threads,
        &|| {
            if let Some(bar) = &bar {
                bar.inc(1);
            }
        },
        &STOP,
        |batch| {
            // The runs live in the journal only: memory stays flat
            // however many there are.
            journal.append(&batch)?;
            done += batch.len();
            Ok::<_, anyhow::Error>(())
        },
    )?;
    if !completed {
        if let Some(bar) = bar {
            bar.abandon();
        }
        crate::stdout::eprint(&format!(
            "{}: interrupted after {} of {n} runs; they are kept in {}\n\
             finish the sweep with the same command and --resume\n",
            sweep.name,
            done,
            journal.path().display()
        ));
        return Ok(None);
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let elapsed = start.elapsed().as_secs_f64();
    let runs = journal.runs(sweep);
    let summary = SweepSummary::from_source(sweep, &runs)?;
    let runs_path = dir.join(RUNS);
    let summary_path = dir.join(SUMMARY);
    output::write_set(&runs_path, &summary_path, sweep, &runs, &summary)?;
    journal.remove()?;

    let threads = args.threads.unwrap_or_else(rayon_threads);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{}: {n} run{} of {} in {elapsed:.2} s on {threads} thread{}{}",
        sweep.name,
        if n == 1 { "" } else { "s" },
        sweep.scenario.display(),
        if threads == 1 { "" } else { "s" },
        if resumed > 0 {
            format!(" ({resumed} from the journal)")
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        t,
        "  passed {} of {n} ({:.1} %), diverged {}, invalid {}",
        summary.passed,
        100.0 * summary.success_rate,
        summary.diverged,
        summary.invalid
    );
    let _ = writeln!(t, "  worst runs (largest position error), replay with:");
    for w in &summary.worst {
        let e = w
            .position_max_error
            .map_or_else(|| "-".to_string(), |e| format!("{e:.3} m"));
        let _ = writeln!(
            t,
            "    #{} {} {e}: {}",
            w.index,
            w.termination,
            replay(base, &w.overrides)
        );
    }
    let _ = writeln!(
        t,
        "  wrote {} and {}",
        runs_path.display(),
        summary_path.display()
    );
    Ok(Some(t))
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

fn describe_boundary(results: &[BoundaryResult], base: &str, elapsed: f64, path: &Path) -> String {
    let mut t = String::new();
    for r in results {
        let label = r
            .option
            .as_deref()
            .map_or_else(String::new, |o| format!(" with {o}"));
        let runs = r.probes.len();
        let _ = match r.status {
            Status::Found => writeln!(
                t,
                "boundary of {}{label}: passes at {} and fails at {} (tolerance {}, {runs} runs)\n  replay the failing run: {}",
                r.key,
                r.passing.unwrap_or(f64::NAN),
                r.failing.unwrap_or(f64::NAN),
                r.tolerance,
                replay(base, &r.failing_overrides)
            ),
            Status::FailsAtFrom => writeln!(
                t,
                "boundary of {}{label}: none, it fails already at --from {} ({runs} run)",
                r.key,
                r.failing.unwrap_or(f64::NAN)
            ),
            Status::PassesAtTo => writeln!(
                t,
                "boundary of {}{label}: none, it still passes at --to {} ({runs} runs)",
                r.key,
                r.passing.unwrap_or(f64::NAN)
            ),
        };
    }
    let _ = writeln!(t, "  in {elapsed:.2} s; wrote {}", path.display());
    t
}

/// The base scenario as the user would name it.
fn replay_base(scenario: &Path) -> String {
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    let shown = scenario.strip_prefix(&cwd).unwrap_or(scenario);
    shell_quote(&shown.display().to_string())
}

/// `quad run BASE --set ... --set ...`, quoted for a POSIX shell.
fn replay(base: &str, overrides: &[String]) -> String {
    let mut s = format!("quad run {base}");
    for o in overrides {
        s.push_str(" --set ");
        s.push_str(&shell_quote(o));
    }
    s
}

fn shell_quote(s: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "._-/=+,:@".contains(c);
    if !s.is_empty() && s.chars().all(safe) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replay_quotes_what_the_shell_would_split() {
        let set = [
            "vehicle.mass=0.7".to_string(),
            "wind.mean[0]=1.5".to_string(),
            "controller.preset=\"tuned\"".to_string(),
        ];
        assert_eq!(
            replay("a.toml", &set),
            "quad run a.toml --set vehicle.mass=0.7 --set 'wind.mean[0]=1.5' --set 'controller.preset=\"tuned\"'"
        );
    }
}
