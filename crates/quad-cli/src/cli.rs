//! The command line: clap definitions, help texts, and the `quad
//! SCENARIO.toml` shortcut for `quad run SCENARIO.toml`.

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::builder::PossibleValue;
use clap::{Args, CommandFactory, Parser, Subcommand, ValueEnum};
use quad_output::Format;
use quad_sim::controller::ControllerKind;

const EXIT_CODES: &str = "\
Exit codes:
  0  success: the command did its job; a run completed and met its pass criteria
  1  the run diverged or failed a pass criterion (its files are still written)
  2  bad input or usage: unreadable or invalid scenario, bad --set, bad
     arguments, an output folder or file that cannot be written, or
     standard output (a closed pipe is not an error: quiet, own code)
  3  a processor-in-the-loop run (--pil) failed: QEMU or the board image
     missing, QEMU exited, no frame within --pil-timeout, a corrupt, lost
     or late frame, or a fault the board reported (no files written)
  4  the live view (--live, replay) could not start: its --port is in use
     (the message names it; nothing run or written)
  130  stopped by SIGINT or SIGTERM: a run or init at once (its unfinished
       files removed, the previous ones kept); a sweep between batches
       (its runs kept: --resume; a second signal stops it at once)";

const MAIN_EXAMPLES: &str = "\
Examples:
  quad scenarios/fig3-inner-loop.toml      run a scenario (short for `quad run ...`)
  quad run scenarios/starter.toml --out results/   write the files into results/
  quad run scenarios/starter.toml --set vehicle.mass=0.8 --set 'mission[0].altitude=1.2'
  quad check scenarios/starter.toml        validate a scenario without running it
  quad init hover                          write a commented starter, hover.toml

From the workspace root: cargo run --release -- scenarios/full-mission.toml";

const RUN_EXAMPLES: &str = "\
Examples:
  quad run scenarios/full-mission.toml
  quad run scenarios/starter.toml --out /tmp/run1 --format csv,summary
  quad run scenarios/starter.toml --set sim.seed=7 --set vehicle.mass=0.8 --quiet
  quad run scenarios/full-mission.toml --set 'mission[2].points=[[1, 0, 1], [1, 1, 1]]'
  quad run scenarios/fig3-inner-loop.toml --live --speed max --port 0 --live-linger 0

Live view (docs/live-view.md), then in Foxglove: Open connection, ws://127.0.0.1:8765:
  quad run scenarios/full-mission.toml --live            at real time, then until Ctrl-C
  quad run scenarios/full-mission.toml --live --speed 10 --live-linger 30";

/// `quad run`'s after-help: examples, the output files (from
/// [`Format::ALL`]), exit codes.
fn run_after_help() -> String {
    let files: String = Format::ALL
        .iter()
        .map(|f| format!("\n  {:<13} {}", f.file_name(), f.description()))
        .collect();
    format!(
        "{RUN_EXAMPLES}\n\nOutput files (in --out DIR, by default out/<scenario name>/):{files}\n\n\
         Each file is written to a temporary name and renamed when complete, so an\n\
         interrupted run never leaves a truncated file.\n\n{EXIT_CODES}"
    )
}

const CHECK_EXAMPLES: &str = "\
Examples:
  quad check scenarios/full-mission.toml
  quad check scenarios/starter.toml --set controller.gains.z.slope=4

Prints one line on success, e.g.
  OK full-mission: 60 s, plant 1000 Hz, inner 1000 Hz, outer 200 Hz, 6 mission segments";

const PRESETS_EXAMPLES: &str = "\
Examples:
  quad presets
  quad run scenarios/full-mission.toml --set vehicle.preset=x500 --set controller.kind=se3
  quad run scenarios/crazyflie-mission.toml

A scenario picks one with `vehicle.preset = \"NAME\"`; keys beside it override
it. docs/vehicles.md gives every value's source.";

