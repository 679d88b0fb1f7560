//! Atomic file replacement: write to a temporary file beside the target,
//! flush it, then rename it onto the target.
//!
//! A rename within one folder is atomic on POSIX file systems (and replaces
//! the target on Windows), so a reader sees either the previous file or the
//! complete new one, never a truncated one. On any error, and on a panic in
//! the writer, the temporary file is removed and the previous file is left
//! untouched.
//!
//! A target that exists and is not a regular file (a device such as
//! `/dev/null` or `/dev/full`, a FIFO, a socket, or a link to one) is
//! written through instead: a rename would replace the device node with a
//! regular file (`to_csv("/dev/full")` once replaced the machine's
//! `/dev/full` and reported success). A folder is refused (`target`).

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::OutputError;

/// Size of the write buffer around the temporary file, bytes.
const BUFFER_BYTES: usize = 256 * 1024;

/// Writes the file at `path` atomically.
///
/// `write` receives a buffered writer on a fresh temporary file
/// `.<name>.tmp-<pid>-<n>` in the same folder as `path` (the writer is also
/// [`Seek`](std::io::Seek), as the MCAP writer needs). When `write` returns
/// `Ok`, the buffer is flushed and the file renamed onto `path`, replacing
/// any previous file (it is not fsynced: see the note in the body). When
/// `write` (or the flush or rename) fails or panics, the temporary file is removed and `path` is not
/// touched.
///
/// # Errors
///
/// The error of `write`, or [`OutputError::Io`] naming `path` when the
/// temporary file cannot be created, flushed or renamed.
pub fn write_atomically<T>(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<T, OutputError>,
) -> Result<T, OutputError> {
    if target(path).map_err(|e| OutputError::io(path, e))? == Target::WriteThrough {
        return write_through(path, write);
    }
    let tmp = temp_path(path).map_err(|e| OutputError::io(path, e))?;
    // Created and listed under the lock a signal handler takes, so that
    // the handler never misses it (see `staging::Staging::create`).
    let mut live = super::temporaries::hold();
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(|e| OutputError::io(path, e))?;
    live.push(tmp.clone());
    drop(live);
    // From here on, the guard removes the temporary file unless it was renamed.
    let guard = TempGuard(Some(tmp));
    let mut writer = BufWriter::with_capacity(BUFFER_BYTES, file);
    let value = write(&mut writer)?;
    let file = writer
        .into_inner()
        .map_err(|e| OutputError::io(path, e.into_error()))?;
    // NOTE: no fsync. The rename is what makes the write atomic for a
    // process that is interrupted or fails; an fsync would only add
    // durability across a power loss, at about 4 ms per file here.
    drop(file);
    guard.persist(path).map_err(|e| OutputError::io(path, e))?;
    Ok(value)
}

/// What stands at an output path, for a writer about to rename onto it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Target {
    /// Nothing, or a regular file (or a link to one): a rename replaces it.
    Replace,
    /// A device, FIFO or socket (or a link to one): written to in place,
    /// never replaced.
    WriteThrough,
}

/// What stands at `path` (links followed).
///
/// # Errors
///
/// `IsADirectory` when it is a folder (or a link to one): a file cannot
/// be written there, and a rename would fail half-way through a set.
pub(crate) fn target(path: &Path) -> io::Result<Target> {
    match fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            "it is a folder; name a file instead",
        )),
        Ok(m) if !m.is_file() => Ok(Target::WriteThrough),
        // Absent, a regular file, a dangling link, or unreadable metadata
        // (the rename then says what is wrong).
        _ => Ok(Target::Replace),
    }
}

/// Writes to the existing non-regular file at `path` in place (opening a
/// FIFO waits for its reader, as a shell redirection does). Its write and
/// flush errors (ENOSPC on `/dev/full`) are the caller's.
fn write_through<T>(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<T, OutputError>,
) -> Result<T, OutputError> {
    let file = OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|e| OutputError::io(path, e))?;
    let mut writer = BufWriter::with_capacity(BUFFER_BYTES, file);
    let value = write(&mut writer)?;
    writer
        .into_inner()
        .map_err(|e| OutputError::io(path, e.into_error()))?;
    Ok(value)
}

/// Copies the finished file `from` into the non-regular file `to` (see
/// [`Target::WriteThrough`]).
pub(crate) fn copy_through(from: &Path, to: &Path) -> io::Result<()> {
    let mut source = File::open(from)?;
    let mut sink = OpenOptions::new().write(true).open(to)?;
    io::copy(&mut source, &mut sink)?;
    sink.flush()
}

/// Writes the file at `path` atomically from a closure over a plain
/// [`Write`]; see [`write_atomically`].
///
/// # Errors
///
/// [`OutputError::Io`] naming `path` when `write` or the file operations
/// fail.
pub fn write_atomically_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), OutputError> {
    write_atomically(path, |w| write(w).map_err(|e| OutputError::io(path, e)))
}

/// `.<name>.tmp-<pid>-<n>` beside `path`; `n` counts the calls of this
/// process, so that threads writing the same file do not share a name.
fn temp_path(path: &Path) -> io::Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            "the output path has no file name",
        )
    })?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{n}", std::process::id()));
    Ok(path.with_file_name(tmp_name))
}

