//! The processor-in-the-loop board image for an STM32F405: quad-pil's
//! flight software (quad-guidance and the scenario's controller, quad-smc,
//! quad-pid or quad-se3, f32) behind the TIM2 interrupt at the inner rate,
//! fed by the host's simulator over USART1 (PA9 TX, PA10 RX) in lockstep.
//!
//! Boot: clocks (HSI 16 MHz; `hse-168mhz`: 8 MHz crystal and PLL), USART1,
//! SysTick free-running at the core clock as the update counter, a
//! calibration loop, [`Up::Hello`]. Then the configuration frames, answered
//! in the main loop; [`Down::Start`] starts TIM2 at the inner rate. Each
//! TIM2 interrupt takes the sensor frame of its tick (waiting for it: the
//! host steps the plant between ticks), runs [`Session::handle`] (guidance
//! and the outer update on every `outer_every`-th tick, the inner update on
//! every tick), and sends the reply with the tick's timing. A fault (a bad
//! frame, a tick out of sequence) is reported and stops the timer. There is
//! no simulation here: the plant lives on the host. See docs/embedded.md.

#![no_std]
#![no_main]

use core::cell::{RefCell, UnsafeCell};
use core::sync::atomic::{AtomicUsize, Ordering};

use cortex_m::interrupt::Mutex;
use cortex_m::peripheral::{NVIC, SYST};
use cortex_m_rt::entry;
use embedded_hal_nb::serial::{Read, Write};
use panic_semihosting as _;
use quad_pil::frame::{self, Deframer, MAX_FRAME, MAX_PAYLOAD};
use quad_pil::wire::{Down, Fault, FrameFault, Hello, Up, VERSION};
use quad_pil::{Clock, Session};
use stm32f4xx_hal::pac::{self, Interrupt, TIM2, USART1, interrupt};
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::rcc::Config;
use stm32f4xx_hal::serial::{Rx, RxListen, Tx};
use stm32f4xx_hal::timer::{CounterHz, Event};

/// USART1's baud rate: exact from the 16 MHz HSI (and from 84 MHz APB2).
/// A lockstep run only waits longer on a slower link.
const BAUD: u32 = 1_000_000;

/// The core clock: the reset oscillator, which needs no ready bit.
#[cfg(not(feature = "hse-168mhz"))]
fn clock_config() -> Config {
    Config::hsi()
}

/// The core clock of a board with an 8 MHz crystal: 168 MHz from the PLL.
/// Not usable under QEMU (its RCC never reports HSE or PLL ready).
#[cfg(feature = "hse-168mhz")]
fn clock_config() -> Config {
    Config::hse(8.MHz()).sysclk(168.MHz())
}

/// SysTick, free-running at the core clock with the largest reload: the
/// counter that times the updates (firmware/support's, as the mps2-an386
/// images').
struct SysTick;

impl SysTick {
    fn start(mut syst: SYST) -> Self {
        quadsim_fw_support::start_systick(&mut syst);
        // NOTE: the counter keeps running; `SYST::get_current` reads it
        // without the peripheral's handle.
        let _ = syst;
        Self
    }
}

impl Clock for SysTick {
    fn now(&mut self) -> u32 {
        SYST::get_current()
    }
    fn since(&self, start: u32, end: u32) -> u32 {
        quadsim_fw_support::counts(start, end)
    }
}

/// The boot calibration: instructions of the loops' difference and the
/// counts they took (firmware/support's loops and lengths).
fn calibrate(clock: &mut SysTick) -> (u32, u32) {
    let counts = quadsim_fw_support::calibration_counts(|n| {
        let start = clock.now();
        quadsim_fw_support::loop2(n);
        let end = clock.now();
        clock.since(start, end)
    });
    (quadsim_fw_support::CALIBRATION_INSTRUCTIONS, counts)
}

/// Bytes received by the USART1 interrupt, waiting for the code that reads
/// frames: a single-producer, single-consumer ring.
struct RxQueue {
    buffer: UnsafeCell<[u8; RX_QUEUE]>,
    head: AtomicUsize,
    tail: AtomicUsize,
}

/// Bytes the ring holds (a power of two): over two frames.
const RX_QUEUE: usize = 1024;

// SAFETY: one producer (the USART1 interrupt) writes only the slot at
// `head` and then publishes it; one consumer reads only slots before
// `head` and then releases them through `tail`.
unsafe impl Sync for RxQueue {}

static RX: RxQueue = RxQueue {
    buffer: UnsafeCell::new([0; RX_QUEUE]),
    head: AtomicUsize::new(0),
    tail: AtomicUsize::new(0),
};

/// Set when the ring was full and a byte was dropped.
static RX_OVERRUN: AtomicUsize = AtomicUsize::new(0);

