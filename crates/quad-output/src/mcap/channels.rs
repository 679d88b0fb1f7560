//! The SDK channels of a run, on a `foxglove::Context`: the topics of the
//! file in Foxglove's own message types (protobuf, schemas from the SDK)
//! and `quadsim.State` in protobuf under the schema of [`super::state`].
//! The file (`run.mcap`, an MCAP sink on the context, [`super::sdk`]) and
//! the live view (quad-live, a WebSocket server on its own context) log
//! through this one set of channels, so both carry the same messages.

use std::sync::Arc;

use foxglove::messages::{
    FrameTransform, Pose, PoseInFrame, PosesInFrame, Quaternion, SceneUpdate, Timestamp, Vector3,
};
use foxglove::{Channel, Context, FoxgloveError, PartialMetadata, RawChannel};

use super::pose::{FLOWN, PoseColumns, REFERENCE};
use super::scene::{Geometry, scene};
use super::state::{StateProto, state_schema_protobuf};
use super::{frames, quaternion_zyx, topics};
use quad_sim::channels::Layout;

/// `{sec, nsec}` of sim time `ns`.
pub fn stamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// The pose in the columns `c` of `row`, if all six values are finite.
fn pose_in(row: &[f64], c: PoseColumns) -> Option<Pose> {
    let v = c.map(|i| row[i]);
    v.iter().all(|x| x.is_finite()).then(|| {
        let q = quaternion_zyx(v[3], v[4], v[5]);
        Pose {
            position: Some(Vector3 {
                x: v[0],
                y: v[1],
                z: v[2],
            }),
            orientation: Some(Quaternion {
                x: q[0],
                y: q[1],
                z: q[2],
                w: q[3],
            }),
        }
    })
}

/// The vehicle's pose in `row` (position, Z-Y-X attitude), if finite.
pub fn flown_pose(row: &[f64]) -> Option<Pose> {
    pose_in(row, FLOWN)
}

/// The reference pose in `row`, if finite.
pub fn reference_pose(row: &[f64]) -> Option<Pose> {
    pose_in(row, REFERENCE)
}

/// The channels of a run's topics on one context.
pub struct Channels {
    tf: Channel<FrameTransform>,
    reference_pose: Channel<PoseInFrame>,
    reference_path: Channel<PosesInFrame>,
    path: Channel<PosesInFrame>,
    scene: Channel<SceneUpdate>,
    state: Arc<RawChannel>,
    state_proto: StateProto,
}

impl Channels {
    /// The channels of rows of `layout` on `context`.
    ///
    /// # Errors
    ///
    /// [`FoxgloveError::ValueError`] when a channel's name is not a
    /// protobuf field name; the SDK's error when a channel cannot be made.
    pub fn new(context: &Arc<Context>, layout: &Layout) -> Result<Self, FoxgloveError> {
        let schema =
            state_schema_protobuf(layout).map_err(|e| FoxgloveError::ValueError(e.to_string()))?;
        let state = context
            .channel_builder(topics::STATE)
            .message_encoding("protobuf")
            .schema(schema)
            .build_raw()?;
        Ok(Self {
            tf: context.channel_builder(topics::TF).build(),
            reference_pose: context.channel_builder(topics::REFERENCE_POSE).build(),
            reference_path: context.channel_builder(topics::REFERENCE_PATH).build(),
            path: context.channel_builder(topics::PATH).build(),
            scene: context.channel_builder(topics::SCENE).build(),
            state,
            state_proto: StateProto::new(layout),
        })
    }

    /// `/tf` of `row` at `ns` (none when its pose is not finite).
    pub fn log_transform(&self, ns: u64, row: &[f64]) {
        if let Some(p) = flown_pose(row) {
            self.tf.log_with_meta(
                &FrameTransform {
                    timestamp: Some(stamp(ns)),
                    parent_frame_id: frames::WORLD.into(),
                    child_frame_id: frames::BASE_LINK.into(),
                    translation: p.position,
                    rotation: p.orientation,
                },
                PartialMetadata::with_log_time(ns),
            );
        }
    }

    /// `/reference/pose` of `row` at `ns` (none when not finite).
    pub fn log_reference_pose(&self, ns: u64, row: &[f64]) {
        if let Some(p) = reference_pose(row) {
            self.reference_pose.log_with_meta(
                &PoseInFrame {
                    timestamp: Some(stamp(ns)),
                    frame_id: frames::WORLD.into(),
                    pose: Some(p),
                },
                PartialMetadata::with_log_time(ns),
            );
        }
    }

    /// `/quadsim/state` of `row` at `ns`.
    pub fn log_state(&mut self, ns: u64, row: &[f64]) {
        let data = self.state_proto.encode(row);
        self.state
            .log_with_meta(data, PartialMetadata::with_log_time(ns));
    }

    /// `/quadsim/vehicle` of `row` at `ns`, the vehicle drawn with
    /// `geometry`.
    pub fn log_scene(&self, ns: u64, row: &[f64], geometry: &Geometry) {
        self.scene.log_with_meta(
            &scene(ns, row, geometry),
            PartialMetadata::with_log_time(ns),
        );
    }

    /// `/path` (the flown path so far, `poses`) at `ns`.
    pub fn log_path(&self, ns: u64, poses: Vec<Pose>) {
        log_poses(&self.path, ns, poses);
    }

    /// `/reference/path` at `ns`.
    pub fn log_reference_path(&self, ns: u64, poses: Vec<Pose>) {
        log_poses(&self.reference_path, ns, poses);
    }
}

fn log_poses(channel: &Channel<PosesInFrame>, ns: u64, poses: Vec<Pose>) {
    channel.log_with_meta(
        &PosesInFrame {
            timestamp: Some(stamp(ns)),
            frame_id: frames::WORLD.into(),
            poses,
        },
        PartialMetadata::with_log_time(ns),
    );
}
