//! Performance metrics of a run, computed from its [`Log`] after the run.
//!
//! For each of the six axes x, y, z, roll, pitch, yaw the true channel is
//! compared with its `_ref` channel over an analysis window `[t_from,
//! t_end]` (from [`MetricsConfig::t_from`] to the last row):
//!
//! - **Tracking** (always): RMSE and largest |error| of `ref - y`, and the
//!   steady-state error, the mean of `ref - y` over the last
//!   [`MetricsConfig::steady_state_fraction`] (5%) of the window, signed.
//!   For a held reference `ref = r_f`, this is the mean of `r_f - y`.
//! - **Step response** (when there is a step): the step is the last jump of
//!   the reference in the window, or the window start if it has none. A jump
//!   is a change between consecutive rows larger than a tiny threshold
//!   (`1e-9` relative plus `1e-12` absolute) *and* larger than
//!   [`MetricsConfig::step_jump_ratio`] (10) times the changes just before
//!   and after it, so a smoothly moving reference (a ramp, a circle, a
//!   polynomial trajectory) has no jump. From the step at `t_s`: `y0 =
//!   y(t_s)`, `r_f` = the final reference, `Δ = r_f - y0`; with `|Δ| <
//!   `[`MetricsConfig::min_step`] there are no step metrics. Rise time
//!   (10% → 90% of Δ), overshoot (% of |Δ|), settling time (2% band) follow
//!   the usual definitions, with crossing times interpolated linearly
//!   between rows.
//!
//! Angle errors (roll, pitch, yaw) are wrapped to (-π, π], so a yaw of
//! `π - 0.01` tracking a reference of `-π + 0.01` has an error of 0.02 rad.
//!
//! Global metrics: largest tilt, RMS and total variation ("chattering") of
//! the inputs u1..u4, and the fraction of rows whose controller status has a
//! saturation bit set. Noisy references (e.g. `roll_ref` and `pitch_ref`
//! computed by the position loop from noisy measurements) can show jumps;
//! read their step metrics with that in mind.

use std::f64::consts::{PI, TAU};

use serde::{Deserialize, Deserializer, Serialize};

use crate::channels::{
    PITCH, PITCH_REF, ROLL, ROLL_REF, STATUS, T, U1, U2, U3, U4, X, X_REF, Y, Y_REF, YAW, YAW_REF,
    Z, Z_REF,
};
use crate::log::{Log, Row};

/// Settings of [`compute`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricsConfig {
    /// Start of the analysis window, s of sim time; `None` for the first row.
    /// The window ends at the last row.
    pub t_from: Option<f64>,
    /// Bits of the `status` channel (a bit set stored as f64) that mean "the
    /// controller saturated". 0 (the default) counts no row as saturated:
    /// set it to quad-smc's saturation flags.
    pub saturated_mask: u32,
    /// Fraction of the window, at its end, over which the steady-state error
    /// is averaged (dimensionless, (0, 1]); 0.05 by default. At least one row
    /// is used.
    pub steady_state_fraction: f64,
    /// Half-width of the settling band, as a fraction of |Δ|
    /// (dimensionless); 0.02 (2%) by default.
    pub settling_band: f64,
    /// Smallest |Δ| = |r_f - y0| with step metrics, m or rad; 1e-6 by
    /// default.
    pub min_step: f64,
    /// A change of the reference is a jump when it exceeds this many times
    /// the changes of the rows just before and after it (dimensionless); 10
    /// by default.
    pub step_jump_ratio: f64,
}

impl Default for MetricsConfig {
    fn default() -> Self {
        Self {
            t_from: None,
            saturated_mask: 0,
            steady_state_fraction: 0.05,
            settling_band: 0.02,
            min_step: 1e-6,
            step_jump_ratio: 10.0,
        }
    }
}

/// Why no metrics could be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MetricsError {
    /// Fewer than two rows lie in the analysis window.
    #[error(
        "the analysis window from t = {t_from} s holds {rows} row(s) of the log, at least 2 are needed; \
         lower `t_from` or run longer"
    )]
    WindowTooShort {
        /// Start of the window, s (the first row's time when not set).
        t_from: f64,
        /// Rows in the window.
        rows: usize,
    },
}

