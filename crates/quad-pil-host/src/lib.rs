//! Processor-in-the-loop (PIL): a scenario's plant, sensors and estimator
//! stepped here, its guidance and controller flown by a board (the
//! STM32F405 image of `firmware/pil` under QEMU's `netduinoplus2`) over a
//! serial link, in lockstep: one sensor frame per inner tick, the board's
//! command back before the plant steps on.
//!
//! [`PilController`] is a `FlightController<f64>` whose updates go over a
//! [`Link`], so [`Simulation`](quad_sim::Simulation), the evaluation and the
//! outputs are those of every run ([`quad_sim::flight::fly_with`]). The board
//! runs quad-pil's [`Onboard`](quad_pil::Onboard) (quad-guidance and the
//! controller in `f32`, configured from the scenario over the link):
//! the set-point the host's guidance passes to
//! [`update_outer`](quad_control::FlightController::update_outer) is not
//! sent; the host's guidance only names the phase and the reference in the
//! logs and decides when the run ends. [`Target::Host`] runs the same
//! `Onboard` in this process: the reference a board's run is compared with
//! (the same code, so the same bits where the math library agrees).
//!
//! A frame that fails its checks, a reply for another tick, a timeout, a
//! board fault or an emulator that exits end the run with a [`PilError`];
//! nothing from a bad frame is flown. The per-step loop does I/O here (one
//! exchange per inner tick), unlike every other run.

mod convert;
mod image;
mod link;
mod qemu;
mod report;

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use quad_control::{Channel, Command, FlightController, Measurement, ModelParams, Setpoint};
use quad_pil::wire::{Down, Fault, Reply, Sensor, TELEMETRY_MAX, Up};

use quad_scenario::Plan;
use quad_sim::controller::DynController;
use quad_sim::flight::{self, Flight};
use quad_sim::simulation::SetupError;

pub use image::{BuildId, ImageIds, image_ids};
pub use link::{Link, LocalLink};
pub use qemu::{QemuLink, stop_emulators};
pub use report::{Board, CLOCK_HZ, PilReport, TickStats, TimingReport, UpdateStats};

/// Where the flight software runs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// The board image under QEMU.
    Qemu(QemuOptions),
    /// quad-pil's flight software in this process, f32 (the reference).
    Host,
}

/// How to start the emulated board.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct QemuOptions {
    /// The `qemu-system-arm` executable (a name on `PATH` or a path).
    pub qemu: PathBuf,
    /// The board image (ELF), `firmware/pil`'s `pil-board`.
    pub image: PathBuf,
    /// Longest wait for one frame from the board (wall-clock time).
    pub timeout: Duration,
}

/// Where `cargo build --release` in `firmware/pil` puts the image, from
/// the repository's root.
pub const DEFAULT_IMAGE: &str = "firmware/pil/target/thumbv7em-none-eabihf/release/pil-board";

/// The environment variable that names the board image for `--pil`.
pub const IMAGE_VARIABLE: &str = "QUADSIM_PIL_IMAGE";

/// The board image `--pil` flies when none is given: the one
/// [`IMAGE_VARIABLE`] names; else the checkout's that built this binary
/// ([`DEFAULT_IMAGE`] under it), so that an installed `quad` finds it from
/// any folder; else [`DEFAULT_IMAGE`] under the current folder.
pub fn default_image() -> PathBuf {
    if let Some(path) = std::env::var_os(IMAGE_VARIABLE).filter(|p| !p.is_empty()) {
        return PathBuf::from(path);
    }
    // NOTE: this crate's folder at build time, crates/quad-pil-host in the
    // checkout: the checkout is two folders up.
    let built = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let image = built.join(DEFAULT_IMAGE);
    if image.is_file() {
        return image;
    }
    PathBuf::from(DEFAULT_IMAGE)
}

