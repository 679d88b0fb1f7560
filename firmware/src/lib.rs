//! Board support shared by the firmware images (QEMU mps2-an386, Cortex-M4F):
//! semihosting output and exit status, stack painting, and instruction
//! counting with SysTick under QEMU's `-icount shift=0`.
//!
//! See docs/embedded.md for what the images do and how to run them.

#![no_std]

use core::fmt::Write;

use cortex_m::peripheral::SYST;
use cortex_m_semihosting::{debug, hio};

pub use cortex_m_semihosting::hprintln;

/// Ends the emulation: exit status 0 when `ok`, 1 otherwise. On a real board
/// without a debugger attached this would hard-fault; the images are meant
/// for QEMU (or a probe with semihosting).
pub fn exit(ok: bool) -> ! {
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    // Only reached when no debugger handles the exit request.
    loop {
        cortex_m::asm::bkpt();
    }
}

/// The host's standard output, through semihosting. Writing to it fails
/// silently when no host listens.
pub struct Stdout(Option<hio::HostStream>);

impl Stdout {
    /// Opens the host's standard output.
    pub fn open() -> Self {
        Self(hio::hstdout().ok())
    }
}

impl Write for Stdout {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        match &mut self.0 {
            Some(h) => h.write_str(s),
            None => Ok(()),
        }
    }
}

/// Stack painting: fill the free stack with a pattern at boot, find the
/// deepest word overwritten at the end.
pub mod stack {
    /// The paint.
    pub const PATTERN: u32 = 0xDEAD_BEEF;

    unsafe extern "C" {
        // cortex-m-rt's link.x: the stack grows down from `_stack_start` (the
        // end of RAM) towards `_stack_end` (the end of .bss/.uninit).
        static mut _stack_start: u32;
        static mut _stack_end: u32;
    }

    fn bottom() -> usize {
        (&raw const _stack_end) as usize
    }

    fn top() -> usize {
        (&raw const _stack_start) as usize
    }

    /// Paints every word from the bottom of the stack region up to the
    /// current stack pointer. Call first thing in `main`. The loop is one
    /// asm block on registers only, so it writes nothing below its own SP.
    pub fn paint() {
        // SAFETY: writes only the unused part of the stack region, below the
        // current stack pointer and above `_stack_end`; nothing lives there.
        unsafe {
            core::arch::asm!(
                "mov {sp}, sp",
                "2:",
                "cmp {p}, {sp}",
                "bhs 3f",
                "str {pat}, [{p}], #4",
                "b 2b",
                "3:",
                p = inout(reg) bottom() => _,
                sp = out(reg) _,
                pat = in(reg) PATTERN,
                options(nostack, preserves_flags),
            );
        }
    }

    /// Bytes of stack ever used since [`paint`] (the high-water mark, from
    /// the top of RAM down to the deepest overwritten word) and the size of
    /// the stack region.
    pub fn high_water_mark() -> (usize, usize) {
        let (bottom, top) = (bottom(), top());
        let mut p = bottom;
        // SAFETY: reads words of the stack region, between `_stack_end` and
        // `_stack_start`, all in RAM.
        while p < top && unsafe { core::ptr::read_volatile(p as *const u32) } == PATTERN {
            p += 4;
        }
        (top - p, top - bottom)
    }
}

/// Instruction counting with SysTick.
///
/// Under `qemu-system-arm -icount shift=0` every guest instruction advances
/// the virtual clock by exactly 1 ns, and SysTick, clocked by the 25 MHz
/// processor clock of mps2-an386, decrements once per 40 ns: one count is
/// 40 instructions. [`Counter::calibrate`] measures that ratio with loops of
/// known length instead of trusting it.
pub mod count {
    use super::*;

    // NOTE: the counter, its calibration loops and SysTick's set-up are
    // firmware/support's, shared with the PIL board (firmware/pil).
    use quadsim_fw_support::CALIBRATION_INSTRUCTIONS;
    pub use quadsim_fw_support::{RELOAD, loop2, loop4};