const SWEEP_EXAMPLES: &str = "\
Examples:
  quad sweep scenarios/sweeps/robustness.toml
  quad sweep scenarios/sweeps/robustness.toml --runs 100 --threads 2 --out results/
  quad sweep scenarios/sweeps/robustness.toml --set sim.duration=5
  quad sweep scenarios/sweeps/robustness.toml --set pass.max_position_error=0.25 \\
      --boundary 'wind.mean[0]' --from 0 --to 20 --tolerance 0.1

Output files (in --out DIR, by default out/<sweep name>/):
  runs.csv       one row per run: index, seed, parameter values, termination,
                 passed (0/1), metrics (RMSE, max errors, tilt, settling, chattering)
  sweep.json     success rate, p5/p50/p95/max of every metric, the worst runs
                 with the --set overrides that replay each one with `quad run`
  boundary.json  with a boundary search: every probe and the final bracket

A run passes when it does not diverge and meets the base scenario's [pass]
criteria (add some with --set pass.max_position_error=...). Same --seed gives
the same rows whatever --threads. Failed runs are data: the exit code is 0
once the sweep has run.";

const INIT_EXAMPLES: &str = "\
Examples:
  quad init                 writes scenario.toml
  quad init hover           writes hover.toml, with name = \"hover\"
  quad init hover --force   overwrites an existing hover.toml

The starter flies take-off, hover and landing; every section is shown with its
keys commented (units, defaults, allowed values). Then: quad run hover.toml";

/// `quad`: quadrotor scenarios on the quad-sim closed loop.
#[derive(Debug, Parser)]
#[command(
    name = "quad",
    version,
    about = "Run, check and start quadrotor simulation scenarios",
    long_about = "Run, check and start quadrotor simulation scenarios.\n\n\
                  A scenario is a TOML file: vehicle, controller, mission, wind, noise, outputs and \
                  pass criteria. `quad SCENARIO.toml` is short for `quad run SCENARIO.toml`.",
    after_help = format!("{MAIN_EXAMPLES}\n\n{EXIT_CODES}"),
    arg_required_else_help = true,
    propagate_version = true
)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario, write its files and print a summary
    #[command(after_help = run_after_help())]
    Run(RunArgs),
    /// Validate a scenario without running it or writing anything
    #[command(after_help = format!("{CHECK_EXAMPLES}\n\n{EXIT_CODES}"))]
    Check(CheckArgs),
    /// Write a commented starter scenario
    #[command(after_help = format!("{INIT_EXAMPLES}\n\n{EXIT_CODES}"))]
    Init(InitArgs),
    /// Run a Monte Carlo sweep (or a failure-boundary search) over a scenario
    #[command(after_help = format!("{SWEEP_EXAMPLES}\n\n{EXIT_CODES}"))]
    Sweep(SweepArgs),
    /// List the vehicle library's presets with their key figures
    #[command(after_help = format!("{PRESETS_EXAMPLES}\n\n{EXIT_CODES}"))]
    Presets,
    /// Serve a recorded run.mcap live to Foxglove (WebSocket, 127.0.0.1)
    #[command(after_help = format!("{REPLAY_EXAMPLES}\n\n{EXIT_CODES}"))]
    Replay(ReplayArgs),
}

const REPLAY_EXAMPLES: &str = "\
Examples:
  quad replay out/full-mission/run.mcap
  quad replay out/full-mission/ --speed 10 --port 9000
  quad replay out/full-mission/run.mcap --speed max --live-linger 5

Every message of the file is sent on its topic, with its schema and
encoding, paced by its log time; then the last message of every topic again
each second until Ctrl-C (or --live-linger). Connect Foxglove to
ws://127.0.0.1:PORT and open docs/foxglove/quadsim-layout.json
(docs/live-view.md).";