/// Metrics of a run. Serializes to JSON with snake_case names; `None` as
/// `null`. Times in s, positions in m, angles in rad.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Time of the first row of the analysis window, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub t_from: f64,
    /// Time of the last row, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub t_end: f64,
    /// `t_end - t_from`, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub duration: f64,
    /// Rows in the window.
    pub samples: usize,
    /// Per-axis metrics.
    pub axes: Axes,
    /// Largest tilt, the angle between body z and world z,
    /// `acos(cos φ cos θ)`, rad.
    #[serde(deserialize_with = "nan_if_null")]
    pub max_tilt: f64,
    /// RMS of each input over the window: u1 in N, u2..u4 in N·m.
    pub control_effort_rms: Inputs,
    /// Chattering: total variation of each input per second of window,
    /// `Σ |u[k+1] - u[k]| / duration`: u1 in N/s, u2..u4 in N·m/s.
    pub chattering: Inputs,
    /// Fraction of the rows in the window whose status has a bit of
    /// [`MetricsConfig::saturated_mask`] set, in [0, 1].
    #[serde(deserialize_with = "nan_if_null")]
    pub saturated_fraction: f64,
}

/// Metrics of the six axes, keyed `x`, `y`, `z`, `roll`, `pitch`, `yaw`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axes {
    /// Position x, m.
    pub x: AxisMetrics,
    /// Position y, m.
    pub y: AxisMetrics,
    /// Altitude z, m.
    pub z: AxisMetrics,
    /// Roll φ, rad.
    pub roll: AxisMetrics,
    /// Pitch θ, rad.
    pub pitch: AxisMetrics,
    /// Yaw ψ, rad.
    pub yaw: AxisMetrics,
}

impl Axes {
    /// The axes with their names, in the order x, y, z, roll, pitch, yaw.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, &AxisMetrics)> {
        [
            ("x", &self.x),
            ("y", &self.y),
            ("z", &self.z),
            ("roll", &self.roll),
            ("pitch", &self.pitch),
            ("yaw", &self.yaw),
        ]
        .into_iter()
    }
}

/// Metrics of one axis (the units of the axis: m for x, y, z; rad for roll,
/// pitch, yaw).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisMetrics {
    /// Root mean square of the error `ref - y` over the window.
    #[serde(deserialize_with = "nan_if_null")]
    pub rmse: f64,
    /// Largest |ref - y| over the window.
    #[serde(deserialize_with = "nan_if_null")]
    pub max_abs_error: f64,
    /// Mean of `ref - y` over the last
    /// [`MetricsConfig::steady_state_fraction`] of the window, signed
    /// (positive when y stays below the reference).
    #[serde(deserialize_with = "nan_if_null")]
    pub steady_state_error: f64,
    /// The response to the last step of the reference; `None` when
    /// `|Δ| < `[`MetricsConfig::min_step`].
    pub step: Option<StepMetrics>,
}

/// Response to the last step of a reference (units of the axis).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepMetrics {
    /// Time of the step (the row at which the reference jumped, or the
    /// window start), s.
    #[serde(deserialize_with = "nan_if_null")]
    pub t_step: f64,
    /// Measured value at the step, `y0`.
    #[serde(deserialize_with = "nan_if_null")]
    pub initial: f64,
    /// Final reference `r_f` (last row).
    #[serde(deserialize_with = "nan_if_null")]
    pub target: f64,
    /// Step size `Δ = r_f - y0` (wrapped to (-π, π] for angles), signed.
    #[serde(deserialize_with = "nan_if_null")]
    pub amplitude: f64,
    /// Time from reaching 10% to reaching 90% of Δ, s; `None` if 90% is
    /// never reached.
    pub rise_time: Option<f64>,
    /// Largest excursion beyond `r_f` in the direction of Δ, percent of
    /// |Δ|; 0 if y never passes `r_f`.
    #[serde(deserialize_with = "nan_if_null")]
    pub overshoot_percent: f64,
    /// Time from the step until `|r_f - y|` stays within the settling band
    /// (2% of |Δ|) to the end of the window, s; `None` if the last row is
    /// outside the band.
    pub settling_time: Option<f64>,
}

