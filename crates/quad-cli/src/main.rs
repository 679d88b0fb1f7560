//! `quad`: runs, checks and starts quadrotor scenarios (TOML files) on the
//! quad-sim closed loop. See `quad --help` and the README's "quad CLI"
//! section.
//!
//! `main` is thin: parse the arguments, dispatch to a command, map the result
//! to an exit code. The commands return typed errors ([`error::CliError`]);
//! anyhow appears only here, at the top.

// NOTE: the doc comments of `cli.rs` are clap's help text, written for the
// terminal (`[output]`, `out/<scenario name>/`), not rustdoc's markup.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]
// NOTE: `eprintln!` panics when stderr cannot be written and `println!`
// when stdout cannot: every write goes through `stdout::print` or
// `stdout::eprint` (issue 28).
#![deny(clippy::print_stderr, clippy::print_stdout)]

mod check;
mod cli;
mod error;
mod init;
mod out_dir;
mod progress;
mod report;
mod run;
mod signals;
mod stdout;
mod sweep;
mod template;

use std::process::ExitCode;

use cli::{Cli, Command};

/// What a command concluded, as the process exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Exit 0: the command succeeded (and a run met its pass criteria).
    Success,
    /// Exit 1: the run diverged or failed its pass criteria.
    Failed,
    /// Exit 130 (128 + SIGINT, the shell's convention): a sweep stopped by
    /// SIGINT or SIGTERM, its finished runs kept for `--resume` (a run
    /// stopped by a signal exits 130 from [`signals`]).
    Interrupted,
}

/// Exit code of bad input or usage (clap uses it for usage errors too).
pub const EXIT_BAD_INPUT: u8 = 2;

fn main() -> ExitCode {
    ignore_file_size_signal();
    let cli = match cli::parse(std::env::args_os()) {
        Ok(cli) => cli,
        Err(code) => return ExitCode::from(code),
    };
    match dispatch(cli) {
        Ok(Verdict::Success) => ExitCode::SUCCESS,
        Ok(Verdict::Failed) => ExitCode::from(1),
        Ok(Verdict::Interrupted) => ExitCode::from(signals::EXIT_INTERRUPTED as u8),
        Err(err) => {
            stdout::eprint(&format!("error: {err}\n"));
            let code = err
                .downcast_ref::<error::CliError>()
                .map_or(EXIT_BAD_INPUT, error::CliError::exit_code);
            ExitCode::from(code)
        }
    }
}

/// Ignores SIGXFSZ: past `ulimit -f` the kernel's default kills the
/// process (exit 153, no message, its temporary files left); ignored, the
/// write fails with EFBIG, which is reported as any other write error
/// (exit 2, the unfinished files removed).
fn ignore_file_size_signal() {
    // SAFETY: setting a signal's disposition to SIG_IGN, before any other
    // thread exists, installs no handler and touches no memory of ours.
    #[allow(unsafe_code)]
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<Verdict> {
    Ok(match cli.command {
        Command::Run(args) => {
            signals::stop_at_once();
            run::run(&args)?
        }
        Command::Check(args) => check::check(&args)?,
        Command::Init(args) => {
            signals::stop_at_once();
            init::init(&args)?
        }
        Command::Sweep(args) => sweep::sweep(&args)?,
        Command::Replay(args) => {
            signals::stop_at_once();
            replay(&args)?
        }
        Command::Presets => {
            stdout::print(&quad_scenario::vehicles::table())?;
            Verdict::Success
        }
    })
}

/// `quad replay`: a recording served live.
fn replay(args: &cli::ReplayArgs) -> Result<Verdict, error::CliError> {
    let path = if args.recording.is_dir() {
        args.recording.join(quad_output::Format::Mcap.file_name())
    } else {
        args.recording.clone()
    };
    // Replay writes nothing: a signal ends it with 0.
    signals::serving_after_run(0);
    let view = &args.view;
    quad_live::replay(&path, view.port, view.speed, view.live_linger, |port| {
        stdout::eprint(&format!(
            "live: serving {} at ws://127.0.0.1:{port} (Foxglove: Open connection, Foxglove \
             WebSocket; layout docs/foxglove/quadsim-layout.json)\n",
            path.display()
        ));
    })?;
    Ok(Verdict::Success)
}
