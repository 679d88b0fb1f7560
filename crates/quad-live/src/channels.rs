//! The live view's channels and the messages of a row on each: the same
//! topics and message paths as the MCAP file (quad-output), the poses and
//! the scene in Foxglove's own types (protobuf, from the SDK), the state as
//! the file's JSON under the file's schema.

use std::sync::Arc;

use foxglove::messages::{
    FrameTransform, Pose, PoseInFrame, PosesInFrame, Quaternion, Timestamp, Vector3,
};
use foxglove::{Channel, Context, PartialMetadata, RawChannel, Schema};
use quad_output::mcap::{
    STATE_SCHEMA_NAME, StateJson, frames, quaternion_zyx, state_schema, topics,
};
use quad_sim::channels::{
    Layout, PITCH, PITCH_REF, ROLL, ROLL_REF, T, X, X_REF, Y, Y_REF, YAW, YAW_REF, Z, Z_REF,
};

use quad_output::mcap::scene::{Geometry, scene};

pub use quad_output::mcap::topics::SCENE;

/// Every topic the live view serves.
pub const TOPICS: [&str; 6] = [
    topics::TF,
    topics::REFERENCE_POSE,
    topics::REFERENCE_PATH,
    topics::PATH,
    topics::STATE,
    SCENE,
];

/// Most poses in a path message: older ones are thinned out, every other
/// one dropped, when the path reaches it.
const MAX_PATH_POSES: usize = 2000;

/// A path's poses, thinned to at most [`MAX_PATH_POSES`] as it grows.
#[derive(Default)]
struct Path {
    poses: Vec<Pose>,
    /// Every `stride`-th offered pose is kept.
    stride: usize,
    offered: usize,
}

impl Path {
    fn push(&mut self, pose: Pose) {
        self.stride = self.stride.max(1);
        if self.offered % self.stride == 0 {
            if self.poses.len() == MAX_PATH_POSES {
                let mut k = 0;
                self.poses.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.stride *= 2;
            }
            self.poses.push(pose);
        }
        self.offered += 1;
    }
}

/// The channels of one live view, on their own context, and what they
/// have sent.
pub struct Channels {
    tf: Channel<FrameTransform>,
    reference_pose: Channel<PoseInFrame>,
    reference_path: Channel<PosesInFrame>,
    path: Channel<PosesInFrame>,
    scene: Channel<foxglove::messages::SceneUpdate>,
    state: Arc<RawChannel>,
    state_json: StateJson,
    geometry: Geometry,
    flown: Path,
    reference: Path,
    /// The last row sent.
    last: Vec<f64>,
}

/// Seconds of sim time between two path messages.
const PATH_PERIOD: f64 = 0.5;

fn stamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// Sim time `t` (s) as whole nanoseconds, as the MCAP file has it.
pub fn time_ns(t: f64) -> u64 {
    // NOTE: `as` saturates: NaN and negative times map to 0.
    (t * 1e9).round() as u64
}