/// One value per input.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Thrust U1 (N based).
    #[serde(deserialize_with = "nan_if_null")]
    pub u1: f64,
    /// Roll torque (N·m based).
    #[serde(deserialize_with = "nan_if_null")]
    pub u2: f64,
    /// Pitch torque (N·m based).
    #[serde(deserialize_with = "nan_if_null")]
    pub u3: f64,
    /// Yaw torque (N·m based).
    #[serde(deserialize_with = "nan_if_null")]
    pub u4: f64,
}

/// serde_json writes NaN as `null`; read it back as NaN.
fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// One axis: its measured and reference columns, and whether it is an angle.
#[derive(Clone, Copy)]
struct Axis {
    y: usize,
    r: usize,
    angle: bool,
}

impl Axis {
    fn new(y: usize, r: usize, angle: bool) -> Self {
        Self { y, r, angle }
    }

    /// `ref - y`, wrapped for angles.
    fn error(self, reference: f64, y: f64) -> f64 {
        let e = reference - y;
        if self.angle { wrap_angle(e) } else { e }
    }
}

/// `a` wrapped to (-π, π], rad.
pub fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let w = a - TAU * ((a + PI) / TAU).floor(); // in [-π, π)
    if w <= -PI { w + TAU } else { w }
}

/// Computes the [`Metrics`] of `log` over the window of `config`.
///
/// One pass over the window gathers every sum and extremum (the rows are
/// 49 channels wide, so each pass costs a cache line per row); the step
/// metrics then scan the reference and output columns of each axis. Nothing
/// is allocated.
///
/// # Errors
///
/// [`MetricsError::WindowTooShort`] when fewer than two rows lie in the
/// window.
pub fn compute(log: &Log, config: &MetricsConfig) -> Result<Metrics, MetricsError> {
    let rows = log.rows();
    let start = match config.t_from {
        Some(t) => rows.partition_point(|r| r[T] < t),
        None => 0,
    };
    let w = &rows[start..];
    if w.len() < 2 {
        let t_from = config.t_from.or(rows.first().map(|r| r[T])).unwrap_or(0.0);
        return Err(MetricsError::WindowTooShort {
            t_from,
            rows: w.len(),
        });
    }
    let t_from = w[0][T];
    let t_end = w[w.len() - 1][T];
    let duration = t_end - t_from;
    let n = w.len() as f64;

    let axes = [
        Axis::new(X, X_REF, false),
        Axis::new(Y, Y_REF, false),
        Axis::new(Z, Z_REF, false),
        Axis::new(ROLL, ROLL_REF, true),
        Axis::new(PITCH, PITCH_REF, true),
        Axis::new(YAW, YAW_REF, true),
    ];
    // The steady-state tail: the last `steady_state_fraction` of the window.
    let t_tail = t_end - config.steady_state_fraction * duration;
    let tail_start = w.partition_point(|r| r[T] < t_tail).min(w.len() - 1);

    let mut sum_sq = [0.0; 6];
    let mut max_abs = [0.0f64; 6];
    let mut tail_sum = [0.0; 6];
    let mut max_tilt = 0.0f64;
    let mut effort = [0.0; 4];
    let mut variation = [0.0; 4];
    let mut saturated = 0usize;
    let inputs = [U1, U2, U3, U4];
    for (i, r) in w.iter().enumerate() {
        for (k, axis) in axes.iter().enumerate() {
            let e = axis.error(r[axis.r], r[axis.y]);
            sum_sq[k] += e * e;
            max_abs[k] = max_abs[k].max(e.abs());
            if i >= tail_start {
                tail_sum[k] += e;
            }
        }
        // tilt(φ, θ)² ≤ φ² + θ² (see `tilt`): skip the trigonometry when
        // even that bound, with room for rounding, cannot raise the maximum.
        // NaN angles fail the comparison and go to `tilt`.
        let bound_sq = r[ROLL] * r[ROLL] + r[PITCH] * r[PITCH];
        let may_raise = bound_sq * (1.0 + 1e-6) + 1e-18 >= max_tilt * max_tilt;
        if may_raise || bound_sq.is_nan() {
            max_tilt = max_tilt.max(tilt(r[ROLL], r[PITCH]));
        }
        for (j, &c) in inputs.iter().enumerate() {
            effort[j] += r[c] * r[c];
            if i > 0 {
                variation[j] += (r[c] - w[i - 1][c]).abs();
            }
        }
        if (r[STATUS] as u32) & config.saturated_mask != 0 {
            saturated += 1;
        }
    }
    let tail_len = (w.len() - tail_start) as f64;
    let axis = |k: usize| AxisMetrics {
        rmse: (sum_sq[k] / n).sqrt(),
        max_abs_error: max_abs[k],
        steady_state_error: tail_sum[k] / tail_len,
        step: step_metrics(w, axes[k], config),
    };
    let per_input = |v: [f64; 4]| Inputs {
        u1: v[0],
        u2: v[1],
        u3: v[2],
        u4: v[3],
    };

    Ok(Metrics {
        t_from,
        t_end,
        duration,
        samples: w.len(),
        axes: Axes {
            x: axis(0),
            y: axis(1),
            z: axis(2),
            roll: axis(3),
            pitch: axis(4),
            yaw: axis(5),
        },
        max_tilt,
        control_effort_rms: per_input(effort.map(|s| (s / n).sqrt())),
        chattering: per_input(variation.map(|s| s / duration)),
        saturated_fraction: saturated as f64 / n,
    })
}

