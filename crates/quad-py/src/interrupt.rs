//! Long calls that Ctrl-C stops: the work runs on a scoped thread without
//! the GIL, while the calling thread wakes every [`POLL`], takes the GIL,
//! checks for signals (a pending `KeyboardInterrupt` is raised there, as
//! Python's own sleeps do) and reports progress. On a signal the work is
//! told to stop (its `AtomicBool`) and joined before the error is raised.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the calling thread checks for signals and reports progress.
pub(crate) const POLL: Duration = Duration::from_millis(10);

/// Runs `work(stop)` on another thread; calls `tick` (with the GIL) every
/// [`POLL`] while it runs and once when it is done. A signal or an error of
/// `tick` sets `stop`, waits for `work` to return, and is raised.
pub(crate) fn interruptible<R: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> R + Send,
    mut tick: impl FnMut(Python<'_>) -> PyResult<()>,
) -> PyResult<R> {
    let stop = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let handle = scope.spawn(|| work(&stop));
        loop {
            let finished = py.detach(|| {
                let step = Duration::from_millis(1);
                let mut waited = Duration::ZERO;
                while !handle.is_finished() && waited < POLL {
                    std::thread::sleep(step);
                    waited += step;
                }
                handle.is_finished()
            });
            if finished {
                break;
            }
            if let Err(e) = py.check_signals().and_then(|()| tick(py)) {
                stop.store(true, Ordering::Relaxed);
                let _ = py.detach(|| handle.join());
                return Err(e);
            }
        }
        let result = match py.detach(|| handle.join()) {
            Ok(r) => r,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        tick(py)?;
        Ok(result)
    })
}
