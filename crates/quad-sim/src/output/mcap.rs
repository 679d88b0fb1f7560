//! The log as an MCAP recording that Foxglove opens and shows at once.
//!
//! All messages are JSON (`message_encoding = "json"`) under JSON schemas
//! (`schema encoding = "jsonschema"`). The `foxglove.*` schemas are the
//! published ones of the npm package `@foxglove/schemas` 2.1.0, embedded
//! byte for byte from `src/output/schemas/`.
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransform` | vehicle pose: `world` → `base_link`, one per row |
//! | `/reference/pose` | `foxglove.PoseInFrame` | reference position and attitude (`x_ref`.., `roll_ref`..), frame `world`, one per row |
//! | `/reference/path` | `foxglove.PosesInFrame` | the whole reference path, once, at the first row's time |
//! | `/path` | `foxglove.PosesInFrame` | the flown path so far, [`McapOptions::path_updates`] times over the run, the last at the last row |
//! | `/quadsim/state` | `quadsim.State` | every channel of the log's [`Layout`], in file order, as a JSON number field, one per row |
//!
//! Every signal is plottable by message path, e.g. `/quadsim/state.z` or
//! `/tf.translation.z`. Message `log_time` and `publish_time` are the sim
//! time `t` in ns; header stamps are the same time as `{sec, nsec}`. Poses
//! convert roll, pitch and yaw to a quaternion with the Z-Y-X convention of
//! ARCHITECTURE.md: `R = Rz(ψ) Ry(θ) Rx(φ)`.
//!
//! Non-finite values: JSON has no NaN or infinity. In `/quadsim/state` they
//! are written as `null` (which the `number` schema rejects, so a checker
//! flags them); rows whose pose is not finite are left out of `/tf`,
//! `/reference/pose` and the paths, so Foxglove never receives an invalid
//! transform.
//!
//! Path poses are decimated to at most [`McapOptions::max_path_poses`] (the
//! first and the last row are always kept), so the path messages stay small
//! however long the run.

use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::Path;

use ::mcap::records::MessageHeader;
use ::mcap::{McapError, WriteOptions, Writer};

use super::atomic::write_atomically;
use super::{OutputError, blocks};
use crate::channels::{
    Layout, PITCH, PITCH_REF, ROLL, ROLL_REF, T, X, X_REF, Y, Y_REF, YAW, YAW_REF, Z, Z_REF,
};
use crate::log::Log;

/// One logged row (row indices of [`crate::channels`]).
type Row = [f64];

/// Topic names.
pub mod topics {
    /// Vehicle pose, `foxglove.FrameTransform`, `world` → `base_link`.
    pub const TF: &str = "/tf";
    /// Reference pose, `foxglove.PoseInFrame`.
    pub const REFERENCE_POSE: &str = "/reference/pose";
    /// Flown path, `foxglove.PosesInFrame`.
    pub const PATH: &str = "/path";
    /// Reference path, `foxglove.PosesInFrame`.
    pub const REFERENCE_PATH: &str = "/reference/path";
    /// Every channel, `quadsim.State`.
    pub const STATE: &str = "/quadsim/state";
}

/// Frame names.
pub mod frames {
    /// The world frame W (z up), parent of every pose.
    pub const WORLD: &str = "world";
    /// The body frame B of the vehicle.
    pub const BASE_LINK: &str = "base_link";
}

/// The published Foxglove JSON schemas, as embedded in the file.
pub mod schemas {
    /// `foxglove.FrameTransform` (@foxglove/schemas 2.1.0).
    pub const FRAME_TRANSFORM: &str = include_str!("schemas/foxglove.FrameTransform.json");
    /// `foxglove.PoseInFrame` (@foxglove/schemas 2.1.0).
    pub const POSE_IN_FRAME: &str = include_str!("schemas/foxglove.PoseInFrame.json");
    /// `foxglove.PosesInFrame` (@foxglove/schemas 2.1.0).
    pub const POSES_IN_FRAME: &str = include_str!("schemas/foxglove.PosesInFrame.json");
}

/// Name of the schema of [`topics::STATE`].
pub const STATE_SCHEMA_NAME: &str = "quadsim.State";

/// Chunk compression of the MCAP file.
///
/// Measured for 10,000 rows (10 s at 1 kHz, full-precision values) on a
/// 2-vCPU 2.1 GHz Xeon VM: none 23.5 MB, LZ4 14.3 MB in about twice the
/// time, zstd 8.5 MB in about four times the time. Shortest round-trip
/// decimals are close to random digits, which is why LZ4 gains little.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Compression {
    /// No compression (the default): fastest to write.
    #[default]
    None,
    /// LZ4 frames: about 40% smaller, about twice the write time.
    Lz4,
    /// Zstandard: about 64% smaller, about four times the write time.
    Zstd,
}

/// What goes into the MCAP file.
#[derive(Clone, Debug, PartialEq)]
pub struct McapOptions {
    /// Write every `decimation`-th row (and the last) on the per-row topics
    /// `/tf`, `/reference/pose` and `/quadsim/state`; 1 writes every row.
    /// Values below 1 count as 1.
    pub decimation: usize,
    /// Most poses in one path message (at least 2); 2000 by default.
    pub max_path_poses: usize,
    /// Number of `/path` messages, evenly spread over the rows, the last at
    /// the last row; 20 by default. 0 writes no `/path`.
    pub path_updates: usize,
    /// Chunk compression; none by default.
    pub compression: Compression,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self {
            decimation: 1,
            max_path_poses: 2000,
            path_updates: 20,
            compression: Compression::None,
        }
    }
}

/// Writes `log` as MCAP to the file at `path` with the default
/// [`McapOptions`], atomically (see [`atomic`](super::atomic)).
///
/// # Errors
///
/// [`OutputError::Mcap`] or [`OutputError::Io`] naming `path`.
pub fn write(path: &Path, log: &Log) -> Result<(), OutputError> {
    write_with(path, log, &McapOptions::default())
}

/// Writes `log` as MCAP to the file at `path`, atomically.
///
/// # Errors
///
/// [`OutputError::Mcap`] or [`OutputError::Io`] naming `path`.
pub fn write_with(path: &Path, log: &Log, options: &McapOptions) -> Result<(), OutputError> {
    write_atomically(path, |w| {
        write_to(w, log, options).map_err(|source| OutputError::Mcap {
            path: path.to_owned(),
            source,
        })
    })
}

/// Writes `log` as a complete MCAP file (summary and footer included) to
/// `w`, which should be buffered.
///
/// # Errors
///
/// The MCAP writer's error, which wraps the errors of `w`.
pub fn write_to<W: Write + Seek>(w: W, log: &Log, options: &McapOptions) -> Result<(), McapError> {
    write_with_workers(w, log, options, blocks::workers())
}

fn write_with_workers<W: Write + Seek>(
    w: W,
    log: &Log,
    options: &McapOptions,
    workers: usize,
) -> Result<(), McapError> {
    let compression = match options.compression {
        Compression::None => None,
        Compression::Lz4 => Some(::mcap::Compression::Lz4),
        Compression::Zstd => Some(::mcap::Compression::Zstd),
    };
    let write_options = WriteOptions::new()
        .compression(compression)
        .library(concat!("quadsim ", env!("CARGO_PKG_VERSION")));
    let mut out = Writer::with_options(w, write_options)?;

    let no_metadata = BTreeMap::new();
    let tf_schema = out.add_schema(
        "foxglove.FrameTransform",
        "jsonschema",
        schemas::FRAME_TRANSFORM.as_bytes(),
    )?;
    let pose_schema = out.add_schema(
        "foxglove.PoseInFrame",
        "jsonschema",
        schemas::POSE_IN_FRAME.as_bytes(),
    )?;
    let poses_schema = out.add_schema(
        "foxglove.PosesInFrame",
        "jsonschema",
        schemas::POSES_IN_FRAME.as_bytes(),
    )?;
    let layout = *log.layout();
    let state_schema = out.add_schema(
        STATE_SCHEMA_NAME,
        "jsonschema",
        state_schema(&layout).as_bytes(),
    )?;
    let tf = out.add_channel(tf_schema, topics::TF, "json", &no_metadata)?;
    let ref_pose = out.add_channel(pose_schema, topics::REFERENCE_POSE, "json", &no_metadata)?;
    let ref_path = out.add_channel(poses_schema, topics::REFERENCE_PATH, "json", &no_metadata)?;
    let path = out.add_channel(poses_schema, topics::PATH, "json", &no_metadata)?;
    let state = out.add_channel(state_schema, topics::STATE, "json", &no_metadata)?;

    let rows: Vec<&Row> = log.rows().collect();
    let rows = rows.as_slice();
    let mut json = Json::with_capacity(64 * 1024);
    let mut seq = Sequences::default();

    // Path poses, decimated once; `/path` messages send growing prefixes.
    let flown = PathPoses::new(rows, FLOWN, options.max_path_poses);
    let reference = PathPoses::new(rows, REFERENCE, options.max_path_poses);
    let updates = path_update_rows(rows.len(), options.path_updates);
    let mut next_update = updates.iter().copied().peekable();

    if let Some(first) = rows.first() {
        let ns = time_ns(first[T]);
        json.buf.clear();
        json.poses_in_frame(ns, reference.all(), None);
        write_msg(&mut out, ref_path, &mut seq.ref_path, ns, &json.buf)?;
    }

    let keys = state_keys(&layout);
    let order: Vec<usize> = layout.file_order().collect();
    let decimation = options.decimation.max(1);
    let last = rows.len().saturating_sub(1);
    blocks::for_each_block(
        rows.len(),
        workers,
        || RowMessages::with_capacity(blocks::BLOCK_ROWS),
        |range, block: &mut RowMessages| {
            block.clear();
            for i in range {
                let row = rows[i];
                if i % decimation != 0 && i != last {
                    block.spans.push([(0, 0); 3]);
                    continue;
                }
                let ns = time_ns(row[T]);
                let json = &mut block.json;
                let mut span = |f: &mut dyn FnMut(&mut Json)| {
                    let start = json.buf.len();
                    f(json);
                    (start, json.buf.len())
                };
                let tf = match Pose::of(row, FLOWN) {
                    Some(pose) => span(&mut |j| j.frame_transform(ns, &pose)),
                    None => (0, 0),
                };
                let reference = match Pose::of(row, REFERENCE) {
                    Some(pose) => span(&mut |j| j.pose_in_frame(ns, &pose)),
                    None => (0, 0),
                };
                let state = span(&mut |j| j.state(&keys, &order, row));
                block.spans.push([tf, reference, state]);
            }
        },
        |range, block| {
            for (i, spans) in range.zip(&block.spans) {
                let ns = time_ns(rows[i][T]);
                let channels = [
                    (tf, &mut seq.tf),
                    (ref_pose, &mut seq.ref_pose),
                    (state, &mut seq.state),
                ];
                for (&(start, end), (channel, sequence)) in spans.iter().zip(channels) {
                    if end > start {
                        write_msg(&mut out, channel, sequence, ns, &block.json.buf[start..end])?;
                    }
                }
                if next_update.next_if_eq(&i).is_some() {
                    let current = Pose::of(rows[i], FLOWN).filter(|_| !flown.has(i));
                    json.buf.clear();
                    json.poses_in_frame(ns, flown.up_to(i), current);
                    write_msg(&mut out, path, &mut seq.path, ns, &json.buf)?;
                }
            }
            Ok::<(), McapError>(())
        },
    )?;
    out.finish()?;
    Ok(())
}

/// The per-row messages of a block of rows, formatted on a worker thread.
struct RowMessages {
    json: Json,
    /// Per row: byte ranges in `json` of its `/tf`, `/reference/pose` and
    /// `/quadsim/state` messages; an empty range for no message.
    spans: Vec<[(usize, usize); 3]>,
}

impl RowMessages {
    fn with_capacity(rows: usize) -> Self {
        Self {
            json: Json::with_capacity(rows * 2048),
            spans: Vec::with_capacity(rows),
        }
    }

    fn clear(&mut self) {
        self.json.buf.clear();
        self.spans.clear();
    }
}

/// The JSON schema of [`topics::STATE`]: an object with one `number`
/// property per channel of `layout` (in file order), its unit and meaning in
/// the description, all required.
pub fn state_schema(layout: &Layout) -> String {
    let properties: serde_json::Map<String, serde_json::Value> = layout
        .channels()
        .map(|c| {
            let doc = format!("{} [{}]", c.doc, c.unit);
            (
                c.name.to_owned(),
                serde_json::json!({ "type": "number", "description": doc }),
            )
        })
        .collect();
    let required: Vec<&str> = layout.names();
    let schema = serde_json::json!({
        "title": STATE_SCHEMA_NAME,
        "description": "One logged row of a quadsim run: every channel, SI units (see quad-sim's channels.rs). A non-finite value is written as null.",
        "type": "object",
        "properties": properties,
        "required": required,
    });
    serde_json::to_string_pretty(&schema).expect("a JSON value always serializes")
}

/// Sim time `t` (s) as whole nanoseconds; negative or NaN times give 0.
fn time_ns(t: f64) -> u64 {
    // NOTE: `as` saturates: NaN and negative times map to 0, huge ones to u64::MAX.
    (t * 1e9).round() as u64
}

fn write_msg<W: Write + Seek>(
    out: &mut Writer<W>,
    channel_id: u16,
    sequence: &mut u32,
    ns: u64,
    data: &[u8],
) -> Result<(), McapError> {
    let header = MessageHeader {
        channel_id,
        sequence: *sequence,
        log_time: ns,
        publish_time: ns,
    };
    *sequence = sequence.wrapping_add(1);
    out.write_to_known_channel(&header, data)
}

/// Per-channel message sequence numbers.
#[derive(Default)]
struct Sequences {
    tf: u32,
    ref_pose: u32,
    ref_path: u32,
    path: u32,
    state: u32,
}

/// The columns of a pose: position x, y, z and roll, pitch, yaw.
type PoseColumns = [usize; 6];
const FLOWN: PoseColumns = [X, Y, Z, ROLL, PITCH, YAW];
const REFERENCE: PoseColumns = [X_REF, Y_REF, Z_REF, ROLL_REF, PITCH_REF, YAW_REF];

/// A position (m) and an orientation quaternion `[x, y, z, w]` (body to
/// world).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose {
    position: [f64; 3],
    orientation: [f64; 4],
}

impl Pose {
    /// The pose in the columns `c` of `row`, if all six values are finite.
    fn of(row: &Row, c: PoseColumns) -> Option<Self> {
        let v = c.map(|i| row[i]);
        v.iter().all(|x| x.is_finite()).then(|| Self {
            position: [v[0], v[1], v[2]],
            orientation: quaternion_zyx(v[3], v[4], v[5]),
        })
    }
}

/// The unit quaternion `[x, y, z, w]` of `R = Rz(yaw) Ry(pitch) Rx(roll)`
/// (Z-Y-X, ARCHITECTURE.md), angles in rad: `q = qz(ψ) ⊗ qy(θ) ⊗ qx(φ)`.
pub fn quaternion_zyx(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let (sr, cr) = (0.5 * roll).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sy, cy) = (0.5 * yaw).sin_cos();
    [
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ]
}

/// Decimated path poses, formatted once as comma-separated JSON.
struct PathPoses {
    /// Row index of each kept pose, increasing.
    rows: Vec<usize>,
    /// Byte offset of the end of each pose in `json`.
    ends: Vec<usize>,
    json: Vec<u8>,
}

impl PathPoses {
    fn new(rows: &[&Row], columns: PoseColumns, max_poses: usize) -> Self {
        let valid: Vec<usize> = (0..rows.len())
            .filter(|&i| Pose::of(rows[i], columns).is_some())
            .collect();
        let kept = decimate(&valid, max_poses);
        let mut json = Json::with_capacity(kept.len() * 160);
        let mut ends = Vec::with_capacity(kept.len());
        for (k, &i) in kept.iter().enumerate() {
            if k > 0 {
                json.buf.push(b',');
            }
            let pose = Pose::of(rows[i], columns).expect("kept rows are valid");
            json.pose(&pose);
            ends.push(json.buf.len());
        }
        Self {
            rows: kept,
            ends,
            json: json.buf,
        }
    }

    /// Every pose, as JSON.
    fn all(&self) -> &[u8] {
        &self.json
    }

    /// The poses of rows up to `row`, as JSON.
    fn up_to(&self, row: usize) -> &[u8] {
        let n = self.rows.partition_point(|&r| r <= row);
        if n == 0 {
            &[]
        } else {
            &self.json[..self.ends[n - 1]]
        }
    }

    /// Whether the pose of `row` is kept.
    fn has(&self, row: usize) -> bool {
        self.rows.binary_search(&row).is_ok()
    }
}

/// At most `max` (at least 2) elements of `items`, evenly strided, keeping
/// the first and the last.
fn decimate(items: &[usize], max: usize) -> Vec<usize> {
    let max = max.max(2);
    if items.len() <= max {
        return items.to_vec();
    }
    let stride = (items.len() - 1).div_ceil(max - 1);
    let mut kept: Vec<usize> = items.iter().copied().step_by(stride).collect();
    if kept.last() != items.last() {
        kept.push(items[items.len() - 1]);
    }
    kept
}

/// Row indices of the `updates` `/path` messages for `n` rows, evenly spread,
/// increasing, the last being the last row.
fn path_update_rows(n: usize, updates: usize) -> Vec<usize> {
    if n == 0 || updates == 0 {
        return Vec::new();
    }
    let mut rows: Vec<usize> = (1..=updates)
        .map(|k| (k * (n - 1)).div_ceil(updates))
        .collect();
    rows.dedup();
    rows
}

/// `"name":` keys of the state object, in file order, with the separators:
/// `{"t":`, `,"x":`, ...
fn state_keys(layout: &Layout) -> Vec<String> {
    layout
        .channels()
        .enumerate()
        .map(|(i, c)| format!("{}\"{}\":", if i == 0 { '{' } else { ',' }, c.name))
        .collect()
}

/// A reused buffer in which messages are formatted by hand (serde_json per
/// message would be several times slower). Every method appends.
struct Json {
    buf: Vec<u8>,
    num: zmij::Buffer,
}

impl Json {
    fn with_capacity(capacity: usize) -> Self {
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
    fn pose(&mut self, pose: &Pose) {
        self.raw("{\"position\":");
        self.xyz(pose.position);
        self.raw(",\"orientation\":");
        self.xyzw(pose.orientation);
        self.buf.push(b'}');
    }

    fn frame_transform(&mut self, ns: u64, pose: &Pose) {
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

    fn pose_in_frame(&mut self, ns: u64, pose: &Pose) {
        self.buf.push(b'{');
        self.timestamp(ns);
        self.raw(",\"frame_id\":\"");
        self.raw(frames::WORLD);
        self.raw("\",\"pose\":");
        self.pose(pose);
        self.buf.push(b'}');
    }

    /// `poses` is comma-separated pose JSON; `extra` is appended after it.
    fn poses_in_frame(&mut self, ns: u64, poses: &[u8], extra: Option<Pose>) {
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

    fn state(&mut self, keys: &[String], order: &[usize], row: &Row) {
        for (key, &i) in keys.iter().zip(order) {
            let v = row[i];
            self.raw(key);
            self.num(v);
        }
        self.buf.push(b'}');
    }
}

#[cfg(test)]
mod tests {
    //! The file reads back with the `mcap` reader: the topics, schemas and
    //! message counts are as documented, and the JSON carries the logged
    //! values bit for bit.

    use std::collections::HashMap;
    use std::io::Cursor;

    use super::*;
    use crate::channels::{CORE_COUNT, Channel, STATUS, U1, VZ};

    const TELEMETRY: [Channel; 2] = [
        Channel::new("s_a", "m/s", "first telemetry channel"),
        Channel::new("s_b", "1", "second telemetry channel"),
    ];
    const COUNT: usize = CORE_COUNT + 2;

    /// A helical flight at 1 kHz: every channel a distinct function of time,
    /// two telemetry channels.
    pub(crate) fn helix_log(n: usize) -> Log {
        let mut log = Log::with_capacity(Layout::new(&TELEMETRY), n);
        for k in 0..n {
            let t = k as f64 * 1e-3;
            let mut row = [0.0; COUNT];
            for (i, v) in row.iter_mut().enumerate() {
                *v = (i as f64 * 0.37 + t).sin() * (1.0 + i as f64);
            }
            row[T] = t;
            row[X] = t.cos();
            row[Y] = t.sin();
            row[Z] = 0.5 * t;
            row[ROLL] = 0.1 * (3.0 * t).sin();
            row[PITCH] = -0.2 * (2.0 * t).cos();
            row[YAW] = wrap(t);
            row[X_REF] = 1.0;
            row[Y_REF] = 0.0;
            row[Z_REF] = 2.0;
            row[ROLL_REF] = 0.0;
            row[PITCH_REF] = 0.0;
            row[YAW_REF] = 0.5;
            row[STATUS] = (k % 4) as f64;
            log.push(&row);
        }
        log
    }

    fn wrap(a: f64) -> f64 {
        crate::metrics::wrap_angle(a)
    }

    fn to_bytes(log: &Log, options: &McapOptions) -> Vec<u8> {
        let mut cursor = Cursor::new(Vec::new());
        write_to(&mut cursor, log, options).unwrap();
        cursor.into_inner()
    }

    /// Messages per topic, decoded as JSON, with their log times.
    fn read_back(bytes: &[u8]) -> HashMap<String, Vec<(u64, serde_json::Value)>> {
        let mut topics: HashMap<String, Vec<(u64, serde_json::Value)>> = HashMap::new();
        for message in ::mcap::MessageStream::new(bytes).unwrap() {
            let message = message.unwrap();
            assert_eq!(message.channel.message_encoding, "json");
            let schema = message.channel.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, "jsonschema");
            let value = serde_json::from_slice(&message.data).unwrap();
            topics
                .entry(message.channel.topic.clone())
                .or_default()
                .push((message.log_time, value));
        }
        topics
    }

    fn rotation_zyx(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
        let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
        let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
        let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| {
            let mut c = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
                }
            }
            c
        };
        mul(mul(rz, ry), rx)
    }

    fn rotation_of_quaternion([x, y, z, w]: [f64; 4]) -> [[f64; 3]; 3] {
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - z * w),
                2.0 * (x * z + y * w),
            ],
            [
                2.0 * (x * y + z * w),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - x * w),
            ],
            [
                2.0 * (x * z - y * w),
                2.0 * (y * z + x * w),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    #[test]
    fn quaternion_is_the_zyx_rotation() {
        for &(r, p, y) in &[
            (0.3, -0.2, 2.5),
            (-1.2, 1.4, -3.0),
            (3.1, -0.7, 0.1),
            (0.0, 0.0, 0.0),
        ] {
            let q = quaternion_zyx(r, p, y);
            assert!((q.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-15);
            let a = rotation_of_quaternion(q);
            let b = rotation_zyx(r, p, y);
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (a[i][j] - b[i][j]).abs() < 1e-14,
                        "{r} {p} {y}: {a:?} vs {b:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn topics_and_message_counts() {
        let log = helix_log(1000);
        let topics = read_back(&to_bytes(&log, &McapOptions::default()));
        let count = |t: &str| topics.get(t).map_or(0, Vec::len);
        assert_eq!(count(topics::TF), 1000);
        assert_eq!(count(topics::REFERENCE_POSE), 1000);
        assert_eq!(count(topics::STATE), 1000);
        assert_eq!(count(topics::REFERENCE_PATH), 1);
        assert_eq!(count(topics::PATH), 20);
        assert_eq!(topics.len(), 5);
    }

    #[test]
    fn schemas_are_the_embedded_ones() {
        let bytes = to_bytes(&helix_log(10), &McapOptions::default());
        let summary = ::mcap::Summary::read(&bytes).unwrap().unwrap();
        let mut by_name: HashMap<String, Vec<u8>> = HashMap::new();
        for schema in summary.schemas.values() {
            by_name.insert(schema.name.clone(), schema.data.to_vec());
        }
        assert_eq!(
            by_name["foxglove.FrameTransform"],
            schemas::FRAME_TRANSFORM.as_bytes()
        );
        assert_eq!(
            by_name["foxglove.PoseInFrame"],
            schemas::POSE_IN_FRAME.as_bytes()
        );
        assert_eq!(
            by_name["foxglove.PosesInFrame"],
            schemas::POSES_IN_FRAME.as_bytes()
        );
        let state: serde_json::Value = serde_json::from_slice(&by_name[STATE_SCHEMA_NAME]).unwrap();
        assert_eq!(state["properties"].as_object().unwrap().len(), COUNT);
        assert_eq!(state["properties"]["z"]["type"], "number");
        let stats = summary.stats.unwrap();
        // 10 rows: 3 per row, the reference path, and `/path` at rows 1..=9.
        assert_eq!(stats.message_count, 10 * 3 + 1 + 9);
        assert_eq!(stats.message_end_time, 9_000_000);
    }

    #[test]
    fn state_message_carries_every_channel_bit_for_bit() {
        let log = helix_log(300);
        let topics = read_back(&to_bytes(&log, &McapOptions::default()));
        let states = &topics[topics::STATE];
        for (k, (time, value)) in states.iter().enumerate() {
            let row = log.row(k).unwrap();
            assert_eq!(*time, (row[T] * 1e9).round() as u64);
            let object = value.as_object().unwrap();
            assert_eq!(object.len(), COUNT);
            // Every field of the layout, bit for bit.
            for (c, logged) in row.iter().enumerate() {
                let channel = log.layout().channel(c);
                let v = object[channel.name].as_f64().unwrap();
                assert_eq!(v.to_bits(), logged.to_bits(), "{} at row {k}", channel.name);
            }
        }
        // The schema lists the fields in file order.
        let schema: serde_json::Value = serde_json::from_str(&state_schema(log.layout())).unwrap();
        let required: Vec<&str> = schema["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert_eq!(required, log.layout().names());
        let (_, sample) = &states[123];
        assert_eq!(sample["vz"].as_f64(), Some(log.row(123).unwrap()[VZ]));
        assert_eq!(sample["u1"].as_f64(), Some(log.row(123).unwrap()[U1]));
    }

    #[test]
    fn transform_is_the_vehicle_pose() {
        let log = helix_log(500);
        let topics = read_back(&to_bytes(&log, &McapOptions::default()));
        let (time, tf) = &topics[topics::TF][250];
        let row = log.row(250).unwrap();
        assert_eq!(*time, 250_000_000);
        assert_eq!(tf["timestamp"]["sec"], 0);
        assert_eq!(tf["timestamp"]["nsec"], 250_000_000);
        assert_eq!(tf["parent_frame_id"], "world");
        assert_eq!(tf["child_frame_id"], "base_link");
        assert_eq!(tf["translation"]["x"].as_f64(), Some(row[X]));
        assert_eq!(tf["translation"]["z"].as_f64(), Some(row[Z]));
        let q = ["x", "y", "z", "w"].map(|k| tf["rotation"][k].as_f64().unwrap());
        assert_eq!(q, quaternion_zyx(row[ROLL], row[PITCH], row[YAW]));

        let (_, reference) = &topics[topics::REFERENCE_POSE][250];
        assert_eq!(reference["frame_id"], "world");
        assert_eq!(reference["pose"]["position"]["z"].as_f64(), Some(2.0));
        let q = ["x", "y", "z", "w"].map(|k| reference["pose"]["orientation"][k].as_f64().unwrap());
        assert_eq!(q, quaternion_zyx(0.0, 0.0, 0.5));
    }

    #[test]
    fn paths_are_decimated_and_grow_to_the_last_row() {
        let log = helix_log(10_000);
        let options = McapOptions {
            max_path_poses: 2000,
            path_updates: 20,
            ..McapOptions::default()
        };
        let topics = read_back(&to_bytes(&log, &options));
        let paths = &topics[topics::PATH];
        assert_eq!(paths.len(), 20);
        let lens: Vec<usize> = paths
            .iter()
            .map(|(_, p)| p["poses"].as_array().unwrap().len())
            .collect();
        assert!(lens.windows(2).all(|w| w[0] < w[1]), "{lens:?}");
        assert!(*lens.last().unwrap() <= 2000, "{lens:?}");
        let (time, last) = paths.last().unwrap();
        assert_eq!(*time, 9_999_000_000);
        let end = &last["poses"].as_array().unwrap().last().unwrap()["position"];
        assert_eq!(end["z"].as_f64(), Some(log.row(9_999).unwrap()[Z]));

        let reference = &topics[topics::REFERENCE_PATH];
        assert_eq!(reference.len(), 1);
        assert_eq!(reference[0].0, 0);
        assert!(reference[0].1["poses"].as_array().unwrap().len() <= 2000);
    }

    #[test]
    fn non_finite_values_never_reach_the_pose_topics() {
        let mut log = helix_log(100);
        let mut rows: Vec<Vec<f64>> = log.rows().map(<[f64]>::to_vec).collect();
        rows[40][X] = f64::NAN;
        rows[41][YAW_REF] = f64::INFINITY;
        log = Log::with_capacity(*log.layout(), rows.len());
        rows.iter().for_each(|r| log.push(r));
        let topics = read_back(&to_bytes(&log, &McapOptions::default()));
        assert_eq!(topics[topics::TF].len(), 99);
        assert_eq!(topics[topics::REFERENCE_POSE].len(), 99);
        assert_eq!(topics[topics::STATE].len(), 100);
        assert!(topics[topics::STATE][40].1["x"].is_null());
    }

    #[test]
    fn decimation_and_compression_options() {
        let log = helix_log(1000);
        for compression in [Compression::None, Compression::Lz4, Compression::Zstd] {
            let options = McapOptions {
                decimation: 10,
                compression,
                ..McapOptions::default()
            };
            let topics = read_back(&to_bytes(&log, &options));
            // Rows 0, 10, ..., 990 and the last row, 999.
            assert_eq!(topics[topics::TF].len(), 101, "{compression:?}");
            assert_eq!(topics[topics::STATE].len(), 101);
        }
    }

    #[test]
    fn output_does_not_depend_on_the_thread_count() {
        let log = helix_log(3000);
        let options = McapOptions::default();
        let mut serial = Cursor::new(Vec::new());
        write_with_workers(&mut serial, &log, &options, 1).unwrap();
        let mut parallel = Cursor::new(Vec::new());
        write_with_workers(&mut parallel, &log, &options, 3).unwrap();
        assert!(serial.into_inner() == parallel.into_inner());
    }

    #[test]
    fn empty_log_is_a_valid_file() {
        let empty = Log::with_capacity(Layout::new(&TELEMETRY), 0);
        let topics = read_back(&to_bytes(&empty, &McapOptions::default()));
        assert!(topics.is_empty());
    }

    #[test]
    fn decimation_keeps_first_and_last_within_the_limit() {
        for n in [0, 1, 2, 5, 1999, 2000, 2001, 4000, 10_001] {
            let items: Vec<usize> = (0..n).collect();
            let kept = decimate(&items, 2000);
            assert!(kept.len() <= 2000, "{n}");
            assert_eq!(kept.first(), items.first());
            assert_eq!(kept.last(), items.last());
        }
        assert_eq!(path_update_rows(1, 20), [0]);
        assert_eq!(path_update_rows(5, 2), [2, 4]);
        assert_eq!(*path_update_rows(10_000, 20).last().unwrap(), 9_999);
    }

    #[test]
    fn write_to_path_is_readable() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.mcap");
        write(&path, &helix_log(50)).unwrap();
        let topics = read_back(&std::fs::read(&path).unwrap());
        assert_eq!(topics[topics::STATE].len(), 50);
    }
}
