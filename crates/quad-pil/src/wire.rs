//! The messages of the link, serialized with postcard (see [`crate::frame`]).
//!
//! A session: the board sends [`Up::Hello`] at boot; the host sends
//! [`Down::Configure`] and one [`Down::Segment`] per mission segment, each
//! answered by [`Up::Ack`], then [`Down::Start`] (answered by
//! [`Up::Started`] once the tick timer runs); then one [`Down::Sensor`] per
//! inner tick, each answered by [`Up::Reply`] for the same tick (lockstep);
//! [`Down::Finish`] ends it ([`Up::Finished`]). Anything out of order, or a
//! frame that fails its checks, is answered by [`Up::Fault`] and ends the
//! session.

use heapless::Vec;
use quad_control::{Command, Measurement, Status};
use quad_guidance::Segment;
use serde::{Deserialize, Serialize};

/// Version of the protocol; [`Down::Configure`] and [`Up::Hello`] carry it
/// and a board refuses another. Version 3 added the baseline controllers
/// to [`ControllerSetup`]; version 4 the image's build id to [`Hello`].
pub const VERSION: u16 = 4;

/// Most mission segments a board holds.
pub const MISSION_CAPACITY: usize = 32;

/// Most telemetry values a reply carries (the controller's first ones; the
/// PID's 12 are the most).
pub const TELEMETRY_MAX: usize = 12;

/// Host to board.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Down {
    /// The controller, the rates and the number of segments to follow.
    Configure(Configure),
    /// Mission segment `index` (0, 1, ... in order).
    Segment {
        /// Position in the mission, from 0.
        index: u16,
        /// The segment, f32.
        segment: Segment<f32>,
    },
    /// Start the tick timer; sensor frames follow.
    Start,
    /// The sensor sample of one inner tick.
    Sensor(Sensor),
    /// End of the run after `ticks` ticks.
    Finish {
        /// Ticks flown.
        ticks: u32,
    },
}

/// The flight software's configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Configure {
    /// [`VERSION`] of the host.
    pub version: u16,
    /// The controller and its configuration.
    pub controller: ControllerSetup,
    /// Segments that follow (at most [`MISSION_CAPACITY`]).
    pub segments: u16,
    /// Inner ticks per outer update (≥ 1).
    pub outer_every: u32,
    /// Inner-loop period, s.
    pub inner_dt: f32,
    /// Outer-loop period, s.
    pub outer_dt: f32,
}

/// Which controller the board flies, with its configuration (a scenario's
/// `controller.kind`), every value in f32: quad-controllers' one list, so
/// every built-in controller crosses the link (its variant index is its tag).
pub type ControllerSetup = quad_controllers::Config<f32>;

/// One inner tick's sample, the state estimate the controller flies on.
///
/// NOTE: only what the board needs crosses the link (each byte costs a
/// round in QEMU's USART model, see docs/embedded.md): the time only on
/// the ticks with the outer loop, where the guidance reads it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensor {
    /// Inner tick, from 0 (the frame's sequence number).
    pub tick: u32,
    /// On the ticks where the host runs the outer loop, the simulation
    /// time of the tick, s (the guidance's clock); `None` on the others.
    /// The board checks it against its own schedule.
    pub outer_time: Option<f32>,
    /// The measured (estimated) state.
    pub measurement: Measurement<f32>,
}

impl Sensor {
    /// Whether the outer loop runs on this tick.
    pub fn is_outer(&self) -> bool {
        self.outer_time.is_some()
    }
}

/// Board to host.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Up {
    /// Sent once at boot.
    Hello(Hello),
    /// [`Down::Configure`] (`index` = `u16::MAX`) or segment `index` taken.
    Ack {
        /// What was taken.
        index: u16,
    },
    /// The tick timer runs.
    Started,
    /// The answer to the sensor frame of `tick`.
    Reply(Reply),
    /// [`Down::Finish`] taken.
    Finished {
        /// Ticks the board flew.
        ticks: u32,
    },
    /// The session is over: the board refused a frame.
    Fault(Fault),
}

