//! The log as an MCAP recording that Foxglove opens and shows at once.
//!
//! All messages but the scene's are JSON (`message_encoding = "json"`)
//! under JSON schemas (`schema encoding = "jsonschema"`); the scene is
//! protobuf under the schema of Foxglove's SDK (the `foxglove` crate). The `foxglove.*` schemas are the
//! published ones of the npm package `@foxglove/schemas` 2.1.0, embedded
//! byte for byte from `src/output/mcap/schemas/`.
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransform` | vehicle pose: `world` → `base_link`, one per row |
//! | `/reference/pose` | `foxglove.PoseInFrame` | reference position and attitude (`x_ref`.., `roll_ref`..), frame `world`, one per row |
//! | `/reference/path` | `foxglove.PosesInFrame` | the whole reference path, once, at the first row's time |
//! | `/path` | `foxglove.PosesInFrame` | the flown path so far, [`McapOptions::path_updates`] times over the run, the last at the last row |
//! | `/quadsim/state` | `quadsim.State` | every channel of the log's [`Layout`], in file order, as a JSON number field, one per row |
//! | `/quadsim/vehicle` | `foxglove.SceneUpdate` (protobuf) | the vehicle in `base_link` (body, arms, rotor discs shaded by speed, thrust arrow) and the wind arrow ([`scene`]), at most [`SCENE_RATE`] per second of sim time and at the last row; written when [`McapOptions::vehicle`] is given |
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

mod json;
mod pose;
pub mod scene;
#[cfg(test)]
mod tests;

use super::atomic::write_atomically;
use super::{OutputError, blocks};
use json::{Json, state_keys};
pub use pose::quaternion_zyx;
use pose::{FLOWN, PathPoses, Pose, REFERENCE, Row, path_update_rows};
use quad_sim::channels::{Layout, T};
use quad_sim::log::Log;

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
    /// The vehicle and the wind, `foxglove.SceneUpdate`.
    pub const SCENE: &str = "/quadsim/vehicle";
}

/// Most scene messages per second of sim time in a file (the live view
/// sends one per row).
pub const SCENE_RATE: f64 = 20.0;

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
    /// The vehicle to draw on [`topics::SCENE`]; none by default (no scene
    /// topic). `quad_output::write` gives the plan's.
    pub vehicle: Option<scene::Geometry>,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self {
            decimation: 1,
            max_path_poses: 2000,
            path_updates: 20,
            compression: Compression::None,
            vehicle: None,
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
    let scene = match options.vehicle {
        Some(geometry) => {
            use foxglove::Encode;
            let schema =
                foxglove::messages::SceneUpdate::get_schema().expect("the SDK's types have one");
            let id = out.add_schema(&schema.name, &schema.encoding, &schema.data)?;
            let encoding = foxglove::messages::SceneUpdate::get_message_encoding();
            let channel = out.add_channel(id, topics::SCENE, &encoding, &no_metadata)?;
            Some((channel, geometry, Vec::<u8>::with_capacity(2048)))
        }
        None => None,
    };
    let mut scene = scene;
    let mut scene_slot: Option<f64> = None;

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
                if let Some((channel, geometry, buf)) = &mut scene {
                    // At most SCENE_RATE a second: the first row of each slot, and the last.
                    let slot = (rows[i][T] * SCENE_RATE).floor();
                    let written = i % decimation == 0 || i == last;
                    if written && (scene_slot.is_none_or(|s| slot > s) || i == last) {
                        scene_slot = Some(slot);
                        use foxglove::Encode;
                        buf.clear();
                        scene::scene(ns, rows[i], geometry)
                            .encode(buf)
                            .expect("a Vec grows");
                        write_msg(&mut out, *channel, &mut seq.scene, ns, buf)?;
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

/// The [`topics::STATE`] message of a row, as this file writes it (the
/// live view, quad-live, sends the same bytes): one JSON object with every
/// channel of the layout in file order.
pub struct StateJson {
    keys: Vec<String>,
    order: Vec<usize>,
    json: Json,
}

impl StateJson {
    /// The encoder of rows of `layout`.
    pub fn new(layout: &Layout) -> Self {
        Self {
            keys: state_keys(layout),
            order: layout.file_order().collect(),
            json: Json::with_capacity(4096),
        }
    }

    /// The message of `row` (`layout.width()` values in row-index order).
    pub fn encode(&mut self, row: &[f64]) -> &[u8] {
        self.json.buf.clear();
        self.json.state(&self.keys, &self.order, row);
        &self.json.buf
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
    scene: u32,
}
