//! The f32 controller and guidance fly the f64 plant through a whole mission
//! on the MCU: take-off, hover, position step, landing with touchdown and
//! motor cut-off (`quadsim_fw_common::closed_loop`). Prints the report over
//! semihosting and exits 0 when the mission ended landed; 1 on divergence,
//! time-out or panic.

#![no_std]
#![no_main]

use core::fmt::Write;

use panic_semihosting as _;
use quadsim_firmware::{Stdout, exit, stack};
use quadsim_fw_common::{closed_loop, report};

#[cortex_m_rt::entry]
fn main() -> ! {
    stack::paint();
    let mut out = Stdout::open();
    let _ = writeln!(
        out,
        "closed-loop: f32 controller + guidance, f64 plant (RK4, 1 ms), inner 1 kHz, outer 200 Hz"
    );
    let r = match closed_loop::run() {
        Ok(r) => r,
        Err(e) => {
            let _ = writeln!(out, "error: setup: {e:?}");
            exit(false);
        }
    };
    let _ = report::write(&mut out, &r);
    let (used, size) = stack::high_water_mark();
    let _ = writeln!(out, "stack used={used} of {size} bytes");
    let ok = r.end == closed_loop::End::Landed;
    let _ = writeln!(out, "closed-loop: {}", if ok { "ok" } else { "FAILED" });
    exit(ok)
}