impl RxQueue {
    /// Producer: appends `byte`, or reports it dropped.
    fn push(&self, byte: u8) -> bool {
        let head = self.head.load(Ordering::Relaxed);
        let tail = self.tail.load(Ordering::Acquire);
        if head.wrapping_sub(tail) >= RX_QUEUE {
            return false;
        }
        // SAFETY: the slot at `head` is not visible to the consumer yet.
        unsafe { (*self.buffer.get())[head % RX_QUEUE] = byte };
        self.head.store(head.wrapping_add(1), Ordering::Release);
        true
    }

    /// Consumer: the oldest byte, if any.
    fn pop(&self) -> Option<u8> {
        let tail = self.tail.load(Ordering::Relaxed);
        let head = self.head.load(Ordering::Acquire);
        if head == tail {
            return None;
        }
        // SAFETY: the slot at `tail` was published by the producer.
        let byte = unsafe { (*self.buffer.get())[tail % RX_QUEUE] };
        self.tail.store(tail.wrapping_add(1), Ordering::Release);
        Some(byte)
    }
}

/// USART1's receiver, owned by its interrupt.
static USART_RX: Mutex<RefCell<Option<Rx<USART1>>>> = Mutex::new(RefCell::new(None));

/// Moves the received bytes into [`RX`]; a byte the UART flags (overrun,
/// noise, framing, parity) or the full ring drops is counted.
#[interrupt]
fn USART1() {
    cortex_m::interrupt::free(|cs| {
        if let Some(rx) = USART_RX.borrow(cs).borrow_mut().as_mut() {
            loop {
                match rx.read() {
                    Ok(byte) => {
                        if !RX.push(byte) {
                            RX_OVERRUN.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                    Err(nb::Error::WouldBlock) => break,
                    Err(nb::Error::Other(_)) => {
                        RX_OVERRUN.fetch_add(1, Ordering::Relaxed);
                    }
                }
            }
        }
    });
}

/// The next received byte, or `None` after sleeping until an interrupt.
///
/// NOTE: the check and the sleep run with interrupts masked. Unmasked, a
/// byte that arrives between an empty check and `wfi` is taken by its
/// interrupt at once, and `wfi` then sleeps until the next one: in
/// lockstep the host sends nothing more until the board answers, so the
/// board hung (seen once in a full-mission flight under QEMU, the host's
/// read timing out after 10 s). Masked, the interrupt stays pending, and
/// `wfi` returns at once for a pending interrupt even with PRIMASK set
/// (ARMv7-M ARM, B1.5.19); unmasking then runs the handler.
fn next_byte() -> Option<u8> {
    let was_active = cortex_m::register::primask::read().is_active();
    cortex_m::interrupt::disable();
    let byte = RX.pop();
    if byte.is_none() {
        cortex_m::asm::wfi();
    }
    if was_active {
        // SAFETY: interrupts were enabled on entry; this restores that.
        unsafe { cortex_m::interrupt::enable() };
    }
    byte
}

/// USART1's transmitter and the frame buffers.
struct Link {
    tx: Tx<USART1>,
    rx: Deframer<MAX_FRAME>,
    scratch: [u8; MAX_PAYLOAD],
    frame: [u8; MAX_FRAME],
}

impl Link {
    /// Waits for the next frame (sleeping until the USART1 interrupt brings
    /// bytes) and returns it, undecoded.
    fn receive(&mut self) -> Result<&mut [u8], Fault> {
        loop {
            let Some(byte) = next_byte() else {
                continue;
            };
            if RX_OVERRUN.swap(0, Ordering::Relaxed) != 0 {
                return Err(Fault::Frame(FrameFault::Uart));
            }
            if let Some(len) = self.rx.push(byte) {
                let len = len.map_err(Fault::Frame)?;
                return Ok(self.rx.frame(len));
            }
        }
    }

    fn send(&mut self, up: &Up) {
        // NOTE: every `Up` fits MAX_PAYLOAD (a reply is about 120 bytes), so
        // encoding cannot fail.
        let n = frame::encode(up, &mut self.scratch, &mut self.frame).unwrap_or(0);
        for &byte in &self.frame[..n] {
            // The USART's write never fails; it waits for TXE.
            let _ = nb::block!(self.tx.write(byte));
        }
        let _ = nb::block!(self.tx.flush());
    }
}

/// One message in, its answer out; the answer to a sensor frame carries
/// the tick's total time.
fn exchange(link: &mut Link, session: &mut Session, clock: &mut SysTick) -> Up {
    let up = match link.receive() {
        Ok(frame) => {
            let start = clock.now();
            match frame::decode::<Down>(frame) {
                Ok(down) => {
                    let mut up = session.handle(&down, clock);
                    if let Up::Reply(reply) = &mut up {
                        let end = clock.now();
                        reply.timing.total = clock.since(start, end);
                    }
                    up
                }
                Err(fault) => Up::Fault(Fault::Frame(fault)),
            }
        }
        Err(fault) => Up::Fault(fault),
    };
    if matches!(up, Up::Fault(_)) {
        *session = Session::Over;
    }
    link.send(&up);
    up
}

/// What the tick interrupt owns.
struct Board {
    link: Link,
    session: Session,
    clock: SysTick,
    timer: CounterHz<TIM2>,
}

static BOARD: Mutex<RefCell<Option<Board>>> = Mutex::new(RefCell::new(None));

#[interrupt]
fn TIM2() {
    // NOTE: the board moves here on the first tick; the tick runs outside
    // any critical section, so the USART1 interrupt (higher priority) keeps
    // bringing bytes while it waits for its frame.
    static mut OWNED: Option<Board> = None;
    if OWNED.is_none() {
        *OWNED = cortex_m::interrupt::free(|cs| BOARD.borrow(cs).replace(None));
    }
    let Some(b) = OWNED.as_mut() else { return };
    // Clears the update flag.
    let _ = b.timer.wait();
    exchange(&mut b.link, &mut b.session, &mut b.clock);
    if !b.session.is_flying() {
        // Finished or faulted: no more ticks.
        b.timer.unlisten(Event::Update);
        NVIC::mask(Interrupt::TIM2);
    }
}

#[entry]
fn main() -> ! {
    let (Some(dp), Some(mut cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        panic!("peripherals taken twice");
    };
    let mut rcc = dp.RCC.freeze(clock_config());
    let gpioa = dp.GPIOA.split(&mut rcc);
    let Ok(serial) = dp
        .USART1
        .serial((gpioa.pa9, gpioa.pa10), BAUD.bps(), &mut rcc)
    else {
        panic!("USART1: baud rate not reachable from the clock");
    };
    let (tx, mut rx) = serial.split();
    rx.listen();
    cortex_m::interrupt::free(|cs| USART_RX.borrow(cs).replace(Some(rx)));
    // SAFETY: priorities are set before the interrupts are unmasked; the
    // receiver (0, the highest) preempts the tick (0x80), which waits for it.
    unsafe {
        cp.NVIC.set_priority(Interrupt::USART1, 0x00);
        cp.NVIC.set_priority(Interrupt::TIM2, 0x80);
        NVIC::unmask(Interrupt::USART1);
    }
    let mut clock = SysTick::start(cp.SYST);
    let (calibration_instructions, calibration_counts) = calibrate(&mut clock);
    let mut link = Link {
        tx,
        rx: Deframer::new(),
        scratch: [0; MAX_PAYLOAD],
        frame: [0; MAX_FRAME],
    };
    link.send(&Up::Hello(Hello {
        version: VERSION,
        core_hz: rcc.clocks.sysclk().raw(),
        calibration_instructions,
        calibration_counts,
        build_id: build_id(),
    }));

    // Configuration, in thread mode, until `Start`.
    let mut session = Session::default();
    let inner_dt = loop {
        let up = exchange(&mut link, &mut session, &mut clock);
        if let Some(dt) = session.inner_dt() {
            break dt;
        }
        if matches!(up, Up::Fault(_)) {
            idle();
        }
    };
    // The tick timer at the inner rate. NOTE: under QEMU, TIM2 counts at
    // its model's fixed 48 MHz, not at the 16 MHz the HAL set it up for, so
    // it interrupts 3 times as often; in lockstep each interrupt waits for
    // its sensor frame, so the rate does not change what is flown.
    let tick_hz = ((1.0 / inner_dt) + 0.5) as u32;
    let mut timer = dp.TIM2.counter_hz(&mut rcc);
    if timer.start(tick_hz.max(1).Hz()).is_err() {
        panic!("TIM2: inner rate {tick_hz} Hz not reachable");
    }
    timer.listen(Event::Update);
    cortex_m::interrupt::free(|cs| {
        BOARD.borrow(cs).replace(Some(Board {
            link,
            session,
            clock,
            timer,
        }));
    });
    // SAFETY: BOARD is set; the handler is the only other user.
    unsafe { NVIC::unmask(Interrupt::TIM2) };
    idle()
}

/// The linker's build id of this image, from its GNU note in flash
/// (memory.x's `.build_id`, build.rs's `--build-id=sha1`); `None` for an
/// image linked without one.
fn build_id() -> Option<[u8; 20]> {
    unsafe extern "C" {
        static __build_id: u8;
        static __ebuild_id: u8;
    }
    // SAFETY: the linker symbols bound the note's bytes in flash, which
    // nothing writes.
    let note = unsafe {
        let start = &raw const __build_id;
        let end = &raw const __ebuild_id;
        core::slice::from_raw_parts(start, (end as usize).saturating_sub(start as usize))
    };
    // namesz 4, descsz 20, type 3 (NT_GNU_BUILD_ID), "GNU\0", the id.
    let header: &[u8] = &[4, 0, 0, 0, 20, 0, 0, 0, 3, 0, 0, 0, b'G', b'N', b'U', 0];
    let id = note.strip_prefix(header)?.get(..20)?;
    let mut out = [0; 20];
    out.copy_from_slice(id);
    Some(out)
}

/// Sleeps between interrupts, for good.
fn idle() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
