//! The JSON of the MCAP messages, formatted by hand into a reused buffer
//! (serde_json per message would be several times slower).

use super::frames;
use super::pose::{Pose, Row};
use quad_sim::channels::Layout;

/// `"name":` keys of the state object, in file order, with the separators:
/// `{"t":`, `,"x":`, ...
pub(super) fn state_keys(layout: &Layout) -> Vec<String> {
    layout
        .channels()
        .enumerate()
        .map(|(i, c)| format!("{}\"{}\":", if i == 0 { '{' } else { ',' }, c.name))
        .collect()
}

/// A reused buffer in which messages are formatted by hand (serde_json per
/// message would be several times slower). Every method appends.
pub(super) struct Json {
    pub(super) buf: Vec<u8>,
    num: zmij::Buffer,
}

impl Json {
    pub(super) fn with_capacity(capacity: usize) -> Self {
        Self {
            buf: Vec::with_capacity(capacity),
            num: zmij::Buffer::new(),
        }
    }

    fn raw(&mut self, s: &str) {
        self.buf.extend_from_slice(s.as_bytes());
    }

    /// A finite number in its shortest round-trip form; `null` otherwise.
    fn num(&mut self, v: f64) {
        if v.is_finite() {
            self.buf
                .extend_from_slice(self.num.format_finite(v).as_bytes());
        } else {
            self.raw("null");
        }
    }

    fn uint(&mut self, mut v: u64) {
        let mut digits = [0u8; 20];
        let mut i = digits.len();
        loop {
            i -= 1;
            digits[i] = b'0' + (v % 10) as u8;
            v /= 10;
            if v == 0 {
                break;
            }
        }
        self.buf.extend_from_slice(&digits[i..]);
    }

    /// `"timestamp":{"sec":..,"nsec":..}`
    fn timestamp(&mut self, ns: u64) {
        self.raw("\"timestamp\":{\"sec\":");
        self.uint(ns / 1_000_000_000);
        self.raw(",\"nsec\":");
        self.uint(ns % 1_000_000_000);
        self.buf.push(b'}');
    }

    fn xyz(&mut self, v: [f64; 3]) {
        self.raw("{\"x\":");
        self.num(v[0]);
        self.raw(",\"y\":");
        self.num(v[1]);
        self.raw(",\"z\":");
        self.num(v[2]);
        self.buf.push(b'}');
    }

    fn xyzw(&mut self, q: [f64; 4]) {
        self.raw("{\"x\":");
        self.num(q[0]);
        self.raw(",\"y\":");
        self.num(q[1]);
        self.raw(",\"z\":");
        self.num(q[2]);
        self.raw(",\"w\":");
        self.num(q[3]);
        self.buf.push(b'}');
    }

    /// `{"position":{..},"orientation":{..}}`, appended.
    pub(super) fn pose(&mut self, pose: &Pose) {
        self.raw("{\"position\":");
        self.xyz(pose.position);
        self.raw(",\"orientation\":");
        self.xyzw(pose.orientation);
        self.buf.push(b'}');
    }

    pub(super) fn frame_transform(&mut self, ns: u64, pose: &Pose) {
        self.buf.push(b'{');
        self.timestamp(ns);
        self.raw(",\"parent_frame_id\":\"");
        self.raw(frames::WORLD);
        self.raw("\",\"child_frame_id\":\"");
        self.raw(frames::BASE_LINK);
        self.raw("\",\"translation\":");
        self.xyz(pose.position);
        self.raw(",\"rotation\":");
        self.xyzw(pose.orientation);
        self.buf.push(b'}');
    }

    pub(super) fn pose_in_frame(&mut self, ns: u64, pose: &Pose) {
        self.buf.push(b'{');
        self.timestamp(ns);
        self.raw(",\"frame_id\":\"");
        self.raw(frames::WORLD);
        self.raw("\",\"pose\":");
        self.pose(pose);
        self.buf.push(b'}');
    }

    /// `poses` is comma-separated pose JSON; `extra` is appended after it.
    pub(super) fn poses_in_frame(&mut self, ns: u64, poses: &[u8], extra: Option<Pose>) {
        self.buf.push(b'{');
        self.timestamp(ns);
        self.raw(",\"frame_id\":\"");
        self.raw(frames::WORLD);
        self.raw("\",\"poses\":[");
        self.buf.extend_from_slice(poses);
        if let Some(pose) = extra {
            if !poses.is_empty() {
                self.buf.push(b',');
            }
            self.pose(&pose);
        }
        self.raw("]}");
    }

    pub(super) fn state(&mut self, keys: &[String], order: &[usize], row: &Row) {
        for (key, &i) in keys.iter().zip(order) {
            let v = row[i];
            self.raw(key);
            self.num(v);
        }
        self.buf.push(b'}');
    }
}