/// A processor-in-the-loop run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PilError {
    /// The scenario does not fit the board (mission too long, a controller
    /// configuration that its f32 build refuses, ...).
    #[error("the scenario does not fit the board: {0}")]
    Config(String),
    /// QEMU could not be started.
    #[error("cannot start `{}`: {source}\nhelp: install QEMU (`apt-get install qemu-system-arm`) or pass --qemu PATH", qemu.display())]
    QemuMissing {
        /// The executable.
        qemu: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The board image is not there.
    #[error("no board image at `{}`\nhelp: build it in the checkout with `cd firmware/pil && cargo build --release` (a cross build for thumbv7em-none-eabihf, after `rustup target add thumbv7em-none-eabihf`: about 1 to 3 minutes on 2 cores), or name one with --pil-image PATH or {IMAGE_VARIABLE}=PATH", .0.display())]
    ImageMissing(PathBuf),
    /// The board runs another image than the file the host launched: the
    /// file was changed after linking (bytes flipped, patched, stripped),
    /// or carries no build id.
    #[error("{}", image_mismatch(image, *board, *expected, *carried))]
    ImageMismatch {
        /// The file given to QEMU.
        image: PathBuf,
        /// The build id the board reported (`None`: it has none).
        board: Option<BuildId>,
        /// The id the host expects: the hash of the file's content.
        expected: BuildId,
        /// The id the file carries in its build-id note.
        carried: Option<BuildId>,
    },
    /// Setting up the link (socket, files) failed.
    #[error("cannot set up the link to the board: {0}")]
    Io(#[from] std::io::Error),
    /// QEMU exited.
    #[error("QEMU exited ({status}) {when}{}", output_note(.output))]
    Exited {
        /// Its exit status.
        status: String,
        /// What was under way.
        when: String,
        /// What it printed (the board's panic message goes there).
        output: String,
    },
    /// No frame within the timeout.
    #[error(
        "no frame from the board within {timeout:?} {when}: the frame was lost or the board hangs"
    )]
    Timeout {
        /// The timeout.
        timeout: Duration,
        /// What was awaited.
        when: String,
    },
    /// A frame from the board failed its checks.
    #[error("bad frame from the board {when}: {fault:?} (not used)")]
    BadFrame {
        /// How it failed.
        fault: quad_pil::wire::FrameFault,
        /// What was awaited.
        when: String,
    },
    /// The board answered with something else than expected (a reply for
    /// another tick: late or out of order).
    #[error("unexpected answer from the board {when}: {got}")]
    Unexpected {
        /// What was awaited.
        when: String,
        /// What came.
        got: String,
    },
    /// The board refused a frame of the host's and ended the session.
    #[error("the board reported a fault {when}: {fault:?}")]
    Board {
        /// The board's fault.
        fault: Fault,
        /// What was under way.
        when: String,
    },
    /// The simulation could not be built.
    #[error(transparent)]
    Setup(#[from] SetupError),
}

fn image_mismatch(
    image: &std::path::Path,
    board: Option<BuildId>,
    expected: BuildId,
    carried: Option<BuildId>,
) -> String {
    let image = image.display();
    let what = match (carried, board) {
        (Some(carried), _) if carried != expected => format!(
            "the board image `{image}` carries build id {carried}, but its content hashes to {expected}: it was changed after linking (corrupted, patched or stripped)"
        ),
        (None, _) => format!(
            "the board image `{image}` carries no build id (its content hashes to {expected}): it was not linked by firmware/pil's build (`--build-id=sha1`)"
        ),
        (Some(_), Some(board)) => format!(
            "the board runs image {board}, but the host expects image {expected}, the build id of `{image}`"
        ),
        (Some(_), None) => format!(
            "the board reports no build id, but the host expects image {expected}, the build id of `{image}`"
        ),
    };
    format!(
        "{what}\nhelp: rebuild the image with `cd firmware/pil && cargo build --release`, or pass --pil-image PATH of an image as the linker wrote it"
    )
}

fn output_note(output: &str) -> String {
    let output = output.trim();
    if output.is_empty() {
        String::new()
    } else {
        format!("; it printed:\n{output}")
    }
}

