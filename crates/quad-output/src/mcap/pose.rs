//! The poses of the MCAP file: the vehicle's and the reference's, from a
//! row's position and Z-Y-X Euler angles, and the decimated paths of both.

use super::json::Json;
use quad_sim::channels::{
    PITCH, PITCH_REF, ROLL, ROLL_REF, X, X_REF, Y, Y_REF, YAW, YAW_REF, Z, Z_REF,
};

/// One logged row (row indices of [`quad_sim::channels`]).
pub(super) type Row = [f64];

/// The columns of a pose: position x, y, z and roll, pitch, yaw.
pub(super) type PoseColumns = [usize; 6];
pub(super) const FLOWN: PoseColumns = [X, Y, Z, ROLL, PITCH, YAW];
pub(super) const REFERENCE: PoseColumns = [X_REF, Y_REF, Z_REF, ROLL_REF, PITCH_REF, YAW_REF];

/// A position (m) and an orientation quaternion `[x, y, z, w]` (body to
/// world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Pose {
    pub(super) position: [f64; 3],
    pub(super) orientation: [f64; 4],
}

impl Pose {
    /// The pose in the columns `c` of `row`, if all six values are finite.
    pub(super) fn of(row: &Row, c: PoseColumns) -> Option<Self> {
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
pub(super) struct PathPoses {
    /// Row index of each kept pose, increasing.
    rows: Vec<usize>,
    /// Byte offset of the end of each pose in `json`.
    ends: Vec<usize>,
    json: Vec<u8>,
}

impl PathPoses {
    pub(super) fn new(rows: &[&Row], columns: PoseColumns, max_poses: usize) -> Self {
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
    pub(super) fn all(&self) -> &[u8] {
        &self.json
    }

    /// The poses of rows up to `row`, as JSON.
    pub(super) fn up_to(&self, row: usize) -> &[u8] {
        let n = self.rows.partition_point(|&r| r <= row);
        if n == 0 {
            &[]
        } else {
            &self.json[..self.ends[n - 1]]
        }
    }

    /// Whether the pose of `row` is kept.
    pub(super) fn has(&self, row: usize) -> bool {
        self.rows.binary_search(&row).is_ok()
    }
}

/// At most `max` (at least 2) elements of `items`, evenly strided, keeping
/// the first and the last.
pub(super) fn decimate(items: &[usize], max: usize) -> Vec<usize> {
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
pub(super) fn path_update_rows(n: usize, updates: usize) -> Vec<usize> {
    if n == 0 || updates == 0 {
        return Vec::new();
    }
    let mut rows: Vec<usize> = (1..=updates)
        .map(|k| (k * (n - 1)).div_ceil(updates))
        .collect();
    rows.dedup();
    rows
}