/// How a live view is served: `--port`, `--speed`, `--live-linger`.
#[derive(Debug, Args)]
pub struct LiveArgs {
    /// Port of the live view on 127.0.0.1 (0: any free one, printed)
    #[arg(long, value_name = "N", default_value_t = quad_live::DEFAULT_PORT)]
    pub port: u16,
    /// Pace of the live view: sim seconds per wall second (1 is real time,
    /// 10 ten times faster), or `max` (as fast as the rows come)
    #[arg(long, value_name = "X|max", default_value = "1", value_parser = speed)]
    pub speed: quad_live::Speed,
    /// After the last row has been sent, keep serving the last state for
    /// this long, s [default: until Ctrl-C]
    #[arg(long, value_name = "SECONDS", value_parser = linger)]
    pub live_linger: Option<Duration>,
}

/// `--speed`: a positive factor or `max`.
fn speed(text: &str) -> Result<quad_live::Speed, String> {
    if text.trim() == "max" {
        return Ok(quad_live::Speed::Max);
    }
    match text.trim().parse::<f64>() {
        Ok(x) if (1e-3..=1e6).contains(&x) => Ok(quad_live::Speed::Factor(x)),
        _ => {
            Err("must be `max` or a number from 0.001 to 1e6 (sim seconds per wall second)".into())
        }
    }
}

/// `--live-linger`: 0 (exit at once) to a day.
fn linger(text: &str) -> Result<Duration, String> {
    if text.trim().parse::<f64>() == Ok(0.0) {
        return Ok(Duration::ZERO);
    }
    seconds(text).map_err(|e| format!("{e}, or 0 to exit as soon as the last row is sent"))
}

/// Arguments of `quad replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The recording: a run.mcap, or the output folder that holds one
    #[arg(value_name = "RUN.mcap")]
    pub recording: PathBuf,
    /// Serve it live (what replay does; accepted for symmetry with `quad run --live`)
    #[arg(long)]
    pub live: bool,
    /// The view.
    #[command(flatten)]
    pub view: LiveArgs,
}

/// `--set KEY=VALUE`, repeatable.
#[derive(Debug, Args)]
pub struct Overrides {
    /// Override a scenario key, dotted TOML path = TOML value (repeatable),
    /// e.g. vehicle.mass=0.8, 'mission[0].altitude=1.2', controller.preset=paper
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Arguments of `quad run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario file
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// Folder of the output files [default: out/<scenario name>/]
    #[arg(short, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Overrides.
    #[command(flatten)]
    pub overrides: Overrides,
    /// Files to write, comma separated; overrides the scenario's [output]
    /// flags [default: the scenario's, every format unless it says otherwise]
    #[arg(long, value_name = "FORMATS", value_delimiter = ',', num_args = 1)]
    pub format: Option<Vec<FormatArg>>,
    /// No progress bar and no summary table (errors and failures still go to
    /// stderr)
    #[arg(short, long)]
    pub quiet: bool,
    /// Print how long each phase took (load, simulate, metrics, each file) on
    /// stderr
    #[arg(long, hide = true)]
    pub timings: bool,
    /// Processor in the loop: fly the guidance and the controller (f32) on the
    /// emulated STM32F405 board (QEMU netduinoplus2, the firmware/pil image),
    /// the plant here, in lockstep over its serial link; summary.json gets a
    /// `pil` section with the instructions of the board's updates
    #[arg(long, conflicts_with = "pil_host")]
    pub pil: bool,
    /// The --pil flight software in this process instead (f32, untimed): the
    /// reference a --pil run is compared with
    #[arg(long)]
    pub pil_host: bool,
    /// The board image for --pil [default: $QUADSIM_PIL_IMAGE, else
    /// firmware/pil's build in the checkout that built quad, else in the
    /// current folder]
    #[arg(long, value_name = "ELF")]
    pub pil_image: Option<PathBuf>,
    /// The QEMU executable for --pil
    #[arg(long, value_name = "PATH", default_value = "qemu-system-arm")]
    pub qemu: PathBuf,
    /// Longest wait for one frame from the board with --pil, s (wall clock; 0.001 to 86400)
    #[arg(long, value_name = "SECONDS", default_value = "10", value_parser = seconds)]
    pub pil_timeout: Duration,
    /// Serve the run live to Foxglove over its WebSocket protocol on
    /// 127.0.0.1 while it flies (docs/live-view.md); the files are written
    /// as without it, byte for byte
    #[arg(long, conflicts_with_all = ["pil", "pil_host"])]
    pub live: bool,
    /// The live view (with --live).
    #[command(flatten)]
    pub view: LiveArgs,
}

/// The shortest and the longest duration an argument may give, s: 1 ms
/// (below it a wait times out "within 0ns") to 1 day.
pub const SECONDS_RANGE: (f64, f64) = (1e-3, 86_400.0);

/// A duration given in seconds on the command line. Every `Duration` made
/// from a user's number goes through here: `Duration::from_secs_f64` panics
/// on a number too large (1e308) and makes nothing of a tiny one (5e-324).
///
/// # Errors
///
/// What is allowed, for clap to print after the argument and its value.
pub fn seconds(text: &str) -> Result<Duration, String> {
    let (low, high) = SECONDS_RANGE;
    let allowed = format!("must be a number of seconds from {low} (1 ms) to {high} (1 day)");
    let secs: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("not a number; {allowed}"))?;
    if !(low..=high).contains(&secs) {
        return Err(allowed);
    }
    Duration::try_from_secs_f64(secs).map_err(|_| allowed)
}

/// Arguments of `quad check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The scenario file
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// Overrides.
    #[command(flatten)]
    pub overrides: Overrides,
}