/// What a run shares with its controller: the first error, the stop flag,
/// the replies' timing.
#[derive(Debug, Default)]
struct Shared {
    stop: AtomicBool,
    error: Mutex<Option<PilError>>,
    stats: Mutex<TickStats>,
}

/// A `FlightController<f64>` whose updates are flown by a board over a
/// [`Link`]: the outer update marks the tick, the inner update sends the
/// tick's sensor frame and returns the board's command.
pub struct PilController {
    link: Box<dyn Link>,
    model: ModelParams<f64>,
    channels: &'static [Channel],
    telemetry: [f64; TELEMETRY_MAX],
    telemetry_len: usize,
    tick: u32,
    outer: bool,
    inner_every: u64,
    plant_dt: f64,
    failed: bool,
    shared: Arc<Shared>,
}

impl PilController {
    fn command(&mut self, meas: &Measurement<f64>) -> Result<Command<f64>, PilError> {
        let tick = self.tick;
        // The time of the tick exactly as the closed loop computes it.
        let time = (u64::from(tick) * self.inner_every) as f64 * self.plant_dt;
        let outer = std::mem::take(&mut self.outer);
        let sensor = Sensor {
            tick,
            outer_time: outer.then_some(time as f32),
            measurement: to_f32(meas),
        };
        let up = self.link.exchange(&Down::Sensor(sensor))?;
        let when = || format!("at tick {tick} (t = {time} s)");
        let reply: Reply = match up {
            Up::Reply(r) if r.tick == tick => r,
            Up::Fault(fault) => {
                return Err(PilError::Board {
                    fault,
                    when: when(),
                });
            }
            other => {
                return Err(PilError::Unexpected {
                    when: when(),
                    got: format!("{other:?}"),
                });
            }
        };
        self.tick += 1;
        let n = reply.telemetry.len().min(TELEMETRY_MAX);
        for (to, from) in self.telemetry.iter_mut().zip(&reply.telemetry[..n]) {
            *to = f64::from(*from);
        }
        self.telemetry_len = n.min(self.channels.len());
        if let Ok(mut stats) = self.shared.stats.lock() {
            stats.push(outer, &reply.timing);
        }
        let c = reply.command();
        Ok(Command {
            rotor_speed: c.rotor_speed.map(f64::from),
            u: c.u.map(f64::from),
            attitude_reference: c.attitude_reference.map(f64::from),
            status: c.status,
        })
    }

    /// The command flown after a failure, until the run stops: the minimum
    /// rotor speed. The run's files are not written.
    fn stopped(&self) -> Command<f64> {
        Command {
            rotor_speed: [self.model.rotor_speed_min; 4],
            ..Command::default()
        }
    }
}

impl FlightController<f64> for PilController {
    fn update_outer(&mut self, _meas: &Measurement<f64>, _setpoint: &Setpoint<f64>, _dt: f64) {
        // NOTE: the board runs its own guidance; the host's set-point is
        // not sent. The board checks that its schedule has this tick.
        self.outer = true;
    }

    fn update_inner(&mut self, meas: &Measurement<f64>, _dt: f64) -> Command<f64> {
        if self.failed {
            return self.stopped();
        }
        match self.command(meas) {
            Ok(command) => command,
            Err(e) => {
                self.failed = true;
                if let Ok(mut slot) = self.shared.error.lock() {
                    slot.get_or_insert(e);
                }
                self.shared.stop.store(true, Ordering::Relaxed);
                self.stopped()
            }
        }
    }

    fn reset(&mut self) {}

    fn model(&self) -> &ModelParams<f64> {
        &self.model
    }

    fn telemetry_channels(&self) -> &'static [Channel] {
        self.channels
    }

    fn telemetry(&self) -> &[f64] {
        &self.telemetry[..self.telemetry_len]
    }
}

fn to_f32(m: &Measurement<f64>) -> Measurement<f32> {
    let f = |v: [f64; 3]| v.map(|x| x as f32);
    Measurement {
        position: f(m.position),
        velocity: f(m.velocity),
        attitude: f(m.attitude),
        body_rate: f(m.body_rate),
    }
}

