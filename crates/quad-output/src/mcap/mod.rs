//! The log as an MCAP recording that Foxglove opens and shows at once.
//!
//! Two encodings, chosen by [`McapOptions::encoding`] (a scenario's
//! `output.mcap_encoding`):
//!
//! - **protobuf** (the default, [`sdk`]): written by Foxglove's SDK (the
//!   `foxglove` crate), an MCAP sink on a context of the run's
//!   [`channels::Channels`]: the `foxglove.*` topics in the SDK's own
//!   message types and schemas, `/quadsim/state` as the message
//!   `quadsim.State` ([`state`]). The live view (quad-live) logs through
//!   the same channels.
//! - **json** ([`json_file`]): hand-formatted JSON under JSON schemas (the
//!   published `foxglove.*` ones and `quadsim.State`'s, [`state_schema`]),
//!   readable without a protobuf decoder, about 2.3 times the size.
//!
//! Both hold the same topics, messages and times:
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransform` | vehicle pose: `world` → `base_link`, one per row |
//! | `/reference/pose` | `foxglove.PoseInFrame` | reference position and attitude (`x_ref`.., `roll_ref`..), frame `world`, one per row |
//! | `/reference/path` | `foxglove.PosesInFrame` | the whole reference path, once, at the first row's time |
//! | `/path` | `foxglove.PosesInFrame` | the flown path so far, [`McapOptions::path_updates`] times over the run, the last at the last row |
//! | `/quadsim/state` | `quadsim.State` | every channel of the log's [`Layout`], in file order, one number field each, one per row |
//! | `/quadsim/vehicle` | `foxglove.SceneUpdate` (protobuf in both) | the vehicle in `base_link` (body, arms, rotor discs shaded by speed, thrust arrow) and the wind arrow ([`scene`]), at most [`SCENE_RATE`] per second of sim time and at the last row; written when [`McapOptions::vehicle`] is given |
//!
//! Every signal is plottable by message path, e.g. `/quadsim/state.z` or
//! `/tf.translation.z`. Message `log_time` and `publish_time` are the sim
//! time `t` in ns; header stamps are the same time as `{sec, nsec}`. Poses
//! convert roll, pitch and yaw to a quaternion with the Z-Y-X convention of
//! ARCHITECTURE.md: `R = Rz(ψ) Ry(θ) Rx(φ)`.
//!
//! Rows whose pose is not finite are left out of `/tf`, `/reference/pose`
//! and the paths, so Foxglove never receives an invalid transform.
//!
//! Path poses are decimated to at most [`McapOptions::max_path_poses`] (the
//! first and the last row are always kept), so the path messages stay small
//! however long the run.

use std::io::{BufWriter, Write};
use std::path::Path;

pub mod channels;
mod json;
pub mod json_file;
mod pose;
pub mod scene;
pub mod sdk;
pub mod state;
#[cfg(test)]
mod tests;

use super::OutputError;
use super::atomic::write_atomically;
use json::{Json, state_keys};
pub use json_file::write_json_to;
pub use pose::quaternion_zyx;
pub use quad_scenario::format::McapEncoding;
use quad_sim::channels::Layout;
use quad_sim::log::Log;
pub use sdk::write_protobuf_to;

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
    /// The messages' encoding; protobuf (through the SDK) by default.
    pub encoding: McapEncoding,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self {
            decimation: 1,
            max_path_poses: 2000,
            path_updates: 20,
            compression: Compression::None,
            vehicle: None,
            encoding: McapEncoding::Protobuf,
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

/// Writes `log` as MCAP to the file at `path`, atomically, in the
/// encoding of `options`.
///
/// # Errors
///
/// [`OutputError::Mcap`], [`OutputError::Foxglove`] or [`OutputError::Io`]
/// naming `path`.
pub fn write_with(path: &Path, log: &Log, options: &McapOptions) -> Result<(), OutputError> {
    write_atomically(path, |w| match options.encoding {
        McapEncoding::Json => write_json_to(w, log, options).map_err(|source| OutputError::Mcap {
            path: path.to_owned(),
            source,
        }),
        McapEncoding::Protobuf => {
            // The SDK's writer owns what it writes to: a second handle on
            // the (temporary) file, buffered; `w` holds nothing yet and
            // writes nothing after it.
            w.flush().map_err(|e| OutputError::io(path, e))?;
            let file = w
                .get_ref()
                .try_clone()
                .map_err(|e| OutputError::io(path, e))?;
            let out = write_protobuf_to(BufWriter::with_capacity(256 * 1024, file), log, options)
                .map_err(|source| OutputError::Foxglove {
                path: path.to_owned(),
                source,
            })?;
            out.into_inner()
                .map_err(|e| OutputError::io(path, e.into_error()))?;
            Ok(())
        }
    })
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

/// Sim time `t` (s) as whole nanoseconds (the messages' `log_time`);
/// negative or NaN times give 0.
pub fn time_ns(t: f64) -> u64 {
    // NOTE: `as` saturates: NaN and negative times map to 0, huge ones to u64::MAX.
    (t * 1e9).round() as u64
}
