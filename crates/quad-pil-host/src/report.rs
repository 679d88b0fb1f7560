//! What a processor-in-the-loop run reports beside its usual files: the
//! board, and the instructions of its updates (summary.json, `pil`).

use quad_pil::wire::{Hello, TickTiming};
pub use quad_sim::evaluation::pil::{Board, PilReport, TimingReport, UpdateStats};
use quad_sim::setup::Timing;

use super::QemuOptions;

/// The clock the times are estimated at, Hz: the STM32F405's 168 MHz.
pub const CLOCK_HZ: f64 = 168e6;

/// The board of a run in the host process ([`crate::Target::Host`]).
pub(super) fn host_board() -> Board {
    Board {
        target: "host".into(),
        board: "quad-pil's flight software in the host process (f32, untimed)".into(),
        image: None,
        link: "in process, each message through the frame encoder and decoder".into(),
        core_hz: 0,
        calibration_instructions: 0,
        calibration_counts: 0,
    }
}

/// The board of a run under QEMU, as its hello reported it.
pub(super) fn qemu_board(options: &QemuOptions, hello: Hello) -> Board {
    Board {
        target: "qemu".into(),
        board: "STM32F405 (QEMU netduinoplus2, -icount shift=0)".into(),
        image: Some(options.image.display().to_string()),
        link: "USART1 over a Unix socket, postcard + CRC-32 + COBS frames, lockstep".into(),
        core_hz: hello.core_hz,
        calibration_instructions: hello.calibration_instructions,
        calibration_counts: hello.calibration_counts,
    }
}

/// Instructions per count of `board`'s counter, if it has one.
fn instructions_per_count(board: &Board) -> Option<f64> {
    (board.calibration_counts > 0)
        .then(|| f64::from(board.calibration_instructions) / f64::from(board.calibration_counts))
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

/// The statistics of one kind of update from each tick's `(tick,
/// instructions)`.
fn update_stats(values: impl Iterator<Item = (u32, f64)>) -> UpdateStats {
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
    UpdateStats {
        count,
        instructions_mean: mean.round(),
        instructions_max: max.round(),
        worst_tick,
        time_mean_us: mean / CLOCK_HZ * 1e6,
        time_max_us: max / CLOCK_HZ * 1e6,
    }
}

/// The report of a run of `timing` on `board` whose ticks were `stats`.
pub(super) fn report(board: Board, timing: &Timing, stats: &TickStats) -> PilReport {
    let ticks = stats.ticks();
    let inner_period_s = timing.inner_dt();
    let timing_report = instructions_per_count(&board).map(|per_count| {
            let at = |f: fn(&TickTiming) -> u32| {
                move |(i, (_, t)): (usize, &(bool, TickTiming))| {
                    (i as u32, f64::from(f(t)) * per_count)
                }
            };
            let deadline = inner_period_s * CLOCK_HZ;
            let tick = update_stats(ticks.iter().enumerate().map(at(|t| t.total)));
            TimingReport {
                method: "SysTick at the core clock read around each update; QEMU's -icount shift=0 makes it count instructions (calibrated against a loop of known length at boot); times assume one instruction per cycle at 168 MHz".into(),
                instructions_per_count: per_count,
                clock_hz: CLOCK_HZ,
                deadline_instructions: deadline,
                outer: update_stats(
                    ticks
                        .iter()
                        .enumerate()
                        .filter(|(_, (outer, _))| *outer)
                        .map(at(|t| t.outer)),
                ),
                inner: update_stats(ticks.iter().enumerate().map(at(|t| t.inner))),
                missed_deadlines: ticks
                    .iter()
                    .filter(|(_, t)| f64::from(t.total) * per_count > deadline)
                    .count() as u64,
                tick,
            }
        });
    PilReport {
        board,
        ticks: ticks.len() as u64,
        outer_ticks: ticks.iter().filter(|(outer, _)| *outer).count() as u64,
        inner_period_s,
        outer_period_s: timing.outer_dt(),
        timing: timing_report,
    }
}
