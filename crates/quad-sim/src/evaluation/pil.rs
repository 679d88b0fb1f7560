//! What a processor-in-the-loop run reports beside its usual files: the
//! board, the link and the instructions of its updates, summary.json's
//! `pil` section. The PIL host (quad-pil-host) fills it in; here it is a
//! type, so the evaluation's [`Summary`](super::Summary) holds it typed.

use serde::{Deserialize, Serialize};

/// Which board flew, and how its counter converts to instructions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Board {
    /// `"qemu"` or `"host"`.
    pub target: String,
    /// What ran the flight software.
    pub board: String,
    /// The image, for QEMU.
    pub image: Option<String>,
    /// The link.
    pub link: String,
    /// The core clock the image configured, Hz (0 on the host).
    pub core_hz: u32,
    /// Instructions of the board's boot-time calibration loop.
    pub calibration_instructions: u32,
    /// Counts of its update counter over that loop.
    pub calibration_counts: u32,
}

/// One kind of update over the run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Updates timed.
    pub count: u64,
    /// Mean instructions per update.
    pub instructions_mean: f64,
    /// Most instructions of one update: the worst case of the run.
    pub instructions_max: f64,
    /// The tick of the worst case.
    pub worst_tick: u32,
    /// Mean time at 168 MHz, one instruction per cycle, µs.
    pub time_mean_us: f64,
    /// Worst time at 168 MHz, µs.
    pub time_max_us: f64,
}

/// The instructions of the board's updates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimingReport {
    /// How they were counted.
    pub method: String,
    /// Instructions per count of the board's counter (calibrated at boot).
    pub instructions_per_count: f64,
    /// The clock the times are estimated at, Hz.
    pub clock_hz: f64,
    /// The inner period in instructions at that clock: an inner tick's
    /// work must finish within it.
    pub deadline_instructions: f64,
    /// Guidance and the outer update, on the ticks that have them.
    pub outer: UpdateStats,
    /// The inner update (attitude, allocation), every tick.
    pub inner: UpdateStats,
    /// A whole tick's work, sensor frame received to reply ready (frame
    /// check and decoding, guidance, both updates).
    pub tick: UpdateStats,
    /// Ticks whose work did not fit the inner period at 168 MHz.
    pub missed_deadlines: u64,
}

/// The `pil` section of summary.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PilReport {
    /// Which board, which link.
    #[serde(flatten)]
    pub board: Board,
    /// Inner ticks flown (sensor frames answered).
    pub ticks: u64,
    /// Ticks with guidance and the outer update.
    pub outer_ticks: u64,
    /// Inner period, s.
    pub inner_period_s: f64,
    /// Outer period, s.
    pub outer_period_s: f64,
    /// The updates' instructions (a board with a counter only).
    pub timing: Option<TimingReport>,
}
