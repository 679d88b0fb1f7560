//! Processor-in-the-loop (PIL) link: what a flight-controller board and the
//! host's simulator say to each other, and the flight software the board
//! runs.
//!
//! - [`wire`]: the messages, [`Down`] (host to board: configuration, mission,
//!   one sensor sample per inner tick) and [`Up`] (board to host: the
//!   command of each tick with its timing, faults).
//! - [`frame`]: a message as a frame on a byte stream: postcard, a CRC-32
//!   of the postcard bytes, COBS, a `0` delimiter. [`frame::Deframer`]
//!   splits a stream into frames.
//! - [`onboard`]: [`Onboard`], quad-guidance and a quad-control
//!   [`FlightController`](quad_control::FlightController) in `f32` stepped
//!   once per inner tick, the outer loop and the guidance every
//!   `outer_every` ticks: the same code in a board image (firmware/pil) and
//!   in the host's reference run (quad-sim's `pil` module).
//!
//! Every frame carries the tick it belongs to; a frame that fails its CRC,
//! does not decode, or carries another tick than the one expected is a
//! fault, reported and never used. `no_std`, no heap. See docs/embedded.md.

#![no_std]

#[cfg(test)]
extern crate std;

pub mod frame;
pub mod onboard;
pub mod wire;

pub use onboard::{Clock, Loader, NoClock, Onboard, Session};
pub use wire::{Down, Fault, Up};
