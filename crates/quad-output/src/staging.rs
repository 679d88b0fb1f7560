//! A run's files as one set: written into a staging folder beside them,
//! then moved into place together, so that an output folder holds one
//! run's files or the previous run's (a full disk used to leave a new
//! `run.csv` beside the previous run's `summary.json`). The moves are
//! renames, one per file, the set's seal (`summary.json`, `sweep.json`)
//! last: a `kill -9` in the microseconds between them can leave some of
//! the new files beside the previous seal, never a new seal beside an old
//! file. An atomic swap of the whole set would need the output folder to
//! be a link or to be replaced itself, which users' paths and the folder's
//! lock both forbid.
//!
//! The staging folder is `.quad-staging-<pid>-<n>` in the output folder
//! (the same file system, so each move is a rename); it is removed however
//! the write ends, and one left by a process that was killed is removed by
//! the next write into that folder, as are the temporary files
//! (`.<name>.tmp-<pid>-<n>`) of [`atomic`](super::atomic) writes that a
//! killed process left.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The prefix of a staging folder's name.
const PREFIX: &str = ".quad-staging-";

/// A staging folder, removed with what it still holds when dropped.
pub struct Staging {
    path: PathBuf,
}

impl Staging {
    /// Creates a fresh staging folder in `dir`.
    pub fn create(dir: &Path) -> io::Result<Self> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = dir.join(format!("{PREFIX}{}-{n}", std::process::id()));
        // Created and listed under the lock: a signal handler's removal
        // (which takes the lock and keeps it) either comes first, and the
        // folder is never made, or finds it listed. Made before being
        // listed, the folder was left when the signal fell in between.
        let mut live = super::temporaries::hold();
        fs::create_dir(&path)?;
        live.push(path.clone());
        drop(live);
        Ok(Self { path })
    }

    /// Where the file `name` is staged.
    pub fn file(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // NOTE: best effort; after a commit the folder is empty.
        let _ = fs::remove_dir_all(&self.path);
        super::temporaries::forget(&self.path);
    }
}

/// Removes the files `stale` (the previous set's files that the new set
/// does not have), then moves each staged file onto its target, in order:
/// the last move is the set's seal. Every target is checked first (it must
/// be absent or a file: a folder in the way would stop the moves half
/// done); the moves are renames within one file system.
///
/// # Errors
///
/// The target and the error, before anything moved (a target in the way)
/// or at the move that failed.
///
/// A target that is a device, FIFO or socket (or a link to one) is not
/// replaced: the staged file is copied into it, before any rename, so a
/// failed copy (ENOSPC on `/dev/full`) leaves the previous files.
pub fn commit(moves: &[(PathBuf, PathBuf)], stale: &[PathBuf]) -> Result<(), (PathBuf, io::Error)> {
    use super::atomic::Target;
    let mut kinds = Vec::with_capacity(moves.len());
    for (_, target) in moves {
        let kind = super::atomic::target(target).map_err(|e| (target.clone(), e))?;
        kinds.push(kind);
    }
    for ((staged, target), kind) in moves.iter().zip(&kinds) {
        if *kind == Target::WriteThrough {
            super::atomic::copy_through(staged, target).map_err(|e| (target.clone(), e))?;
        }
    }
    // A signal handler removing the temporaries waits for the whole set.
    let _moving = super::temporaries::hold();
    for old in stale {
        fs::remove_file(old).map_err(|e| (old.clone(), e))?;
    }
    for ((staged, target), kind) in moves.iter().zip(&kinds) {
        if *kind == Target::Replace {
            fs::rename(staged, target).map_err(|e| (target.clone(), e))?;
        }
    }
    Ok(())
}

/// Removes from `dir` the staging folders and temporary files of processes
/// that are no longer running (where the platform tells: `/proc`).
pub fn remove_stale(dir: &Path) {
    let proc = Path::new("/proc");
    if !proc.is_dir() {
        return;
    }
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(pid) = owner(name) else { continue };
        if pid != std::process::id() && !proc.join(pid.to_string()).exists() {
            let path = entry.path();
            let _ = if path.is_dir() {
                fs::remove_dir_all(&path)
            } else {
                fs::remove_file(&path)
            };
        }
    }
}