/// Flies `plan` with its guidance and controller on `target`, the plant on
/// the host, and returns the flight with its [`PilReport`] (also under
/// `pil` in the flight, for summary.json).
///
/// # Errors
///
/// [`PilError`]: the scenario does not fit the board, QEMU or the image is
/// missing, or the link failed during the run (then nothing is returned:
/// a run with a bad frame is not a result).
pub fn fly(
    plan: &Plan,
    target: &Target,
    progress: impl FnMut(f64),
) -> Result<(Flight, PilReport), PilError> {
    let setup = &plan.setup;
    let messages = convert::session(&setup.controller, &setup.mission, &setup.timing)?;
    let (link, board): (Box<dyn Link>, _) = match target {
        Target::Host => (Box::new(LocalLink::new()), report::host_board()),
        Target::Qemu(options) => {
            let link = QemuLink::start(options)?;
            let board = report::qemu_board(options, link.hello());
            (Box::new(link), board)
        }
    };
    fly_on(plan, &messages, link, board, progress)
}

/// Configures the board behind `link` with `messages` and flies `plan`.
fn fly_on(
    plan: &Plan,
    messages: &[Down],
    mut link: Box<dyn Link>,
    board: report::Board,
    progress: impl FnMut(f64),
) -> Result<(Flight, PilReport), PilError> {
    let setup = &plan.setup;
    for message in messages {
        let up = link.exchange(message)?;
        let ok = match (&up, message) {
            (Up::Ack { index }, Down::Configure(_)) => *index == u16::MAX,
            (Up::Ack { index }, Down::Segment { index: i, .. }) => index == i,
            (Up::Started, Down::Start) => true,
            _ => false,
        };
        if !ok {
            let when = format!("configuring the board ({})", describe(message));
            return Err(match up {
                Up::Fault(fault) => PilError::Board { fault, when },
                other => PilError::Unexpected {
                    when,
                    got: format!("{other:?}"),
                },
            });
        }
    }
    let shared = Arc::new(Shared::default());
    if let Ok(mut stats) = shared.stats.lock() {
        stats.reserve(setup.timing.steps() / u64::from(setup.timing.inner_every) + 1);
    }
    let controller = PilController {
        link,
        // What the host flies after a failure: its minimum rotor speed.
        model: *setup.controller.model(),
        channels: setup.controller.telemetry_channels(),
        telemetry: [0.0; TELEMETRY_MAX],
        telemetry_len: 0,
        tick: 0,
        outer: false,
        inner_every: u64::from(setup.timing.inner_every),
        plant_dt: setup.timing.plant_dt,
        failed: false,
        shared: Arc::clone(&shared),
    };
    let boxed: DynController = Box::new(controller);
    let flown = flight::fly_with(setup, &plan.evaluation(), boxed, progress, &shared.stop)?;
    if let Some(e) = shared.error.lock().ok().and_then(|mut e| e.take()) {
        return Err(e);
    }
    let mut flight = flown.ok_or_else(|| PilError::Unexpected {
        when: "during the run".into(),
        got: "a stop without an error".into(),
    })?;
    let stats = shared.stats.lock().map(|s| s.clone()).unwrap_or_default();
    let report = report::report(board, &setup.timing, &stats);
    flight.pil = Some(report.clone());
    Ok((flight, report))
}

fn describe(message: &Down) -> String {
    match message {
        Down::Configure(_) => "configuration".into(),
        Down::Segment { index, .. } => format!("mission segment {index}"),
        Down::Start => "start".into(),
        Down::Sensor(s) => format!("tick {}", s.tick),
        Down::Finish { ticks } => format!("finish after {ticks} ticks"),
    }
}

// NOTE: `Box<dyn Link>` is `Send + Sync` (every link is), as
// `DynController` requires.
const _: () = {
    const fn check<T: Send + Sync>() {}
    check::<PilController>();
};

#[cfg(test)]
mod tests;
