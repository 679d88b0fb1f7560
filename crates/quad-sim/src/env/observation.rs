//! The observation: 22 float32 values, relative to the reference.
//!
//! | index | quantity | unit |
//! |---|---|---|
//! | 0..3 | position minus reference position, world frame | m |
//! | 3..6 | velocity minus reference velocity, world frame | m/s |
//! | 6..15 | rotation matrix body to world, row-major (`R[0][0]`, `R[0][1]`, ...) | 1 |
//! | 15..18 | body rates p, q, r | rad/s |
//! | 18..22 | the previous action (clipped; the hover action after a reset) | 1 |
//!
//! Each value is clipped to [`observation_bounds`].

use nalgebra::{Matrix3, Vector3};

/// Length of an observation.
pub const OBS_DIM: usize = 22;

/// Velocity bound of the observation box, m/s.
pub const MAX_OBS_VELOCITY: f64 = 50.0;

/// Body-rate bound of the observation box, rad/s.
pub const MAX_OBS_BODY_RATE: f64 = 100.0;

/// The observation box `(low, high)` for a termination distance of
/// `max_distance` m: position ±max_distance, velocity ±50 m/s, rotation
/// ±1, body rates ±100 rad/s, previous action ±1.
pub fn observation_bounds(max_distance: f64) -> ([f32; OBS_DIM], [f32; OBS_DIM]) {
    let mut high = [0.0f32; OBS_DIM];
    for (i, h) in high.iter_mut().enumerate() {
        *h = match i {
            0..3 => max_distance as f32,
            3..6 => MAX_OBS_VELOCITY as f32,
            15..18 => MAX_OBS_BODY_RATE as f32,
            _ => 1.0,
        };
    }
    (high.map(|h| -h), high)
}

/// What one observation is made of.
pub(crate) struct Parts<'a> {
    pub position_error: Vector3<f64>,
    pub velocity_error: Vector3<f64>,
    pub rotation: &'a Matrix3<f64>,
    pub body_rate: Vector3<f64>,
    pub previous_action: &'a [f64; 4],
}

/// Writes the observation into `out` (length [`OBS_DIM`]), clipped to `high`.
#[inline]
pub(crate) fn write(parts: &Parts<'_>, high: &[f32; OBS_DIM], out: &mut [f32]) {
    // NOTE: straight into `out` (no staging array); f32 rounding first,
    // then the clip, so that a value at the bound stays inside the float32
    // box.
    let out = &mut out[..OBS_DIM];
    let mut put = |i: usize, x: f64| out[i] = (x as f32).clamp(-high[i], high[i]);
    for k in 0..3 {
        put(k, parts.position_error[k]);
        put(3 + k, parts.velocity_error[k]);
        put(15 + k, parts.body_rate[k]);
    }
    for r in 0..3 {
        for c in 0..3 {
            put(6 + 3 * r + c, parts.rotation[(r, c)]);
        }
    }
    for (k, &a) in parts.previous_action.iter().enumerate() {
        put(18 + k, a);
    }
}
