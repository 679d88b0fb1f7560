//! `run.mcap` in JSON (`output.mcap_encoding = "json"`): every message but
//! the scene's is JSON (`message_encoding = "json"`) under a JSON schema
//! (`schema encoding = "jsonschema"`), formatted by hand (`super::json`)
//! in blocks of rows on worker threads; the scene is the SDK's protobuf.
//! The `foxglove.*` schemas are the published ones of the npm package
//! `@foxglove/schemas` 2.1.0, embedded byte for byte from `schemas/`.
//!
//! Non-finite values: JSON has no NaN or infinity. In `/quadsim/state` they
//! are written as `null` (which the `number` schema rejects, so a checker
//! flags them).

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use ::mcap::records::MessageHeader;
use ::mcap::{McapError, WriteOptions, Writer};

use super::json::{Json, state_keys};
use super::pose::{FLOWN, PathPoses, Pose, REFERENCE, Row, path_update_rows};
use super::{
    Compression, McapOptions, SCENE_RATE, STATE_SCHEMA_NAME, scene, schemas, state_schema, time_ns,
    topics,
};
use crate::blocks;
use quad_sim::channels::T;
use quad_sim::log::Log;

/// Writes `log` as a complete MCAP file (summary and footer included) to
/// `w`, which should be buffered.
///
/// # Errors
///
/// The MCAP writer's error, which wraps the errors of `w`.
pub fn write_json_to<W: Write + Seek>(
    w: W,
    log: &Log,
    options: &McapOptions,
) -> Result<(), McapError> {
    write_with_workers(w, log, options, blocks::workers())
}

pub(super) fn write_with_workers<W: Write + Seek>(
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