fn pose_of(row: &[f64], c: [usize; 6]) -> Option<Pose> {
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

const FLOWN: [usize; 6] = [X, Y, Z, ROLL, PITCH, YAW];
const REFERENCE: [usize; 6] = [X_REF, Y_REF, Z_REF, ROLL_REF, PITCH_REF, YAW_REF];

impl Channels {
    /// The channels of rows of `layout` on `context`, the vehicle drawn
    /// with `geometry`.
    ///
    /// # Errors
    ///
    /// The SDK's, when a channel cannot be made.
    pub fn new(
        context: &Arc<Context>,
        layout: &Layout,
        geometry: Geometry,
    ) -> Result<Self, foxglove::FoxgloveError> {
        let schema = Schema::new(
            STATE_SCHEMA_NAME,
            "jsonschema",
            state_schema(layout).into_bytes(),
        );
        let state = context
            .channel_builder(topics::STATE)
            .message_encoding("json")
            .schema(schema)
            .build_raw()?;
        Ok(Self {
            tf: context.channel_builder(topics::TF).build(),
            reference_pose: context.channel_builder(topics::REFERENCE_POSE).build(),
            reference_path: context.channel_builder(topics::REFERENCE_PATH).build(),
            path: context.channel_builder(topics::PATH).build(),
            scene: context.channel_builder(SCENE).build(),
            state,
            state_json: StateJson::new(layout),
            geometry,
            flown: Path::default(),
            reference: Path::default(),
            last: Vec::new(),
        })
    }

    /// Sends the messages of `row`; the paths every 0.5 s of sim
    /// time (`last_path`: the time of the last ones, updated).
    pub fn publish(&mut self, row: &[f64], last_path: &mut Option<f64>) {
        let t = row[T];
        if let Some(p) = pose_of(row, FLOWN) {
            self.flown.push(p);
        }
        if let Some(p) = pose_of(row, REFERENCE) {
            self.reference.push(p);
        }
        self.send_row(row);
        self.last.clear();
        self.last.extend_from_slice(row);
        if last_path.is_none_or(|last| t - last >= PATH_PERIOD) {
            self.publish_paths(time_ns(t));
            *last_path = Some(t);
        }
    }

    /// Sends the paths at the last row's time (the end of the run).
    pub fn finish_paths(&self) {
        if let Some(&t) = self.last.get(T) {
            self.publish_paths(time_ns(t));
        }
    }

    /// Sends the last row's messages and the whole paths again (a viewer
    /// connected after the end sees the run's last state).
    pub fn publish_last(&mut self) {
        if self.last.is_empty() {
            return;
        }
        let last = std::mem::take(&mut self.last);
        self.send_row(&last);
        self.last = last;
        self.finish_paths();
    }

    /// The per-row messages of `row`: `/tf`, `/reference/pose`, the scene
    /// and the state.
    fn send_row(&mut self, row: &[f64]) {
        let ns = time_ns(row[T]);
        let meta = PartialMetadata::with_log_time(ns);
        if let Some(p) = pose_of(row, FLOWN) {
            self.tf.log_with_meta(
                &FrameTransform {
                    timestamp: Some(stamp(ns)),
                    parent_frame_id: frames::WORLD.into(),
                    child_frame_id: frames::BASE_LINK.into(),
                    translation: p.position,
                    rotation: p.orientation,
                },
                meta,
            );
        }
        if let Some(p) = pose_of(row, REFERENCE) {
            self.reference_pose.log_with_meta(
                &PoseInFrame {
                    timestamp: Some(stamp(ns)),
                    frame_id: frames::WORLD.into(),
                    pose: Some(p),
                },
                meta,
            );
        }
        self.scene
            .log_with_meta(&scene(ns, row, &self.geometry), meta);
        self.state.log_with_meta(self.state_json.encode(row), meta);
    }

    /// Sends the flown and the reference path so far, at `ns`.
    pub fn publish_paths(&self, ns: u64) {
        let meta = PartialMetadata::with_log_time(ns);
        for (channel, path) in [
            (&self.path, &self.flown),
            (&self.reference_path, &self.reference),
        ] {
            channel.log_with_meta(
                &PosesInFrame {
                    timestamp: Some(stamp(ns)),
                    frame_id: frames::WORLD.into(),
                    poses: path.poses.clone(),
                },
                meta,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64) -> Pose {
        Pose {
            position: Some(Vector3 { x, y: 0.0, z: 0.0 }),
            orientation: None,
        }
    }

    #[test]
    fn a_long_path_is_thinned_evenly_and_keeps_its_start() {
        let mut path = Path::default();
        for k in 0..100_000 {
            path.push(at(k as f64));
        }
        assert!(path.poses.len() <= MAX_PATH_POSES);
        assert!(path.poses.len() > MAX_PATH_POSES / 2);
        assert_eq!(path.poses[0], at(0.0));
        let xs: Vec<f64> = path.poses.iter().map(|p| p.position.unwrap().x).collect();
        let step = xs[1] - xs[0];
        assert!(xs.windows(2).all(|w| w[1] - w[0] == step), "even strides");
    }
}