/// Removes the temporary file when dropped, unless it was persisted.
struct TempGuard(Option<PathBuf>);

impl TempGuard {
    fn persist(mut self, path: &Path) -> io::Result<()> {
        let tmp = self
            .0
            .take()
            .expect("the guard holds its path until persisted");
        let mut live = super::temporaries::hold();
        match fs::rename(&tmp, path) {
            Ok(()) => {
                super::temporaries::forget_in(&mut live, &tmp);
                Ok(())
            }
            Err(e) => {
                drop(live);
                self.0 = Some(tmp);
                Err(e)
            }
        }
    }
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        if let Some(tmp) = self.0.take() {
            // NOTE: best effort; the original error is what the caller needs.
            let _ = fs::remove_file(&tmp);
            super::temporaries::forget(&tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    //! A failed or panicking writer leaves the previous file and no temporary
    //! file; a successful one replaces the file.

    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn successful_write_replaces_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.csv");
        fs::write(&path, "old").unwrap();
        write_atomically_with(&path, |w| w.write_all(b"new")).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(entries(dir.path()), ["run.csv"]);
    }

    #[test]
    fn failing_writer_leaves_previous_file_and_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.csv");
        fs::write(&path, "previous result").unwrap();
        let err = write_atomically_with(&path, |w| {
            w.write_all(&[b'x'; 3 * BUFFER_BYTES])?; // reaches the temporary file
            Err(io::Error::other("simulated failure"))
        })
        .unwrap_err();
        assert_eq!(err.path(), path);
        assert!(err.to_string().contains("run.csv"), "{err}");
        assert_eq!(fs::read_to_string(&path).unwrap(), "previous result");
        assert_eq!(entries(dir.path()), ["run.csv"]);
    }

    #[test]
    fn failing_writer_creates_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.mcap");
        write_atomically_with(&path, |_| Err(io::Error::other("simulated failure"))).unwrap_err();
        assert!(entries(dir.path()).is_empty());
    }

    #[test]
    fn panicking_writer_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        fs::write(&path, "{}").unwrap();
        let result = std::panic::catch_unwind(|| {
            let _ = write_atomically_with(&path, |w| {
                w.write_all(b"partial")?;
                panic!("simulated panic");
            });
        });
        assert!(result.is_err());
        assert_eq!(fs::read_to_string(&path).unwrap(), "{}");
        assert_eq!(entries(dir.path()), ["summary.json"]);
    }

    #[test]
    fn a_fifo_is_written_through_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("run.csv");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || fs::read(fifo).unwrap())
        };
        write_atomically_with(&fifo, |w| w.write_all(b"through the fifo")).unwrap();
        // Checked before the join: a replaced FIFO would leave the reader
        // waiting for ever.
        assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
        assert_eq!(reader.join().unwrap(), b"through the fifo");
        assert_eq!(entries(dir.path()), ["run.csv"]);
    }

    /// A link in a temporary folder to `device`, written through.
    fn write_through_a_link_to(device: &str) -> (tempfile::TempDir, Result<(), OutputError>) {
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("summary.json");
        std::os::unix::fs::symlink(device, &link).unwrap();
        let result = write_atomically_with(&link, |w| w.write_all(b"{}"));
        // Without the fix the rename replaced the link (here, in the
        // temporary folder: the device itself is never at risk).
        assert!(
            fs::symlink_metadata(&link).unwrap().is_symlink(),
            "{device}"
        );
        assert_eq!(entries(dir.path()), ["summary.json"]);
        (dir, result)
    }

    #[test]
    fn a_link_to_a_device_is_written_through_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let (_dir, result) = write_through_a_link_to("/dev/null");
        result.unwrap();
        let (_dir, result) = write_through_a_link_to("/dev/full");
        let err = result.unwrap_err();
        let OutputError::Io { source, .. } = &err else {
            panic!("{err}")
        };
        assert_eq!(source.raw_os_error(), Some(28), "ENOSPC: {err}");
        assert!(err.to_string().contains("No space left on device"), "{err}");
        // The fix is in (the link above was written through, not
        // replaced), so the device itself can be named.
        let err = write_atomically_with(Path::new("/dev/full"), |w| w.write_all(b"x")).unwrap_err();
        assert!(err.to_string().contains("No space left on device"), "{err}");
        let full = fs::symlink_metadata("/dev/full").unwrap();
        assert!(full.file_type().is_char_device());
    }

    #[test]
    fn a_folder_as_the_target_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("run.csv");
        fs::create_dir(&folder).unwrap();
        let err = write_atomically_with(&folder, |w| w.write_all(b"x")).unwrap_err();
        assert!(err.to_string().contains("it is a folder"), "{err}");
        assert!(folder.is_dir());
        assert_eq!(entries(dir.path()), ["run.csv"]);
    }

    #[test]
    fn missing_folder_is_an_error_naming_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no-such-folder").join("run.csv");
        let err = write_atomically_with(&path, |w| w.write_all(b"x")).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }));
        assert_eq!(err.path(), path);
    }
}
