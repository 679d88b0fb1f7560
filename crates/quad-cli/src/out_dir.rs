//! The output folder, made ready before anything is simulated: created, and
//! proved writable by creating (and removing) a file in it, so that a long
//! run does not end with "cannot write" (permissions, a read-only mount).

use std::path::Path;

use crate::error::CliError;

/// Creates `dir` (and its parents) and checks that a file can be created in
/// it.
///
/// # Errors
///
/// [`CliError::CreateDir`] when either fails.
pub fn prepare(dir: &Path) -> Result<(), CliError> {
    let err = |source| CliError::CreateDir {
        path: dir.to_path_buf(),
        source,
    };
    if std::fs::metadata(dir).is_ok_and(|m| !m.is_dir()) {
        // Not "File exists (os error 17)".
        return Err(err(std::io::Error::new(
            std::io::ErrorKind::AlreadyExists,
            "it is a file, not a folder",
        )));
    }
    std::fs::create_dir_all(dir).map_err(err)?;
    // NOTE: tempfile removes the probe when it is dropped.
    tempfile::Builder::new()
        .prefix(".quad-write-check")
        .tempfile_in(dir)
        .map_err(err)?;
    Ok(())
}

/// The output folder, locked for one command's life (see [`lock`]).
#[must_use = "the folder is unlocked when this is dropped"]
#[derive(Debug)]
pub struct Lock {
    _dir: std::fs::File,
}

/// Locks `dir` (which must exist) for this process: an advisory lock
/// (`flock`) on the folder itself, so no lock file is left behind, and the
/// operating system releases it when the process ends however it ends (a
/// `kill -9` leaves no stale lock). Two sweeps into one folder used to fly
/// every run and then lose both (their journals mixed, no `runs.csv`); two
/// runs could leave one's `run.csv` beside the other's `summary.json`.
///
/// # Errors
///
/// [`CliError::Busy`] at once when another `quad` holds the lock,
/// [`CliError::CreateDir`] when the folder cannot be opened or locked.
pub fn lock(dir: &Path) -> Result<Lock, CliError> {
    let err = |source| CliError::CreateDir {
        path: dir.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(dir).map_err(err)?;
    // NOTE: rustix's flock, not std's `File::try_lock` (the same flock, but
    // stable only since Rust 1.89; the workspace's MSRV is 1.85).
    use rustix::fs::{FlockOperation, flock};
    match flock(&file, FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => Ok(Lock { _dir: file }),
        Err(rustix::io::Errno::WOULDBLOCK) => Err(CliError::Busy {
            path: dir.to_path_buf(),
        }),
        Err(e) => Err(err(e.into())),
    }
}