/// What the board is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hello {
    /// The board's [`VERSION`].
    pub version: u16,
    /// The core clock the board's code configured, Hz (what the HAL
    /// believes; an emulator may run another).
    pub core_hz: u32,
    /// Instructions of the calibration loop run at boot (0: none).
    pub calibration_instructions: u32,
    /// Counts of the update counter over that loop: instructions per count
    /// is their ratio (exact under QEMU's `-icount`; on silicon the counter
    /// counts cycles, and the ratio is the loop's instructions per cycle).
    pub calibration_counts: u32,
    /// The build id of the image the board runs, read from its flash: the
    /// linker's SHA-1 of the image file (`--build-id=sha1`), which the host
    /// computes from the file it launches and compares. `None`: the image
    /// carries none.
    pub build_id: Option<[u8; 20]>,
}

/// One tick's command: [`Command`]'s fields, its status as bits (a
/// varint of 1 or 2 bytes instead of ten `bool`s), the telemetry the
/// controller has (not [`TELEMETRY_MAX`] values padded with zeros).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reply {
    /// The tick of the sensor frame answered.
    pub tick: u32,
    /// Rotor speed commands ω1..ω4, rad/s ([`Command::rotor_speed`]).
    pub rotor_speed: [f32; 4],
    /// `[U1 N, τφ N·m, τθ N·m, τψ N·m]` ([`Command::u`]).
    pub u: [f32; 4],
    /// `[φ_d, θ_d, ψ_d]`, rad ([`Command::attitude_reference`]).
    pub attitude_reference: [f32; 3],
    /// [`Status::bits`] of the command's status.
    pub status: u16,
    /// The controller's telemetry values, at most [`TELEMETRY_MAX`].
    pub telemetry: Vec<f32, TELEMETRY_MAX>,
    /// The board's guidance phase (`quad_guidance::Phase as u8`).
    pub phase: u8,
    /// Time the tick took, in counts of the board's counter.
    pub timing: TickTiming,
}

impl Reply {
    /// The command this reply carries.
    pub fn command(&self) -> Command<f32> {
        Command {
            rotor_speed: self.rotor_speed,
            u: self.u,
            attitude_reference: self.attitude_reference,
            status: Status::from_bits(u32::from(self.status)),
        }
    }
}

/// Time of one tick's work, in counts of the board's update counter
/// (see [`Hello::calibration_counts`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TickTiming {
    /// Guidance and the outer update (0 on ticks without them).
    pub outer: u32,
    /// The inner update (attitude, allocation).
    pub inner: u32,
    /// The whole tick from the sensor frame received to the reply ready to
    /// send: frame check and decoding, guidance, both updates, telemetry.
    pub total: u32,
}

/// Why the board ended a session.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Fault {
    /// A frame failed its checks (it was not used).
    Frame(FrameFault),
    /// The host speaks another protocol version.
    Version {
        /// The board's.
        board: u16,
        /// The host's.
        host: u16,
    },
    /// A message came out of order (e.g. a sensor frame before `Start`).
    Unexpected,
    /// A sensor frame carried another tick than the one expected: one was
    /// lost, repeated or late.
    Tick {
        /// The tick the board expected.
        expected: u32,
        /// The tick the frame carried.
        got: u32,
    },
    /// The host's outer-loop schedule disagrees with the board's.
    Schedule {
        /// The tick.
        tick: u32,
    },
    /// Segment `index` came out of order or beyond the mission's capacity.
    Segment {
        /// Its index.
        index: u16,
    },
    /// Segment `index` was refused by the mission's validation.
    Mission {
        /// Its index.
        index: u16,
    },
    /// The controller refused its configuration.
    Controller,
    /// The rates are not usable (`outer_every` 0, a period not positive).
    Timing,
}

/// How a frame failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrameFault {
    /// Longer than the receive buffer.
    TooLong,
    /// Not valid COBS.
    Cobs,
    /// Shorter than its checksum.
    Short,
    /// The CRC-32 does not match.
    Crc,
    /// The payload is not a message.
    Decode,
    /// The UART reported an overrun, noise, framing or parity error.
    Uart,
}
