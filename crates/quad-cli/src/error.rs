//! Everything that makes a command exit with code 2 (bad input or usage),
//! said so that the user can fix it.

use std::io;
use std::path::PathBuf;

use quad_output::OutputError;
use quad_scenario::ScenarioError;
use quad_sim::SetupError;
use quad_sim::metrics::MetricsError;

/// A command could not do its job. Every variant exits with code 2 but a
/// failed processor-in-the-loop link (3) and a live view that could not
/// start (4, [`CliError::exit_code`]).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The scenario names a Python controller (`controller.kind =
    /// "python"`), which this binary cannot fly.
    #[error(
        "{scenario}: controller.kind = \"python\" (controller.entry = \"{entry}\"): the scenario names a Python controller, and the quad binary has no Python\n\
         help: run it with `python -m quadsim {command} {path}` (the quadsim Python package; docs/your-controller.md)"
    )]
    PythonController {
        /// The scenario file.
        scenario: String,
        /// Its `controller.entry`.
        entry: String,
        /// `run` or `sweep`.
        command: &'static str,
        /// What the user passed (the scenario or the sweep file).
        path: String,
    },
    /// The scenario could not be read, parsed or validated (its message
    /// names the file, line and column or the key, and what is allowed).
    #[error("{0}")]
    Scenario(Box<ScenarioError>),
    /// The validated scenario was still refused when the run was built.
    #[error("{origin}: {source}")]
    Setup {
        /// The scenario file.
        origin: String,
        /// Why.
        #[source]
        source: SetupError,
    },
    /// The output folder could not be created or written to.
    #[error(
        "cannot create or write in the output folder `{}`: {source}\nhelp: choose a writable folder with --out DIR",
        path.display()
    )]
    CreateDir {
        /// The folder.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: io::Error,
    },
    /// Another `quad` is writing in the output folder (it holds its lock).
    #[error(
        "the output folder `{}` is in use by another quad run or sweep (it holds the folder's lock)\n\
         help: wait for it to end, or choose another folder with --out DIR",
        path.display()
    )]
    Busy {
        /// The folder.
        path: PathBuf,
    },
    /// An output file could not be written (its message names the file).
    #[error("{0}\nhelp: check that the folder is writable, or choose another with --out DIR")]
    Output(#[from] OutputError),
    /// The run logged too few rows for metrics, so no summary can be written.
    #[error("no metrics: {0}\nhelp: lengthen sim.duration (at least two logged rows are needed)")]
    Metrics(#[from] MetricsError),
    /// A folder stands where the run writes one of its files.
    #[error(
        "cannot write `{}`: it is a folder, where the run writes a file (found before the run)\n\
         help: remove it, or choose another folder with --out DIR",
        path.display()
    )]
    FolderInTheWay {
        /// The folder.
        path: PathBuf,
    },
    /// The run diverged before two rows were logged: no metrics.
    #[error(
        "the run {0}, before two rows were logged (no metrics, no files)\n\
         help: look for an extreme value in the scenario or --set (a wind, force, \
         initial state or vehicle parameter far out of range)"
    )]
    DivergedAtOnce(String),
    /// The run's log did not fit in memory (a chunk of it could not be
    /// allocated): nothing is written.
    #[error(
        "out of memory: {0} (no files written)\n\
         help: raise output.decimation, shorten sim.duration, or write neither run.csv nor \
         run.mcap (`--format summary` keeps no log); or allow the process more memory (ulimit -v)"
    )]
    OutOfMemory(String),
    /// `quad init` would overwrite a file.
    #[error("`{}` already exists; pass --force to overwrite it", path.display())]
    InitExists {
        /// The file.
        path: PathBuf,
    },
    /// `quad init` could not write its file.
    #[error("cannot write `{}`: {source}", path.display())]
    InitWrite {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: io::Error,
    },
    /// Standard output could not be written (not a broken pipe: that ends
    /// the command quietly).
    #[error("cannot write to standard output: {0}")]
    Stdout(#[source] io::Error),
    /// A processor-in-the-loop run failed.
    #[error("processor in the loop: {0}")]
    Pil(#[from] quad_pil_host::PilError),
    /// The live view could not start (its port is in use).
    #[error("{0}")]
    Live(#[from] quad_live::LiveError),
    /// A recording could not be replayed.
    #[error("{0}")]
    Replay(#[from] quad_live::ReplayError),
    /// `quad init` was given a name that cannot name a scenario.
    #[error("`{name}` cannot name a scenario: {reason}")]
    InitName {
        /// The name as given.
        name: String,
        /// Why not.
        reason: &'static str,
    },
}

/// Exit code of a live view that could not start (its port in use).
pub const EXIT_LIVE: u8 = 4;

impl CliError {
    /// The process exit code: 3 for a failed processor-in-the-loop link, 2
    /// for everything else (a scenario the board cannot fly is bad input).
    pub fn exit_code(&self) -> u8 {
        use quad_pil_host::PilError;
        match self {
            Self::Pil(PilError::Config(_) | PilError::Setup(_)) => 2,
            Self::Pil(_) => 3,
            Self::Live(_) | Self::Replay(quad_live::ReplayError::Live(_)) => EXIT_LIVE,
            _ => 2,
        }
    }
}

impl From<ScenarioError> for CliError {
    fn from(e: ScenarioError) -> Self {
        // NOTE: boxed: a ScenarioError is large, and so would every Result be.
        Self::Scenario(Box::new(e))
    }
}