    /// A free-running SysTick (no interrupt).
    pub struct Counter {
        syst: SYST,
        /// Instructions per SysTick count, measured by [`Counter::calibrate`].
        pub instructions_per_tick: u32,
    }

    /// What [`Counter::calibrate`] found.
    #[derive(Clone, Copy, Debug)]
    pub struct Calibration {
        /// Instructions per SysTick count (40 under `-icount shift=0`).
        pub instructions_per_tick: u32,
        /// Instructions the 4-per-iteration check loop was measured at.
        pub check_measured: u32,
        /// Instructions it executes (4 per iteration).
        pub check_expected: u32,
        /// SysTick counts between two back-to-back reads.
        pub read_overhead_ticks: u32,
    }

    impl Counter {
        /// Starts SysTick free running from the processor clock.
        pub fn new(mut syst: SYST) -> Self {
            quadsim_fw_support::start_systick(&mut syst);
            Self {
                syst,
                instructions_per_tick: 0,
            }
        }

        /// The current SysTick value (counts down).
        #[inline(always)]
        pub fn now(&self) -> u32 {
            let _ = &self.syst;
            SYST::get_current()
        }

        /// SysTick counts from `start` to `end` (both from [`Counter::now`];
        /// less than 2^24 counts apart).
        #[inline(always)]
        pub fn ticks(start: u32, end: u32) -> u32 {
            quadsim_fw_support::counts(start, end)
        }

        /// SysTick counts taken by `f`.
        ///
        /// The black boxes (asm barriers) keep the compiler from moving the
        /// work of `f` across the two timer reads.
        #[inline(always)]
        pub fn time<R>(&self, f: impl FnOnce() -> R) -> (u32, R) {
            let t0 = self.now();
            let f = core::hint::black_box(f);
            let r = core::hint::black_box(f());
            let t1 = self.now();
            (Self::ticks(t0, t1), r)
        }

        /// Measures instructions per SysTick count with a loop of known
        /// length (`subs; bne`: 2 instructions per iteration, the difference
        /// of two lengths cancels the call and the reads), then checks the
        /// ratio on a loop of 4 instructions per iteration.
        pub fn calibrate(&mut self) -> Calibration {
            use quadsim_fw_support::{CALIBRATION_LONG as N1, CALIBRATION_SHORT as N0};
            // NOTE: the two loops timed here, not through the closure of
            // `quadsim_fw_support::calibration_counts`: the same count, and
            // the images' code stays what it was, byte for byte.
            let (t0, ()) = self.time(|| loop2(N0));
            let (t1, ()) = self.time(|| loop2(N1));
            let instructions = CALIBRATION_INSTRUCTIONS;
            let ticks = t1 - t0;
            let per_tick = (instructions + ticks / 2) / ticks.max(1);
            self.instructions_per_tick = per_tick;
            let (c0, ()) = self.time(|| loop4(N0));
            let (c1, ()) = self.time(|| loop4(N1));
            let (overhead, ()) = self.time(|| ());
            Calibration {
                instructions_per_tick: per_tick,
                check_measured: (c1 - c0) * per_tick,
                check_expected: 4 * (N1 - N0),
                read_overhead_ticks: overhead,
            }
        }
    }
}

/// Running statistics of a cost in SysTick counts.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    /// Number of samples.
    pub n: u32,
    /// Sum, counts (u32 keeps 64-bit division out of the images; saturates).
    pub sum: u32,
    /// Smallest sample, counts.
    pub min: u32,
    /// Largest sample, counts.
    pub max: u32,
}

impl Stats {
    /// Empty.
    pub const fn new() -> Self {
        Self {
            n: 0,
            sum: 0,
            min: u32::MAX,
            max: 0,
        }
    }

    /// Adds a sample.
    pub fn add(&mut self, ticks: u32) {
        self.n += 1;
        self.sum = self.sum.saturating_add(ticks);
        self.min = self.min.min(ticks);
        self.max = self.max.max(ticks);
    }

