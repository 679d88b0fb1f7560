//! Standard output, as ripgrep and cargo treat it: a reader that goes away
//! (`quad sweep ... | head`) is not an error, the command ends quietly with
//! its own exit code; any other write error (`>/dev/full`) is one, exit 2
//! with a message. `println!` would panic on either.
//!
//! Standard error goes through [`eprint`] only: `eprintln!` panics ("failed
//! printing to stderr", exit 101) when stderr is full or a closed pipe, and
//! a message that cannot be shown must not change the exit code (the lint
//! `clippy::print_stderr` in `main.rs` keeps it so).

use std::io::{self, Write};

use crate::error::CliError;

/// Writes `text` to stdout and flushes it.
///
/// # Errors
///
/// [`CliError::Stdout`] for a write error other than a broken pipe.
pub fn print(text: &str) -> Result<(), CliError> {
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => Err(CliError::Stdout(e)),
        _ => Ok(()),
    }
}

/// Writes `text` to stderr, ignoring a write error: stderr is where errors
/// are reported, so one writing there has nowhere to go, and the command's
/// exit code already says how it ended. Numbers print short (`1e308`, not
/// 309 digits: [`quad_sim::text::short_numbers`]), whichever crate wrote
/// the message.
pub fn eprint(text: &str) {
    let text = quad_sim::text::short_numbers(text);
    let mut err = io::stderr().lock();
    let _ = err.write_all(text.as_bytes()).and_then(|()| err.flush());
}
