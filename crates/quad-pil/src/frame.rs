//! Messages as frames on a byte stream.
//!
//! A frame is `COBS(postcard(message) ‖ CRC-32(postcard(message)))`
//! followed by a `0` byte: COBS leaves no `0` inside a frame, so a receiver
//! finds the frames' ends without knowing their lengths, and resynchronizes
//! at the next `0` after garbage. The CRC is CRC-32/ISO-HDLC (the one of
//! Ethernet and zlib), little-endian.

use crc::{CRC_32_ISO_HDLC, Crc};
use serde::{Deserialize, Serialize};

use crate::wire::FrameFault;

/// The checksum.
pub const CRC: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

/// Longest postcard payload of a message, bytes (a configuration frame is
/// the longest, about 300 bytes).
pub const MAX_PAYLOAD: usize = 1024;

/// Longest frame on the wire, delimiter included, bytes.
pub const MAX_FRAME: usize = cobs::max_encoding_length(MAX_PAYLOAD + 4) + 1;

/// Writes `message` as a frame, delimiter included, into `out`, using
/// `scratch` for the payload; returns the frame's length.
///
/// # Errors
///
/// [`FrameFault::TooLong`] when the message does not fit `scratch` (with
/// its checksum) or the frame does not fit `out`.
pub fn encode<T: Serialize>(
    message: &T,
    scratch: &mut [u8],
    out: &mut [u8],
) -> Result<usize, FrameFault> {
    let n = postcard::to_slice(message, scratch)
        .map_err(|_| FrameFault::TooLong)?
        .len();
    let crc = CRC.checksum(&scratch[..n]).to_le_bytes();
    let body = scratch.get_mut(n..n + 4).ok_or(FrameFault::TooLong)?;
    body.copy_from_slice(&crc);
    let len = cobs::try_encode(&scratch[..n + 4], out).map_err(|_| FrameFault::TooLong)?;
    *out.get_mut(len).ok_or(FrameFault::TooLong)? = 0;
    Ok(len + 1)
}

/// Decodes one frame (without its delimiter), in place: COBS, the CRC,
/// then the message.
///
/// # Errors
///
/// [`FrameFault::Cobs`], [`FrameFault::Short`], [`FrameFault::Crc`] or
/// [`FrameFault::Decode`]: the frame is not used.
pub fn decode<'a, T: Deserialize<'a>>(frame: &'a mut [u8]) -> Result<T, FrameFault> {
    let n = cobs::decode_in_place(frame).map_err(|_| FrameFault::Cobs)?;
    if n < 4 {
        return Err(FrameFault::Short);
    }
    let (payload, crc) = frame[..n].split_at(n - 4);
    let expected = u32::from_le_bytes([crc[0], crc[1], crc[2], crc[3]]);
    if CRC.checksum(payload) != expected {
        return Err(FrameFault::Crc);
    }
    let (message, rest) = postcard::take_from_bytes(payload).map_err(|_| FrameFault::Decode)?;
    if !rest.is_empty() {
        return Err(FrameFault::Decode);
    }
    Ok(message)
}

/// Splits a byte stream into frames: [`push`](Deframer::push) bytes until
/// it reports a complete frame, then read it with
/// [`frame`](Deframer::frame) (its bytes before the delimiter).
#[derive(Debug)]
pub struct Deframer<const N: usize> {
    buffer: [u8; N],
    len: usize,
    overflow: bool,
}

impl<const N: usize> Default for Deframer<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Deframer<N> {
    /// An empty receiver.
    pub const fn new() -> Self {
        Self {
            buffer: [0; N],
            len: 0,
            overflow: false,
        }
    }

    /// Takes one byte; at a delimiter returns the length of the frame
    /// before it, or [`FrameFault::TooLong`] if it did not fit the buffer
    /// (its bytes are dropped). Empty frames (two delimiters in a row) are
    /// skipped.
    pub fn push(&mut self, byte: u8) -> Option<Result<usize, FrameFault>> {
        if byte == 0 {
            let len = core::mem::take(&mut self.len);
            if core::mem::take(&mut self.overflow) {
                return Some(Err(FrameFault::TooLong));
            }
            if len == 0 {
                return None;
            }
            return Some(Ok(len));
        }
        match self.buffer.get_mut(self.len) {
            Some(slot) => {
                *slot = byte;
                self.len += 1;
            }
            None => self.overflow = true,
        }
        None
    }