/// Arguments of `quad sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The sweep file ([sweep] table naming the base scenario)
    #[arg(value_name = "SWEEP.toml")]
    pub sweep: PathBuf,
    /// Folder of the output files [default: out/<sweep name>/]
    #[arg(short, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads [default: one per core]
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Replace sweep.runs (random samples per grid point)
    #[arg(long, value_name = "N")]
    pub runs: Option<usize>,
    /// Replace sweep.seed (the master seed)
    #[arg(long, value_name = "SEED")]
    pub seed: Option<u64>,
    /// Overrides applied to every run, after the sweep's own.
    #[command(flatten)]
    pub overrides: Overrides,
    /// Search the failure boundary of this scenario key instead of the
    /// Monte Carlo runs (needs --from and --to)
    #[arg(long, value_name = "KEY")]
    pub boundary: Option<String>,
    /// Boundary search: a value that passes
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// Boundary search: a value that fails
    #[arg(long, value_name = "B", allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// Boundary search: width of the final bracket [default: |B - A| / 1000]
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Boundary search: repeat it with this KEY=VALUE override (repeatable),
    /// e.g. 'controller.switching.attitude={kind="sat"}'
    #[arg(long, value_name = "KEY=VALUE")]
    pub option: Vec<String>,
    /// No progress bar and no report on stdout
    #[arg(short, long)]
    pub quiet: bool,
    /// Finish a sweep that SIGINT or SIGTERM stopped: the runs kept in its
    /// output folder's journal are not flown again (give the same sweep
    /// file, --runs, --seed, --set and --out)
    #[arg(long)]
    pub resume: bool,
    /// Start the sweep again over the journal of an interrupted one in its
    /// output folder, throwing its kept runs away (without it, such a sweep
    /// is refused: finish it with --resume)
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
}

/// Arguments of `quad init`.
#[derive(Debug, Args)]
pub struct InitArgs {
    /// Name of the scenario; writes NAME.toml (a path is allowed: dir/NAME)
    #[arg(value_name = "NAME", default_value = "scenario")]
    pub name: String,
    /// Overwrite the file if it exists
    #[arg(short, long)]
    pub force: bool,
    /// The flight controller of the scenario: smc (the paper's sliding-mode
    /// controller), pid (PX4-style cascaded PID) or se3 (geometric, Lee et
    /// al. 2010); each with every setting at its default, commented
    #[arg(long, value_name = "KIND", default_value = "smc", value_parser = controller_kind())]
    pub controller: ControllerKind,
    /// The starter to write (each with the --controller's section)
    #[arg(long, value_name = "TEMPLATE", default_value = "hover")]
    pub template: crate::template::Template,
    /// List the templates and exit
    #[arg(long)]
    pub list: bool,
}

