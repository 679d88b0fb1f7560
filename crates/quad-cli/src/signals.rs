//! SIGINT and SIGTERM (ctrlc's handler thread, not a signal context).
//!
//! `quad run` and `quad init` stop at once: the temporary files and the
//! staging folder being written are removed (a long run's reach hundreds of
//! megabytes), the output folder keeps its previous files, exit 130. A
//! sweep stops between batches at the first signal (its runs kept for
//! `--resume`), and at the second like `quad run`.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// Exit code of a command stopped by a signal (128 + SIGINT).
pub const EXIT_INTERRUPTED: i32 = 130;

/// The exit code of a run whose files are written and whose live view is
/// still being served (-1: none such).
static SERVING: AtomicI32 = AtomicI32::new(-1);

/// From now on, a signal ends the process with `code` (the run's verdict):
/// its files are written, only its live view is still being served.
pub fn serving_after_run(code: u8) {
    SERVING.store(i32::from(code), Ordering::SeqCst);
}

/// Removes what this process was writing, says so, exits 130; or, once the
/// files are written and only the live view runs, exits with the run's code.
fn stop_now() -> ! {
    let serving = SERVING.load(Ordering::SeqCst);
    if serving >= 0 {
        crate::stdout::eprint("quad: live view stopped\n");
        std::process::exit(serving);
    }
    quad_pil_host::stop_emulators();
    let removed = quad_output::remove_temporaries();
    crate::stdout::eprint(&format!(
        "quad: interrupted{}; the output folder keeps its previous files\n",
        if removed > 0 {
            " (its unfinished files removed)"
        } else {
            ""
        }
    ));
    std::process::exit(EXIT_INTERRUPTED)
}

/// The first signal ends the process (see the module's doc).
pub fn stop_at_once() {
    // NOTE: installed once per process; `quad` runs one command.
    let _ = ctrlc::set_handler(|| stop_now());
}

/// The first signal sets `flag` (the caller stops at its next check), the
/// second ends the process as [`stop_at_once`] does.
pub fn stop_gently(flag: &'static AtomicBool) {
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            stop_now();
        }
    });
}