    /// Prints `cost <name> mean=… min=… max=… n=…` in instructions, given
    /// `per_tick` instructions per count (mean rounded to an instruction).
    pub fn print(&self, out: &mut impl Write, name: &str, per_tick: u32) {
        let n = self.n.max(1);
        let mean = (self.sum.saturating_mul(per_tick) + n / 2) / n;
        let _ = writeln!(
            out,
            "cost {name} mean={mean} min={} max={} n={} (instructions; ±{per_tick} per sample)",
            self.min.saturating_mul(per_tick),
            self.max.saturating_mul(per_tick),
            self.n,
        );
    }
}

/// The cost images (`cost-f32`, `cost-f64` of the sliding-mode controller,
/// `cost-pid`, `cost-se3` in f32): instructions per controller update.
pub mod image;

pub mod cost {
    use super::count::Counter;
    use super::*;
    use quad_control::{FlightController, Real};
    use quadsim_fw_common::synthetic;

    /// Updates timed per kind.
    pub const UPDATES: u32 = 1000;

    /// Calibrates the counter, then times [`UPDATES`] full updates
    /// (`update_outer` then `update_inner`), outer-only and inner-only updates
    /// of the controller `build` gives (through the `FlightController` trait,
    /// as a host calls it) with the synthetic hover measurement, and prints
    /// the results. Exits 0, or 1 if the controller is not built, the
    /// calibration does not hold (QEMU run without `-icount shift=0`) or an
    /// output is not finite.
    pub fn run<T: Real, C: FlightController<T>, E>(
        precision: &str,
        build: impl FnOnce() -> Result<C, E>,
    ) -> ! {
        let mut out = Stdout::open();
        let Some(p) = cortex_m::Peripherals::take() else {
            exit(false)
        };
        let mut counter = Counter::new(p.SYST);
        let cal = counter.calibrate();
        let per_tick = cal.instructions_per_tick;
        let _ = writeln!(
            out,
            "calibration instructions_per_tick={per_tick} check_loop={}/{} read_overhead_ticks={}",
            cal.check_measured, cal.check_expected, cal.read_overhead_ticks
        );
        // The 4-instruction loop must come out within one count of its
        // known length; otherwise the timer does not count instructions.
        let calibrated = per_tick > 0
            && cal.check_measured.abs_diff(cal.check_expected) <= 2 * per_tick
            && cal.read_overhead_ticks <= 1;
        if !calibrated {
            let _ = writeln!(
                out,
                "error: SysTick does not count instructions (run QEMU with -icount shift=0)"
            );
            exit(false);
        }

        let Ok(mut controller) = build() else {
            exit(false)
        };
        let setpoint = synthetic::hover_setpoint::<T>();
        let (outer_dt, inner_dt) = (T::lit(0.005), T::lit(0.001));
        let mut finite = true;
        let mut full = Stats::new();
        let mut outer = Stats::new();
        let mut inner = Stats::new();
        for i in 0..UPDATES {
            let meas = synthetic::hover_measurement(T::lit(f64::from(i) * 0.005));
            let (ticks, o) = counter.time(|| {
                controller.update_outer(&meas, &setpoint, outer_dt);
                controller.update_inner(&meas, inner_dt)
            });
            full.add(ticks);
            finite &= o.rotor_speed.iter().all(|w| w.is_finite());
        }
        for i in 0..UPDATES {
            let meas = synthetic::hover_measurement(T::lit(f64::from(i) * 0.005));
            let (ticks, ()) = counter.time(|| controller.update_outer(&meas, &setpoint, outer_dt));
            outer.add(ticks);
            let (ticks, o) = counter.time(|| controller.update_inner(&meas, inner_dt));
            inner.add(ticks);
            finite &= o.rotor_speed.iter().all(|w| w.is_finite());
        }
        let _ = writeln!(out, "precision {precision}");
        full.print(&mut out, "full_update", per_tick);
        outer.print(&mut out, "outer_update", per_tick);
        inner.print(&mut out, "inner_update", per_tick);
        if !finite {
            let _ = writeln!(out, "error: non-finite rotor command");
        }
        exit(finite)
    }
}