/// `smc`, `pid` or `se3`: quad-sim's [`ControllerKind`] names, which clap
/// lists in `--help` and in its error.
fn controller_kind() -> impl clap::builder::TypedValueParser<Value = ControllerKind> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(ControllerKind::ALL.map(ControllerKind::name)).map(
        |name| {
            ControllerKind::ALL
                .into_iter()
                .find(|k| k.name() == name)
                .unwrap_or_default()
        },
    )
}

/// An output format of `--format`: quad-sim's [`Format`], whose names and
/// files clap lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FormatArg(pub Format);

impl ValueEnum for FormatArg {
    fn value_variants<'a>() -> &'a [Self] {
        const ALL: [FormatArg; Format::ALL.len()] = {
            let mut all = [FormatArg(Format::Csv); Format::ALL.len()];
            let mut i = 0;
            while i < all.len() {
                all[i] = FormatArg(Format::ALL[i]);
                i += 1;
            }
            all
        };
        &ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.name()).help(self.0.file_name()))
    }
}

/// Parses the process arguments (on failure, prints clap's message and
/// returns the exit code: 2 for a usage error). A first argument that is
/// not a subcommand but names a scenario (ends in `.toml` or is an
/// existing file) gets `run` inserted before it.
///
/// # Errors
///
/// The exit code, once the usage error, the help or the version has been
/// printed: clap's own `exit` would ignore a failed write of `--help` or
/// `--version` to stdout (`>/dev/full` exiting 0), so such a write is
/// exit 2 with a message like any other stdout write, and a closed pipe
/// ends quietly.
pub fn parse(args: impl IntoIterator<Item = OsString>) -> Result<Cli, u8> {
    use std::io::Write;

    let err = match Cli::try_parse_from(with_run_shortcut(args.into_iter().collect())) {
        Ok(cli) => return Ok(cli),
        Err(err) => err,
    };
    // NOTE: clap's `print` writes (colour where the stream takes it) and
    // returns the write error instead of panicking; it does not flush.
    let printed = err.print();
    if err.use_stderr() {
        let _ = std::io::stderr().flush();
        // A usage error that cannot be shown is still exit 2.
        return Err(u8::try_from(err.exit_code()).unwrap_or(crate::EXIT_BAD_INPUT));
    }
    match printed.and_then(|()| std::io::stdout().flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            crate::stdout::eprint(&format!("error: {}\n", crate::error::CliError::Stdout(e)));
            Err(crate::EXIT_BAD_INPUT)
        }
        _ => Err(0),
    }
}

fn with_run_shortcut(mut args: Vec<OsString>) -> Vec<OsString> {
    if args.get(1).is_some_and(|a| names_a_scenario(a)) {
        args.insert(1, OsString::from("run"));
    }
    args
}

fn names_a_scenario(arg: &OsStr) -> bool {
    let text = arg.to_string_lossy();
    if text.starts_with('-') || text == "help" {
        return false;
    }
    let is_subcommand = Cli::command()
        .get_subcommands()
        .any(|c| c.get_name() == text);
    !is_subcommand && (text.ends_with(".toml") || Path::new(arg).is_file())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(list: &[&str]) -> Vec<OsString> {
        list.iter().map(OsString::from).collect()
    }

    #[test]
    fn definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn scenario_file_as_first_argument_means_run() {
        assert_eq!(
            with_run_shortcut(args(&["quad", "a.toml", "-q"])),
            args(&["quad", "run", "a.toml", "-q"])
        );
    }

    #[test]
    fn subcommands_and_flags_are_left_alone() {
        for list in [
            &["quad", "check", "a.toml"][..],
            &["quad", "--help"],
            &["quad", "help"],
            &["quad", "init"],
        ] {
            assert_eq!(with_run_shortcut(args(list)), args(list));
        }
    }
}
