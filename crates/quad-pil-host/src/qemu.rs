//! The board image under QEMU's `netduinoplus2` (STM32F405), its USART1
//! on a Unix socket this process listens on, through QEMU's multiplexer
//! chardev (`mux=on`).
//!
//! NOTE: why the multiplexer (docs/embedded.md, "Speed"): QEMU's STM32
//! USART model takes one received byte at a time (`can_receive` is 1 while
//! DR is empty), so a plain socket chardev moves one byte per round of
//! QEMU's main loop, each round waiting for the guest to read DR (about
//! 40 ms per tick on this shared host). The multiplexer reads the socket
//! into a 32-byte buffer of its own and hands the next byte to the USART
//! as the guest reads DR (`chr_accept_input`), in the same instruction:
//! the board's receive interrupt drains a frame in a few passes (about 4
//! ms per tick). Its escape character is set to 0 (`-echr 0`), the only
//! byte value COBS frames use just once, as their delimiter; the host
//! doubles it ([`escape_zeros`]), which the multiplexer passes on as one 0.

use std::fs::{self, File};
use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use quad_pil::frame::{self, Deframer, MAX_FRAME, MAX_PAYLOAD};
use quad_pil::wire::{Down, Hello, Up, VERSION};

use super::image::{BuildId, ImageIds, image_ids};
use super::link::Link;
use super::{PilError, QemuOptions, describe};

/// QEMU's arguments but the socket and the image: the STM32F405 board,
/// no display or monitor, semihosting for the board's panic message, and
/// `-icount shift=0` (one instruction, 1 ns of virtual time: SysTick at the
/// model's 168 MHz counts 168 per 1000 instructions, the same every run);
/// `sleep=off` skips idle time at once; the multiplexer's escape
/// character 0 (see the module's note).
pub const QEMU_ARGS: [&str; 12] = [
    "-machine",
    "netduinoplus2",
    "-nographic",
    "-monitor",
    "none",
    "-semihosting-config",
    "enable=on,target=native",
    "-icount",
    "shift=0,sleep=off",
    "-no-reboot",
    "-echr",
    "0",
];

/// Makes the emulator `command` starts end with this process, however this
/// one ends: a `kill -9` of `quad run --pil` left QEMU running, at a third
/// of a core, with parent 1 (issue 28, item 7). The child asks the kernel
/// for SIGKILL when its parent dies (`PR_SET_PDEATHSIG`, kept across
/// `exec`), and does not start at all if the parent died before it asked.
///
/// NOTE: the signal comes when the *thread* that spawned the child ends,
/// not only the process: `QemuLink::start` must be called from a thread
/// that outlives the link (`quad run` calls it from its main thread).
fn end_with_this_process(command: &mut Command) {
    use std::os::unix::process::CommandExt;
    let parent = rustix::process::getpid();
    // SAFETY: the closure runs in the forked child before `exec`, where
    // only async-signal-safe calls are allowed: it makes two raw system
    // calls (prctl, getppid) through rustix, which allocate nothing, take
    // no lock and touch no memory of the parent.
    #[allow(unsafe_code)]
    unsafe {
        command.pre_exec(move || {
            use rustix::process::{Signal, getppid, set_parent_process_death_signal};
            set_parent_process_death_signal(Some(Signal::KILL))?;
            if getppid() != Some(parent) {
                return Err(std::io::Error::other("quad exited before QEMU started"));
            }
            Ok(())
        });
    }
}

/// The id of the link's chardev.
const CHARDEV: &str = "usart1";

/// Writes `frame` to `out` with every `0` doubled: the multiplexer's
/// escape character is 0, and an escape followed by itself is one 0.
/// Returns `out`'s bytes used.
fn escape_zeros(frame: &[u8], out: &mut [u8]) -> usize {
    let mut n = 0;
    for &byte in frame {
        let copies = if byte == 0 { 2 } else { 1 };
        for _ in 0..copies {
            if let Some(slot) = out.get_mut(n) {
                *slot = byte;
                n += 1;
            }
        }
    }
    n
}

/// A running emulator with the board image, and the link to it. Dropping
/// it ends QEMU and removes its files.
pub struct QemuLink {
    child: Arc<Mutex<Child>>,
    stream: UnixStream,
    deframer: Box<Deframer<MAX_FRAME>>,
    buffer: Vec<u8>,
    start: usize,
    end: usize,
    scratch: Vec<u8>,
    frame: Vec<u8>,
    wire: Vec<u8>,
    timeout: Duration,
    dir: PathBuf,
    hello: Hello,
}

impl std::fmt::Debug for QemuLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QemuLink")
            .field("pid", &self.child().id())
            .field("dir", &self.dir)
            .finish_non_exhaustive()
    }
}

static SESSIONS: AtomicU64 = AtomicU64::new(0);

