//! The temporary files and staging folders this process is writing, so
//! that a front end's SIGINT/SIGTERM handler can remove them before the
//! process exits ([`remove_all`]) instead of leaving them for the next run
//! to clean up (a long run's temporaries reach hundreds of megabytes).
//!
//! Moving files into place (a rename, or a staged set's renames) happens
//! while holding the same lock ([`hold`]), so a signal never lands between
//! two moves of one set: the handler waits for the moves to finish, then
//! removes what is left.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The list, locked: held while files move into place (the list is the
/// guard's), and by every change to it.
pub(crate) fn hold() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the lock leaves the list valid: go on with it.
    LIVE.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// `path` is no longer a temporary (moved into place or removed); `list` is
/// the held lock's.
pub(crate) fn forget_in(list: &mut Vec<PathBuf>, path: &Path) {
    if let Some(i) = list.iter().rposition(|p| p == path) {
        list.swap_remove(i);
    }
}

/// [`forget_in`], taking the lock.
pub(crate) fn forget(path: &Path) {
    forget_in(&mut hold(), path);
}

/// Removes every temporary file and staging folder this process is
/// writing, and keeps the lock, so that nothing is moved into place
/// afterwards: for a signal handler that exits the process right after.
/// Returns how many were removed.
pub fn remove_all() -> usize {
    let mut list = hold();
    let n = list.len();
    for path in list.drain(..) {
        // NOTE: best effort, the process is about to exit.
        let _ = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
    }
    std::mem::forget(list);
    n
}