/// The process id in a staging folder's or a temporary file's name.
fn owner(name: &str) -> Option<u32> {
    let rest = if let Some(rest) = name.strip_prefix(PREFIX) {
        rest
    } else if name.starts_with('.') {
        name.rsplit_once(".tmp-")?.1
    } else {
        return None;
    };
    let (pid, n) = rest.split_once('-')?;
    n.parse::<u64>().ok()?;
    pid.parse().ok()
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_staging_folder_is_made_under_the_lock_a_signal_handler_takes() {
        // Issue 28, item 13: the folder was made, then listed; a signal in
        // between left it. Here the test holds the lock as the handler
        // would: the folder must not appear until it is released.
        let dir = tempfile::tempdir().unwrap();
        let held = super::super::temporaries::hold();
        let maker = {
            let dir = dir.path().to_owned();
            std::thread::spawn(move || super::Staging::create(&dir).map(drop))
        };
        std::thread::sleep(std::time::Duration::from_millis(100));
        let made = std::fs::read_dir(dir.path()).unwrap().count();
        drop(held);
        maker.join().unwrap().unwrap();
        assert_eq!(
            made, 0,
            "the staging folder was made while the lock was held"
        );
    }

    use super::*;

    #[test]
    fn owners_are_read_from_the_names() {
        assert_eq!(owner(".quad-staging-123-4"), Some(123));
        assert_eq!(owner(".run.csv.tmp-77-0"), Some(77));
        assert_eq!(owner("run.csv"), None);
        assert_eq!(owner(".hidden"), None);
        assert_eq!(owner(".x.tmp-abc-1"), None);
    }

    #[test]
    fn the_stale_files_go_first_and_the_seal_moves_last() {
        // Issue 28, item 8: what a kill between the moves can leave. The
        // seal's move fails here (its staged file is on another file
        // system, so the rename cannot be made): everything before it has
        // happened, so a seal in place means the whole set is.
        use std::os::unix::fs::MetadataExt;
        let dir = tempfile::tempdir().unwrap();
        let dev = |p: &Path| fs::metadata(p).unwrap().dev();
        let other = match tempfile::tempdir_in("/dev/shm") {
            Ok(other) if dev(dir.path()) != dev(other.path()) => other,
            _ => {
                eprintln!("skipped: no second file system (/dev/shm) to make a rename fail");
                return;
            }
        };
        let d = dir.path();
        for (name, text) in [
            ("run.csv", "old"),
            ("run.mcap", "old"),
            ("summary.json", "old"),
        ] {
            fs::write(d.join(name), text).unwrap();
        }
        fs::write(d.join("new.csv"), "new").unwrap();
        fs::write(other.path().join("summary.json"), "new").unwrap();
        let moves = [
            (d.join("new.csv"), d.join("run.csv")),
            (other.path().join("summary.json"), d.join("summary.json")),
        ];
        let (failed, _) = commit(&moves, &[d.join("run.mcap")]).unwrap_err();
        assert_eq!(failed, d.join("summary.json"));
        assert!(!d.join("run.mcap").exists(), "the stale file goes first");
        assert_eq!(fs::read_to_string(d.join("run.csv")).unwrap(), "new");
        assert_eq!(fs::read_to_string(d.join("summary.json")).unwrap(), "old");
        assert_eq!(
            crate::Format::ALL.last(),
            Some(&crate::Format::Summary),
            "write_all's seal is summary.json"
        );
    }

    #[test]
    fn stale_leftovers_go_and_live_ones_stay() {
        if !Path::new("/proc").is_dir() {
            return; // the platform cannot tell which processes are running
        }
        let dir = tempfile::tempdir().unwrap();
        let dead = u32::MAX - 1; // no such process
        fs::create_dir(dir.path().join(format!("{PREFIX}{dead}-0"))).unwrap();
        fs::write(dir.path().join(format!("{PREFIX}{dead}-0/run.csv")), "x").unwrap();
        fs::write(dir.path().join(format!(".run.csv.tmp-{dead}-3")), "x").unwrap();
        let mine = format!(".run.mcap.tmp-{}-0", std::process::id());
        fs::write(dir.path().join(&mine), "x").unwrap();
        fs::write(dir.path().join("run.csv"), "keep").unwrap();
        remove_stale(dir.path());
        let mut left: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, [mine, "run.csv".to_string()]);
    }
}
