//! The live view's channels and the messages of a row on each: the run's
//! SDK channels of quad-output ([`quad_output::mcap::channels::Channels`],
//! those `run.mcap` is written through), on the server's context, with
//! what pacing a live view needs (the paths as they grow, thinned; a scene
//! every row; the last row again for a late viewer).

use std::sync::Arc;

use foxglove::Context;
use foxglove::messages::Pose;
use quad_output::mcap::channels::{self as file_channels, flown_pose, reference_pose};
pub use quad_output::mcap::time_ns;
use quad_output::mcap::topics;
use quad_sim::channels::{Layout, T};

use quad_output::mcap::scene::Geometry;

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
    channels: file_channels::Channels,
    geometry: Geometry,
    flown: Path,
    reference: Path,
    /// The last row sent.
    last: Vec<f64>,
}

/// Seconds of sim time between two path messages.
const PATH_PERIOD: f64 = 0.5;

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
        Ok(Self {
            channels: file_channels::Channels::new(context, layout)?,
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
        if let Some(p) = flown_pose(row) {
            self.flown.push(p);
        }
        if let Some(p) = reference_pose(row) {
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
        self.channels.log_transform(ns, row);
        self.channels.log_reference_pose(ns, row);
        self.channels.log_scene(ns, row, &self.geometry);
        self.channels.log_state(ns, row);
    }

    /// Sends the flown and the reference path so far, at `ns`.
    pub fn publish_paths(&self, ns: u64) {
        self.channels.log_path(ns, self.flown.poses.clone());
        self.channels
            .log_reference_path(ns, self.reference.poses.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::Vector3;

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