/// Distance between the position and its reference in one logged row, m.
pub fn position_error(row: &Row) -> f64 {
    let d = [
        row[X_REF] - row[X],
        row[Y_REF] - row[Y],
        row[Z_REF] - row[Z],
    ];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// The largest [`position_error`] of the rows from `from` s on, m; NaN when
/// any of them is NaN, 0 when there is none.
pub fn max_position_error(log: &Log, from: f64) -> f64 {
    log.rows()
        .iter()
        .filter(|r| r[T] >= from)
        .map(position_error)
        .fold(0.0, |a: f64, b| if b > a || b.is_nan() { b } else { a })
}

/// Tilt of the body z axis from the world z axis, rad: acos(cos φ cos θ).
///
/// It never exceeds √(φ² + θ²): the tilt is the hypotenuse of the right
/// spherical triangle with legs |φ| and |θ| (cos c = cos a cos b, the
/// spherical law of Pythagoras), and on the unit sphere a right triangle's
/// hypotenuse is at most the Euclidean one (Toponogov's hinge comparison
/// with the plane). `compute` uses that bound to skip rows.
pub fn tilt(roll: f64, pitch: f64) -> f64 {
    (roll.cos() * pitch.cos()).clamp(-1.0, 1.0).acos()
}

/// Index of the last jump of the reference column `c` in `w`, or 0: the
/// last row k whose change |r_k − r_{k−1}| is above rounding and more than
/// `ratio` times the changes before and after it.
fn last_jump(w: &[Row], c: usize, ratio: f64) -> usize {
    let n = w.len();
    let change = |k: usize| (w[k][c] - w[k - 1][c]).abs();
    // Walking back, the change after row k is the one just computed.
    let mut after = 0.0;
    for k in (1..n).rev() {
        let d = change(k);
        if d > 0.0 {
            let tiny = 1e-9 * w[k][c].abs().max(w[k - 1][c].abs()) + 1e-12;
            let before = if k >= 2 { change(k - 1) } else { 0.0 };
            if d > tiny && d > ratio * before.max(after) {
                return k;
            }
        }
        after = d;
    }
    0
}

fn step_metrics(w: &[Row], axis: Axis, config: &MetricsConfig) -> Option<StepMetrics> {
    let k0 = last_jump(w, axis.r, config.step_jump_ratio);
    let s = &w[k0..];
    let t_step = s[0][T];
    let initial = s[0][axis.y];
    let target = s[s.len() - 1][axis.r];
    // Error to the final reference; progress from y0 towards r_f is Δ - e.
    let e = |i: usize| axis.error(target, s[i][axis.y]);
    let amplitude = e(0);
    if amplitude.is_nan() || amplitude.abs() < config.min_step {
        return None;
    }
    let t = |i: usize| s[i][T];
    // Fraction of the step done, 0 at y0 and 1 at r_f.
    let done = |i: usize| 1.0 - e(i) / amplitude;

    let first_reach = |level: f64, from: usize| -> Option<(usize, f64)> {
        (from..s.len()).find(|&i| done(i) >= level).map(|i| {
            let tc = if i == 0 {
                t(0)
            } else {
                interpolate(t(i - 1), done(i - 1), t(i), done(i), level)
            };
            (i, tc)
        })
    };
    let rise_time =
        first_reach(0.1, 0).and_then(|(i10, t10)| first_reach(0.9, i10).map(|(_, t90)| t90 - t10));

    let overshoot_percent = (0..s.len())
        .map(|i| (done(i) - 1.0) * 100.0)
        .fold(0.0, f64::max);

    let band = config.settling_band;
    let outside = |i: usize| (e(i) / amplitude).abs() > band;
    let settling_time = match (0..s.len()).rev().find(|&i| outside(i)) {
        None => Some(0.0),
        Some(i) if i + 1 == s.len() => None,
        Some(i) => {
            // Leaves the band for good between rows i and i+1.
            let (ei, ej) = (e(i) / amplitude, e(i + 1) / amplitude);
            let edge = if ei > 0.0 { band } else { -band };
            let ti = interpolate(t(i), ei, t(i + 1), ej, edge);
            Some(ti - t_step)
        }
    };

    Some(StepMetrics {
        t_step,
        initial,
        target,
        amplitude,
        rise_time,
        overshoot_percent,
        settling_time,
    })
}

/// The time at which the line through `(t0, v0)` and `(t1, v1)` reaches
/// `level`, clamped to `[t0, t1]`.
fn interpolate(t0: f64, v0: f64, t1: f64, v1: f64, level: f64) -> f64 {
    if v1 == v0 {
        return t1;
    }
    let a = ((level - v0) / (v1 - v0)).clamp(0.0, 1.0);
    t0 + a * (t1 - t0)
}

#[cfg(test)]
mod tests {
    //! The metrics of synthetic responses match their closed forms.

    use super::*;
    use crate::channels::COUNT;

    const DT: f64 = 1e-3;

    /// A log of `n` rows at 1 kHz whose column `c` is `f(c, t)`.
    fn log_of(n: usize, f: impl Fn(usize, f64) -> f64) -> Log {
        let mut log = Log::with_capacity(n);
        for k in 0..n {
            let t = k as f64 * DT;
            let mut row: Row = [0.0; COUNT];
            for (c, v) in row.iter_mut().enumerate() {
                *v = f(c, t);
            }
            row[T] = t;
            log.push(row);
        }
        log
    }

    /// z steps from 0 to `delta` at t = 0 and responds with `y(t)`; every
    /// other channel is 0.
    fn z_step(n: usize, delta: f64, y: impl Fn(f64) -> f64) -> Log {
        log_of(n, |c, t| match c {
            Z_REF => delta,
            Z => y(t),
            _ => 0.0,
        })
    }

    fn compute_default(log: &Log) -> Metrics {
        compute(log, &MetricsConfig::default()).unwrap()
    }

    #[test]
    fn first_order_step_rises_in_tau_ln9_and_settles_in_tau_ln50() {
        let (tau, delta) = (0.2, 1.5);
        let log = z_step(4001, delta, |t| delta * (1.0 - (-t / tau).exp()));
        let step = compute_default(&log).axes.z.step.unwrap();
        assert_eq!(step.t_step, 0.0);
        assert_eq!(step.initial, 0.0);
        assert_eq!(step.target, delta);
        assert_eq!(step.amplitude, delta);
        // Linear interpolation between rows: error O(DT² / τ).
        let rise = step.rise_time.unwrap();
        assert!((rise - tau * 9f64.ln()).abs() < 1e-5, "{rise}");
        let settle = step.settling_time.unwrap();
        assert!((settle - tau * 50f64.ln()).abs() < 1e-5, "{settle}");
        assert_eq!(step.overshoot_percent, 0.0);
    }

    #[test]
    fn first_order_step_down_has_the_same_times() {
        let (tau, y0) = (0.1, 2.0);
        let log = z_step(3001, 0.0, |t| y0 * (-t / tau).exp());
        let step = compute_default(&log).axes.z.step.unwrap();
        assert_eq!(step.amplitude, -y0);
        assert!((step.rise_time.unwrap() - tau * 9f64.ln()).abs() < 1e-5);
        assert!((step.settling_time.unwrap() - tau * 50f64.ln()).abs() < 1e-5);
        assert_eq!(step.overshoot_percent, 0.0);
    }

    /// Step response of `ωn² / (s² + 2ζωn s + ωn²)`.
    fn second_order(zeta: f64, wn: f64, t: f64) -> f64 {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let phi = zeta.acos();
        1.0 - (-zeta * wn * t).exp() / (1.0 - zeta * zeta).sqrt() * (wd * t + phi).sin()
    }

    #[test]
    fn second_order_step_overshoots_by_the_closed_form() {
        let (zeta, wn, delta) = (0.3, 8.0, 0.7);
        let log = z_step(5001, delta, |t| delta * second_order(zeta, wn, t));
        let step = compute_default(&log).axes.z.step.unwrap();
        let expected = 100.0 * (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
        // The peak at t = π/ωd falls between rows: relative error O((ωd DT)²).
        assert!(
            (step.overshoot_percent - expected).abs() < 1e-3,
            "{} vs {expected}",
            step.overshoot_percent
        );

        // Settling time by brute force on a grid 1000 times finer.
        let fine = 1e-6;
        let last_outside = (0..5_000_000)
            .rev()
            .map(|k| k as f64 * fine)
            .find(|&t| (1.0 - second_order(zeta, wn, t)).abs() > 0.02)
            .unwrap();
        let settle = step.settling_time.unwrap();
        assert!(
            (settle - last_outside).abs() < DT,
            "{settle} vs {last_outside}"
        );
    }

    #[test]
    fn constant_error_gives_equal_rmse_max_and_steady_state_error() {
        for e in [0.25, -0.4] {
            let log = log_of(1001, |c, t| match c {
                X_REF => 1.0 + t,
                X => 1.0 + t - e,
                _ => 0.0,
            });
            let x = compute_default(&log).axes.x;
            assert!((x.rmse - e.abs()).abs() < 1e-12);
            assert!((x.max_abs_error - e.abs()).abs() < 1e-12);
            assert!((x.steady_state_error - e).abs() < 1e-12);
        }
    }

    #[test]
    fn total_variation_of_a_sine_is_4af_per_second() {
        let (a, f) = (2.0, 5.0);
        // 2 s = 10 whole periods.
        let log = log_of(2001, |c, t| {
            if c == U3 {
                a * (TAU * f * t).sin()
            } else {
                0.0
            }
        });
        let m = compute_default(&log);
        assert!(
            (m.chattering.u3 - 4.0 * a * f).abs() < 1e-3 * 4.0 * a * f,
            "{}",
            m.chattering.u3
        );
        assert!((m.control_effort_rms.u3 - a / 2f64.sqrt()).abs() < 1e-3);
        assert_eq!(m.chattering.u1, 0.0);
    }

    #[test]
    fn smooth_reference_has_no_jump_and_the_last_jump_is_the_step() {
        // A smooth polynomial move from rest, then a held set-point.
        let smooth = log_of(2001, |c, t| match c {
            Y_REF => {
                let s = (t / 1.0).min(1.0);
                s * s * (3.0 - 2.0 * s)
            }
            _ => 0.0,
        });
        assert_eq!(last_jump(smooth.rows(), Y_REF, 10.0), 0);
        // Two steps: the metrics are those of the second.
        let steps = log_of(3001, |c, t| match c {
            Y_REF if t >= 2.0 => 3.0,
            Y_REF if t >= 1.0 => 1.0,
            Y if t >= 2.0 => 1.0 + 2.0 * (1.0 - (-(t - 2.0) / 0.1).exp()),
            _ => 0.0,
        });
        let step = compute_default(&steps).axes.y.step.unwrap();
        assert!((step.t_step - 2.0).abs() < 1e-12);
        assert_eq!(step.initial, 1.0);
        assert_eq!(step.amplitude, 2.0);
    }

    #[test]
    fn no_step_below_min_step_and_window_is_respected() {
        let hover = log_of(1001, |c, _| if c == Z || c == Z_REF { 1.0 } else { 0.0 });
        let m = compute_default(&hover);
        assert!(m.axes.z.step.is_none());
        assert_eq!(m.axes.z.rmse, 0.0);

        let config = MetricsConfig {
            t_from: Some(0.5),
            ..MetricsConfig::default()
        };
        let m = compute(&hover, &config).unwrap();
        assert_eq!(m.t_from, 0.5);
        assert_eq!(m.t_end, 1.0);
        assert_eq!(m.samples, 501);
        let late = MetricsConfig {
            t_from: Some(5.0),
            ..MetricsConfig::default()
        };
        assert!(matches!(
            compute(&hover, &late),
            Err(MetricsError::WindowTooShort { rows: 0, .. })
        ));
    }

    #[test]
    fn never_settling_gives_none() {
        let log = z_step(1001, 1.0, |t| 0.5 * t);
        let step = compute_default(&log).axes.z.step.unwrap();
        assert_eq!(step.settling_time, None);
        assert_eq!(step.rise_time, None);
    }

    #[test]
    fn yaw_error_wraps_across_pi() {
        let log = log_of(1001, |c, _| match c {
            YAW => PI - 0.01,
            YAW_REF => -PI + 0.01,
            _ => 0.0,
        });
        let yaw = compute_default(&log).axes.yaw;
        assert!((yaw.rmse - 0.02).abs() < 1e-12);
        assert!((yaw.steady_state_error - 0.02).abs() < 1e-12);
        let step = yaw.step.unwrap();
        assert!((step.amplitude - 0.02).abs() < 1e-12);
        assert!(wrap_angle(PI) == PI && wrap_angle(-PI) == PI);
        assert!((wrap_angle(3.0 * PI + 0.5) - (-PI + 0.5)).abs() < 1e-12);
    }

    #[test]
    fn tilt_is_at_most_the_euclidean_hypotenuse() {
        let mut worst = 0.0f64;
        for i in -60..=60 {
            for j in -30..=30 {
                let (roll, pitch) = (i as f64 * PI / 60.0, j as f64 * PI / 60.0);
                let bound = (roll * roll + pitch * pitch).sqrt();
                worst = worst.max(tilt(roll, pitch) - bound);
            }
        }
        assert!(
            worst <= 1e-12,
            "tilt exceeds sqrt(roll^2 + pitch^2) by {worst}"
        );
    }

    #[test]
    fn tilt_and_saturation() {
        let log = log_of(1000, |c, t| match c {
            ROLL => 0.3,
            PITCH => -0.4,
            STATUS => f64::from(u8::from(t >= 0.75) * 0b100 + 0b001),
            _ => 0.0,
        });
        let config = MetricsConfig {
            saturated_mask: 0b100,
            ..MetricsConfig::default()
        };
        let m = compute(&log, &config).unwrap();
        assert!((m.max_tilt - (0.3f64.cos() * 0.4f64.cos()).acos()).abs() < 1e-12);
        assert!((m.saturated_fraction - 0.25).abs() < 1e-12);
        assert_eq!(compute_default(&log).saturated_fraction, 0.0);
    }

    #[test]
    fn metrics_round_trip_through_json_with_nulls() {
        let log = z_step(1001, 1.0, |t| 0.5 * t);
        let mut m = compute_default(&log);
        m.axes.x.rmse = f64::NAN;
        let text = serde_json::to_string_pretty(&m).unwrap();
        assert!(text.contains("\"settling_time\": null"), "{text}");
        assert!(text.contains("\"roll\""));
        let back: Metrics = serde_json::from_str(&text).unwrap();
        assert!(back.axes.x.rmse.is_nan());
        m.axes.x.rmse = 0.0;
        let mut back = back;
        back.axes.x.rmse = 0.0;
        assert_eq!(back, m);
    }
}
