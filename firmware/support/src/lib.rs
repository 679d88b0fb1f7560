//! What the firmware images of both boards share: SysTick as a free-running
//! 24-bit counter of the core clock, and loops of a known number of
//! instructions that measure instructions per count (exact under QEMU's
//! `-icount shift=0`, where one instruction is 1 ns of virtual time).
//!
//! `no_std`, no heap, no board's HAL or memory map: firmware/ (QEMU's
//! mps2-an386, SysTick at 25 MHz: 40 instructions per count) and
//! firmware/pil (the STM32F405 of QEMU's netduinoplus2, SysTick at
//! 168 MHz: 5.95 instructions per count) each keep their own.
//! See docs/embedded.md, "How the instructions are counted".

#![no_std]

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;

/// SysTick's 24-bit reload value, the largest.
pub const RELOAD: u32 = 0x00FF_FFFF;

/// Starts SysTick free running from the core clock with the largest
/// reload, its interrupt off: read it with `SYST::get_current`.
pub fn start_systick(syst: &mut SYST) {
    syst.disable_interrupt();
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(RELOAD);
    syst.clear_current();
    syst.enable_counter();
}

/// SysTick counts from `start` to `end` (two reads of the down-counter,
/// less than 2^24 counts apart).
#[inline(always)]
pub fn counts(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & RELOAD
}

/// Iterations of the short calibration loop.
pub const CALIBRATION_SHORT: u32 = 10_000;
/// Iterations of the long calibration loop.
pub const CALIBRATION_LONG: u32 = 510_000;
/// Instructions the long loop executes beyond the short one:
/// 2 (`subs; bne`) per iteration.
pub const CALIBRATION_INSTRUCTIONS: u32 = 2 * (CALIBRATION_LONG - CALIBRATION_SHORT);

/// Counts of the counter over [`CALIBRATION_INSTRUCTIONS`]: `time(n)` gives
/// the counts of `loop2(n)` (the caller reads its counter around it), and
/// the difference of the long and the short loop cancels the call and the
/// reads.
pub fn calibration_counts(mut time: impl FnMut(u32) -> u32) -> u32 {
    let short = time(CALIBRATION_SHORT);
    let long = time(CALIBRATION_LONG);
    long.wrapping_sub(short)
}

/// `n` iterations of `subs; bne`: exactly 2 n instructions.
#[inline(never)]
pub fn loop2(n: u32) {
    // SAFETY: a register-only loop.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {0}, {0}, #1",
            "bne 2b",
            inout(reg) n => _,
            options(nomem, nostack),
        );
    }
}

/// `n` iterations of `subs; nop; nop; bne`: exactly 4 n instructions.
#[inline(never)]
pub fn loop4(n: u32) {
    // SAFETY: a register-only loop.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {0}, {0}, #1",
            "nop",
            "nop",
            "bne 2b",
            inout(reg) n => _,
            options(nomem, nostack),
        );
    }
}
