//! What a processor-in-the-loop run reports beside its usual files: the
//! board, and the instructions of its updates (summary.json, `pil`).

use serde::Serialize;

use quad_pil::wire::{Hello, TickTiming};

use super::QemuOptions;
use crate::setup::Timing;

/// The clock the times are estimated at, Hz: the STM32F405's 168 MHz.
pub const CLOCK_HZ: f64 = 168e6;

/// Which board flew, and how its counter converts to instructions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Board {
    /// `"qemu"` or `"host"`.
    pub target: &'static str,
    /// What ran the flight software.
    pub board: &'static str,
    /// The image, for QEMU.
    pub image: Option<String>,
    /// The link.
    pub link: &'static str,
    /// The core clock the image configured, Hz (0 on the host).
    pub core_hz: u32,
    /// Instructions of the board's boot-time calibration loop.
    pub calibration_instructions: u32,
    /// Counts of its update counter over that loop.
    pub calibration_counts: u32,
}

impl Board {
    pub(super) fn host() -> Self {
        Self {
            target: "host",
            board: "quad-pil's flight software in the host process (f32, untimed)",
            image: None,
            link: "in process, each message through the frame encoder and decoder",
            core_hz: 0,
            calibration_instructions: 0,
            calibration_counts: 0,
        }
    }

    pub(super) fn qemu(options: &QemuOptions, hello: Hello) -> Self {
        Self {
            target: "qemu",
            board: "STM32F405 (QEMU netduinoplus2, -icount shift=0)",
            image: Some(options.image.display().to_string()),
            link: "USART1 over a Unix socket, postcard + CRC-32 + COBS frames, lockstep",
            core_hz: hello.core_hz,
            calibration_instructions: hello.calibration_instructions,
            calibration_counts: hello.calibration_counts,
        }
    }

    /// Instructions per count of the board's counter, if it has one.
    fn instructions_per_count(&self) -> Option<f64> {
        (self.calibration_counts > 0)
            .then(|| f64::from(self.calibration_instructions) / f64::from(self.calibration_counts))
    }
}

/// The timing of every tick, as the board reported it.
#[derive(Clone, Debug, Default)]
pub struct TickStats {
    ticks: Vec<(bool, TickTiming)>,
}

impl TickStats {
    pub(super) fn reserve(&mut self, ticks: u64) {
        self.ticks.reserve(usize::try_from(ticks).unwrap_or(0));
    }

    pub(super) fn push(&mut self, outer: bool, timing: &TickTiming) {
        self.ticks.push((outer, *timing));
    }

    /// Each tick: the outer update ran, and its timing in counts.
    pub fn ticks(&self) -> &[(bool, TickTiming)] {
        &self.ticks
    }
}

/// One kind of update over the run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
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

impl UpdateStats {
    fn of(values: impl Iterator<Item = (u32, f64)>) -> Self {
        let (mut count, mut sum, mut max, mut worst_tick) = (0u64, 0.0, 0.0, 0);
        for (tick, v) in values {
            count += 1;
            sum += v;
            if v > max {
                max = v;
                worst_tick = tick;
            }
        }
        let mean = if count == 0 { 0.0 } else { sum / count as f64 };
        Self {
            count,
            instructions_mean: mean.round(),
            instructions_max: max.round(),
            worst_tick,
            time_mean_us: mean / CLOCK_HZ * 1e6,
            time_max_us: max / CLOCK_HZ * 1e6,
        }
    }
}

/// The instructions of the board's updates.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimingReport {
    /// How they were counted.
    pub method: &'static str,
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
#[derive(Clone, Debug, PartialEq, Serialize)]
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

impl PilReport {
    pub(super) fn new(board: Board, timing: &Timing, stats: &TickStats) -> Self {
        let ticks = stats.ticks();
        let inner_period_s = timing.inner_dt();
        let timing_report = board.instructions_per_count().map(|per_count| {
            let at = |f: fn(&TickTiming) -> u32| {
                move |(i, (_, t)): (usize, &(bool, TickTiming))| {
                    (i as u32, f64::from(f(t)) * per_count)
                }
            };
            let deadline = inner_period_s * CLOCK_HZ;
            let tick = UpdateStats::of(ticks.iter().enumerate().map(at(|t| t.total)));
            TimingReport {
                method: "SysTick at the core clock read around each update; QEMU's -icount shift=0 makes it count instructions (calibrated against a loop of known length at boot); times assume one instruction per cycle at 168 MHz",
                instructions_per_count: per_count,
                clock_hz: CLOCK_HZ,
                deadline_instructions: deadline,
                outer: UpdateStats::of(
                    ticks
                        .iter()
                        .enumerate()
                        .filter(|(_, (outer, _))| *outer)
                        .map(at(|t| t.outer)),
                ),
                inner: UpdateStats::of(ticks.iter().enumerate().map(at(|t| t.inner))),
                missed_deadlines: ticks
                    .iter()
                    .filter(|(_, t)| f64::from(t.total) * per_count > deadline)
                    .count() as u64,
                tick,
            }
        });
        Self {
            board,
            ticks: ticks.len() as u64,
            outer_ticks: ticks.iter().filter(|(outer, _)| *outer).count() as u64,
            inner_period_s,
            outer_period_s: timing.outer_dt(),
            timing: timing_report,
        }
    }
}
