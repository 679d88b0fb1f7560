//! Instructions per call, in f32 on the Cortex-M4F, of the libm functions
//! and of the `quad_control::Real` operations that replace most of them (libm's
//! f32 sin and cos evaluate their kernels in f64, which is soft-float here;
//! its sqrtf, fmaxf and roundf are software routines). Explains where the
//! controller's instructions go (docs/embedded.md). Needs QEMU's
//! `-icount shift=0`.

#![no_std]
#![no_main]

use core::hint::black_box;

use panic_semihosting as _;
use quad_control::Real;
use quadsim_firmware::count::Counter;
use quadsim_firmware::{Stats, Stdout, exit};

#[cortex_m_rt::entry]
fn main() -> ! {
    let mut out = Stdout::open();
    let Some(p) = cortex_m::Peripherals::take() else {
        exit(false)
    };
    let mut counter = Counter::new(p.SYST);
    let per_tick = counter.calibrate().instructions_per_tick;
    let mut time = |name: &str, f: &dyn Fn(f32) -> f32| {
        let mut s = Stats::new();
        for i in 0..200_u32 {
            // Arguments in [-1, 1), like the controller's angles.
            let x = black_box(0.01 * i as f32 - 1.0);
            let (ticks, _) = counter.time(|| f(black_box(x)));
            s.add(ticks);
        }
        s.print(&mut out, name, per_tick);
    };
    time("empty", &|x| x);
    time("mul_add", &|x| x * 1.0001 + 0.5);
    time("div", &|x| 1.0 / x);
    time("sqrtf", &|x| libm::sqrtf(libm::fabsf(x)));
    time("sinf", &libm::sinf);
    time("cosf", &libm::cosf);
    time("sincosf", &|x| {
        let (s, c) = libm::sincosf(x);
        s + c
    });
    time("asinf", &|x| libm::asinf(0.5 * x));
    time("tanhf", &libm::tanhf);
    time("roundf", &libm::roundf);
    time("hypotf", &|x| libm::hypotf(x, 0.3));
    time("fmaxf", &|x| libm::fmaxf(x, 0.3));
    time("Real::fmax", &|x| x.fmax(0.3));
    time("Real::fsqrt", &|x| libm::fabsf(x).fsqrt());
    time("Real::sincos", &|x| {
        let (s, c) = x.sincos();
        s + c
    });
    exit(per_tick == 40)
}