    /// The first `len` bytes received: the frame whose length
    /// [`push`](Deframer::push) returned, until the next `push`.
    pub fn frame(&mut self, len: usize) -> &mut [u8] {
        &mut self.buffer[..len.min(N)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::{Down, Sensor};
    use quad_control::Measurement;

    fn sensor(tick: u32) -> Down {
        Down::Sensor(Sensor {
            tick,
            outer_time: (tick % 5 == 0).then_some(tick as f32 * 1e-3),
            measurement: Measurement {
                position: [1.0, -2.0, 0.0],
                velocity: [0.5, 0.0, -0.25],
                attitude: [0.01, -0.02, 3.0],
                body_rate: [0.0, 1e-30, -7.0],
            },
        })
    }

    fn frame(message: &Down) -> ([u8; MAX_FRAME], usize) {
        let mut scratch = [0; MAX_PAYLOAD];
        let mut out = [0; MAX_FRAME];
        let n = encode(message, &mut scratch, &mut out).unwrap();
        (out, n)
    }

    #[test]
    fn a_frame_has_one_zero_its_last_byte_and_decodes_to_the_message() {
        let m = sensor(12_345);
        let (out, n) = frame(&m);
        assert_eq!(out[n - 1], 0);
        assert!(!out[..n - 1].contains(&0));
        let mut body = out;
        assert_eq!(decode::<Down>(&mut body[..n - 1]).unwrap(), m);
    }

    #[test]
    fn every_single_bit_flip_is_detected() {
        let m = sensor(7);
        let (out, n) = frame(&m);
        for byte in 0..n - 1 {
            for bit in 0..8 {
                let mut body = out;
                body[byte] ^= 1 << bit;
                // A flip that makes a zero is a delimiter: the frame is cut
                // there, and the cut frame fails too.
                let end = body[..n - 1].iter().position(|&b| b == 0).unwrap_or(n - 1);
                let r = decode::<Down>(&mut body[..end]);
                assert!(r.is_err(), "flip of bit {bit} of byte {byte} went unseen");
            }
        }
    }

    #[test]
    fn the_deframer_finds_frames_in_a_stream_and_resynchronizes_after_garbage() {
        let (a, na) = frame(&sensor(1));
        let (b, nb) = frame(&sensor(2));
        let mut stream = std::vec::Vec::new();
        stream.extend_from_slice(&[0x55, 0x13, 0]); // garbage, then a delimiter
        stream.extend_from_slice(&a[..na]);
        stream.push(0); // an empty frame is skipped
        stream.extend_from_slice(&b[..nb]);
        let mut d = Deframer::<MAX_FRAME>::new();
        let mut got = std::vec::Vec::new();
        for &byte in &stream {
            if let Some(frame) = d.push(byte) {
                got.push(frame.map(|n| decode::<Down>(d.frame(n))));
            }
        }
        assert_eq!(got.len(), 3);
        assert!(matches!(got[0], Ok(Err(_))), "the garbage is refused");
        assert_eq!(got[1], Ok(Ok(sensor(1))));
        assert_eq!(got[2], Ok(Ok(sensor(2))));
    }

    #[test]
    fn an_overlong_frame_is_refused_and_the_next_one_read() {
        let mut d = Deframer::<8>::new();
        for _ in 0..20 {
            assert!(d.push(1).is_none());
        }
        assert_eq!(d.push(0), Some(Err(FrameFault::TooLong)));
        let (a, na) = frame(&Down::Start);
        let mut d = Deframer::<64>::new();
        let mut last = None;
        for &byte in &a[..na] {
            if let Some(n) = d.push(byte) {
                last = Some(decode::<Down>(d.frame(n.unwrap())));
            }
        }
        assert_eq!(last, Some(Ok(Down::Start)));
    }

    /// Every byte costs a round trip through QEMU's USART model
    /// (docs/embedded.md, "Speed"): the frames of a tick stay small. A
    /// reply of six telemetry values (the SMC's) with the largest varints
    /// (a tick of a long run, full 24-bit counts) and an outer tick's
    /// sensor frame.
    #[test]
    fn a_ticks_frames_stay_small() {
        let (_, down) = frame(&sensor(1_000_000));
        let (_, inner) = frame(&Down::Sensor(Sensor {
            outer_time: None,
            ..match sensor(1_000_001) {
                Down::Sensor(s) => s,
                _ => unreachable!(),
            }
        }));
        let reply = crate::wire::Up::Reply(crate::wire::Reply {
            tick: 1_000_000,
            rotor_speed: [400.0; 4],
            u: [10.0, 0.1, -0.1, 0.01],
            attitude_reference: [0.1, -0.1, 3.0],
            status: (1 << 10) - 1,
            telemetry: heapless::Vec::from_slice(&[0.5; 6]).unwrap(),
            phase: 7,
            timing: crate::wire::TickTiming {
                outer: 0x00FF_FFFF,
                inner: 0x00FF_FFFF,
                total: 0x00FF_FFFF,
            },
        });
        let mut scratch = [0; MAX_PAYLOAD];
        let mut out = [0; MAX_FRAME];
        let up = encode(&reply, &mut scratch, &mut out).unwrap();
        std::println!("frames: sensor {down} (outer) / {inner} bytes, reply {up} bytes");
        // postcard: variant 1, tick 3, time 1 + 4 (outer) or 1, 12 f32;
        // then the CRC 4, COBS 1, the delimiter 1.
        assert_eq!((down, inner), (63, 59));
        // Variant 1, tick 3, 11 f32, status 2, telemetry 1 + 6 f32, phase
        // 1, three 4-byte varints; 6 bytes of framing. (Version 1 sent ten
        // bools and twelve telemetry values: 119 bytes.)
        assert_eq!(up, 94);
    }

    /// The longest message, a configuration, fits a frame for every
    /// controller a board flies, and decodes to itself.
    #[test]
    fn every_controllers_configuration_fits_a_frame() {
        use crate::wire::{Configure, ControllerSetup, VERSION};
        for controller in [
            ControllerSetup::Smc(quad_smc::Config::tuned()),
            ControllerSetup::Pid(quad_pid::Config::tuned()),
            ControllerSetup::Se3(quad_se3::Config::tuned()),
        ] {
            let m = Down::Configure(Configure {
                version: VERSION,
                controller,
                segments: 3,
                outer_every: 5,
                inner_dt: 0.001,
                outer_dt: 0.005,
            });
            let (out, n) = frame(&m);
            std::println!("configuration frame: {n} bytes");
            assert!(n < MAX_FRAME / 2, "{n} bytes");
            let mut body = out;
            assert_eq!(decode::<Down>(&mut body[..n - 1]).unwrap(), m);
        }
    }
}
