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
        *h = bound(i, max_distance as f32);
    }
    (high.map(|h| -h), high)
}

/// The bound of component `i` with position bound `position` (m).
#[inline(always)]
fn bound(i: usize, position: f32) -> f32 {
    match i {
        0..3 => position,
        3..6 => MAX_OBS_VELOCITY as f32,
        15..18 => MAX_OBS_BODY_RATE as f32,
        _ => 1.0,
    }
}

/// What one observation is made of.
pub(crate) struct Parts<'a> {
    pub position_error: Vector3<f64>,
    pub velocity_error: Vector3<f64>,
    pub rotation: &'a Matrix3<f64>,
    pub body_rate: Vector3<f64>,
    pub previous_action: &'a [f64; 4],
}

/// `x` rounded to f32, then clipped to `[-h, h]`: `f32::clamp` without its
/// check of the bounds (every `h` here is positive), which cost a compare
/// and a branch per component. NaN stays NaN, as with `clamp`.
#[inline(always)]
fn clip(x: f64, h: f32) -> f32 {
    let x = x as f32;
    if x < -h {
        -h
    } else if x > h {
        h
    } else {
        x
    }
}

/// Writes the observation into `out` (length [`OBS_DIM`]), clipped to
/// [`observation_bounds`] of `max_distance` (m).
#[inline]
pub(crate) fn write(parts: &Parts<'_>, max_distance: f64, out: &mut [f32]) {
    // NOTE: straight into `out` (no staging array); f32 rounding first,
    // then the clip, so that a value at the bound stays inside the float32
    // box. The bounds are those of `observation_bounds`, index by index,
    // known at compile time once `bound` is inlined.
    let out: &mut [f32; OBS_DIM] = (&mut out[..OBS_DIM]).try_into().expect("OBS_DIM");
    let position = max_distance as f32;
    let mut put = |i: usize, x: f64| out[i] = clip(x, bound(i, position));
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every component is clipped to exactly its box bound, kept inside
    /// it, and a NaN passes as with `f32::clamp`.
    #[test]
    fn write_clips_each_component_to_the_box() {
        let max_distance = 3.7;
        let (low, high) = observation_bounds(max_distance);
        for (x, name) in [
            (1e30, "above"),
            (-1e30, "below"),
            (0.25, "inside"),
            (f64::NAN, "nan"),
        ] {
            let rotation = Matrix3::repeat(x);
            let parts = Parts {
                position_error: Vector3::repeat(x),
                velocity_error: Vector3::repeat(x),
                rotation: &rotation,
                body_rate: Vector3::repeat(x),
                previous_action: &[x; 4],
            };
            let mut out = [0.0f32; OBS_DIM];
            write(&parts, max_distance, &mut out);
            for i in 0..OBS_DIM {
                let want = (x as f32).clamp(low[i], high[i]);
                assert_eq!(out[i].to_bits(), want.to_bits(), "{name}, component {i}");
            }
        }
        assert_eq!(high[0], 3.7f32);
        assert_eq!(
            (high[3], high[6], high[15], high[21]),
            (50.0, 1.0, 100.0, 1.0)
        );
    }
}