impl QemuLink {
    /// Starts QEMU with the image and waits for the board's hello.
    ///
    /// # Errors
    ///
    /// [`PilError::ImageMissing`], [`PilError::QemuMissing`],
    /// [`PilError::Exited`], [`PilError::Timeout`], or a bad hello.
    pub fn start(options: &QemuOptions) -> Result<Self, PilError> {
        if !options.image.is_file() {
            return Err(PilError::ImageMissing(options.image.clone()));
        }
        // What the board must report: the hash of the file QEMU loads.
        let ids = image_ids(&options.image)?;
        let dir = std::env::temp_dir().join(format!(
            "quadsim-pil-{}-{}",
            std::process::id(),
            SESSIONS.fetch_add(1, Ordering::Relaxed)
        ));
        fs::create_dir_all(&dir)?;
        let socket = dir.join("usart1.sock");
        let listener = UnixListener::bind(&socket)?;
        listener.set_nonblocking(true)?;
        let log = File::create(dir.join("qemu.log"))?;
        let mut command = Command::new(&options.qemu);
        end_with_this_process(&mut command);
        let child = command
            .args(QEMU_ARGS)
            .arg("-chardev")
            .arg(format!(
                "socket,id={CHARDEV},path={},mux=on",
                socket.display()
            ))
            .arg("-serial")
            .arg(format!("chardev:{CHARDEV}"))
            .arg("-kernel")
            .arg(&options.image)
            .stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log)
            .spawn();
        let mut child = match child {
            Ok(child) => child,
            Err(source) => {
                let _ = fs::remove_dir_all(&dir);
                return Err(if source.kind() == ErrorKind::NotFound {
                    PilError::QemuMissing {
                        qemu: options.qemu.clone(),
                        source,
                    }
                } else {
                    PilError::Io(source)
                });
            }
        };
        // A file that no longer hashes to the id it carries is refused at
        // once, before the board boots it (its changed code may never reach
        // the hello); after the spawn, so that a missing QEMU is named first.
        if let Err(e) = check_image(&options.image, &ids, ids.carried) {
            let _ = child.kill();
            let _ = child.wait();
            let _ = fs::remove_dir_all(&dir);
            return Err(e);
        }
        let deadline = Instant::now() + options.timeout;
        let stream = loop {
            match listener.accept() {
                Ok((stream, _)) => break Ok(stream),
                Err(e) if e.kind() == ErrorKind::WouldBlock => {}
                Err(e) => break Err(PilError::Io(e)),
            }
            if let Ok(Some(status)) = child.try_wait() {
                break Err(exited(&dir, status.to_string(), "before connecting"));
            }
            if Instant::now() > deadline {
                break Err(PilError::Timeout {
                    timeout: options.timeout,
                    when: "waiting for QEMU to connect to the link".into(),
                });
            }
            std::thread::sleep(Duration::from_millis(2));
        };
        let stream = match stream {
            Ok(stream) => stream,
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                let _ = fs::remove_dir_all(&dir);
                return Err(e);
            }
        };
        stream.set_nonblocking(false)?;
        stream.set_read_timeout(Some(options.timeout))?;
        let child = Arc::new(Mutex::new(child));
        running().push((Arc::clone(&child), dir.clone()));
        let mut link = Self {
            child,
            stream,
            deframer: Box::new(Deframer::new()),
            buffer: vec![0; 4096],
            start: 0,
            end: 0,
            scratch: vec![0; MAX_PAYLOAD],
            frame: vec![0; MAX_FRAME],
            wire: vec![0; 2 * MAX_FRAME],
            timeout: options.timeout,
            dir,
            hello: Hello {
                version: 0,
                core_hz: 0,
                calibration_instructions: 0,
                calibration_counts: 0,
                build_id: None,
            },
        };
        let when = "waiting for the board's hello";
        match link.receive(|| when.to_owned())? {
            Up::Hello(hello) if hello.version == VERSION => {
                check_image(&options.image, &ids, hello.build_id.map(BuildId))?;
                link.hello = hello;
            }
            other => {
                return Err(PilError::Unexpected {
                    when: when.into(),
                    got: format!("{other:?} (this host speaks version {VERSION})"),
                });
            }
        }
        Ok(link)
    }

    /// The board's hello.
    pub fn hello(&self) -> Hello {
        self.hello
    }

    /// The next frame from the board, decoded.
    fn receive(&mut self, when: impl Fn() -> String) -> Result<Up, PilError> {
        loop {
            while self.start < self.end {
                let byte = self.buffer[self.start];
                self.start += 1;
                if let Some(len) = self.deframer.push(byte) {
                    let bad = |fault| PilError::BadFrame {
                        fault,
                        when: when(),
                    };
                    let len = len.map_err(bad)?;
                    return frame::decode(self.deframer.frame(len)).map_err(bad);
                }
            }
            match self.stream.read(&mut self.buffer) {
                Ok(0) => return Err(self.gone(&when())),
                Ok(n) => {
                    self.start = 0;
                    self.end = n;
                }
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                    let exited = matches!(self.child().try_wait(), Ok(Some(_)));
                    if exited {
                        return Err(self.gone(&when()));
                    }
                    return Err(PilError::Timeout {
                        timeout: self.timeout,
                        when: when(),
                    });
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(PilError::Io(e)),
            }
        }
    }

    /// The error of a link that closed: QEMU's exit and what it printed.
    fn gone(&mut self, when: &str) -> PilError {
        // QEMU closes the socket as it exits; give it a moment.
        for _ in 0..100 {
            if let Ok(Some(status)) = self.child().try_wait() {
                return exited(&self.dir, status.to_string(), when);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        PilError::Unexpected {
            when: when.to_owned(),
            got: "the link closed".into(),
        }
    }
}

/// Refuses a board that runs (or an image file that carries) another
/// build id than the hash of the image file's content.
pub(super) fn check_image(
    image: &std::path::Path,
    ids: &ImageIds,
    board: Option<BuildId>,
) -> Result<(), PilError> {
    if board == Some(ids.computed) && ids.carried == Some(ids.computed) {
        Ok(())
    } else {
        Err(PilError::ImageMismatch {
            image: image.to_owned(),
            board,
            expected: ids.computed,
            carried: ids.carried,
        })
    }
}

fn exited(dir: &std::path::Path, status: String, when: &str) -> PilError {
    PilError::Exited {
        status,
        when: when.to_owned(),
        output: fs::read_to_string(dir.join("qemu.log")).unwrap_or_default(),
    }
}

impl Link for QemuLink {
    fn exchange(&mut self, down: &Down) -> Result<Up, PilError> {
        let n = frame::encode(down, &mut self.scratch, &mut self.frame).map_err(|fault| {
            PilError::BadFrame {
                fault,
                when: "encoding a frame for the board".into(),
            }
        })?;
        let m = escape_zeros(&self.frame[..n], &mut self.wire);
        self.stream.write_all(&self.wire[..m])?;
        self.receive(|| format!("answering {}", describe(down)))
    }
}

impl Drop for QemuLink {
    fn drop(&mut self) {
        running().retain(|(c, _)| !Arc::ptr_eq(c, &self.child));
        let mut child = self.child();
        let _ = child.kill();
        let _ = child.wait();
        let _ = fs::remove_dir_all(&self.dir);
    }
}

impl QemuLink {
    fn child(&self) -> MutexGuard<'_, Child> {
        self.child.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The emulators this process is running and their folders.
type Running = Vec<(Arc<Mutex<Child>>, PathBuf)>;

static RUNNING: Mutex<Running> = Mutex::new(Vec::new());

fn running() -> MutexGuard<'static, Running> {
    RUNNING.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Ends every QEMU this process started and removes its folder: for a
/// front end's SIGINT/SIGTERM handler that exits right after (an exit runs
/// no destructors, and a SIGTERM sent to quad alone would leave QEMU
/// running). Returns how many were running.
pub fn stop_emulators() -> usize {
    let mut list = running();
    let n = list.len();
    for (child, dir) in list.drain(..) {
        let mut child = child.lock().unwrap_or_else(PoisonError::into_inner);
        let _ = child.kill();
        let _ = child.wait();
        let _ = fs::remove_dir_all(dir);
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_board_or_a_file_with_another_build_id_is_refused_naming_both() {
        let id = |b| BuildId([b; 20]);
        let image = std::path::Path::new("pil-board");
        let intact = ImageIds {
            carried: Some(id(1)),
            computed: id(1),
        };
        assert!(check_image(image, &intact, Some(id(1))).is_ok());
        // The board runs another image than the file's.
        let e = check_image(image, &intact, Some(id(2)))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&id(2).to_string()) && e.contains(&id(1).to_string()),
            "{e}"
        );
        assert!(e.contains("the board runs image"), "{e}");
        // The file changed after linking: it carries 1, hashes to 3.
        let changed = ImageIds {
            carried: Some(id(1)),
            computed: id(3),
        };
        let e = check_image(image, &changed, Some(id(1)))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&id(1).to_string()) && e.contains(&id(3).to_string()),
            "{e}"
        );
        assert!(e.contains("changed after linking"), "{e}");
        // An image without an id (and a board without one).
        let none = ImageIds {
            carried: None,
            computed: id(4),
        };
        let e = check_image(image, &none, None).unwrap_err().to_string();
        assert!(e.contains("carries no build id"), "{e}");
    }

    #[test]
    fn zeros_are_doubled_and_nothing_else_changes() {
        let mut out = [0xAA; 8];
        assert_eq!(escape_zeros(&[3, 1, 2, 0], &mut out), 5);
        assert_eq!(out[..5], [3, 1, 2, 0, 0]);
        assert_eq!(escape_zeros(&[0, 7, 0], &mut out), 5);
        assert_eq!(out[..5], [0, 0, 7, 0, 0]);
    }
}
