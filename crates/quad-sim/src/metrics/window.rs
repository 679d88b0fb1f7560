//! The metrics window, computed online: every sum and extremum is folded in
//! as the rows arrive, in row order (so the floating-point results are those
//! of a pass over the finished log); only what the end of the run decides
//! is kept: the rows of the steady-state tail (the last
//! [`MetricsConfig::steady_state_fraction`] of the window, whose start is
//! known once the run ends) and, per axis, the time and value since the
//! reference's last jump (the step response).

use std::collections::VecDeque;

use super::step::{Jumps, step_metrics};
use super::{AXES, Axes, AxisMetrics, Inputs, Metrics, MetricsConfig, MetricsError};
use super::{position_error, tilt};
use crate::channels::{self, PITCH, ROLL, STATUS, T, U1, U2, U3, U4};
use crate::record::Recorder;

const INPUTS: [usize; 4] = [U1, U2, U3, U4];

/// The metrics of the rows from [`MetricsConfig::t_from`] on, accumulated
/// one row at a time ([`Window::push`], or as a
/// [`Recorder`]); [`Window::finish`] gives the [`Metrics`].
///
/// Memory: a few hundred bytes, the tail (a [`steady_state_fraction`]
/// share of the rows, seven values each) and the step buffer (seven values
/// per row since the earliest last jump of the six references); never the
/// rows themselves.
///
/// [`steady_state_fraction`]: MetricsConfig::steady_state_fraction
#[derive(Clone, Debug)]
pub struct Window {
    config: MetricsConfig,
    /// Time of the first row seen (in the window or not), s.
    first_seen: Option<f64>,
    /// Rows in the window.
    n: usize,
    t_first: f64,
    t_last: f64,
    sum_sq: [f64; 6],
    max_abs: [f64; 6],
    max_tilt: f64,
    position_max: f64,
    effort: [f64; 4],
    variation: [f64; 4],
    previous_inputs: [f64; 4],
    saturated: usize,
    /// `(t, errors)` of the rows that may still be in the steady-state tail.
    tail: VecDeque<(f64, [f64; 6])>,
    jumps: Jumps,
}

impl Window {
    /// An empty window.
    pub fn new(config: MetricsConfig) -> Self {
        Self::with_capacity(config, 0)
    }

    /// An empty window with room for `rows` rows: pushing up to that many
    /// does not allocate.
    pub fn with_capacity(config: MetricsConfig, rows: usize) -> Self {
        let ratio = config.step_jump_ratio;
        // The tail holds a steady_state_fraction share of the rows, and a
        // few more kept by the rounding margin.
        let tail = (config.steady_state_fraction.clamp(0.0, 1.0) * rows as f64) as usize + 64;
        Self {
            config,
            first_seen: None,
            n: 0,
            t_first: f64::NAN,
            t_last: f64::NAN,
            sum_sq: [0.0; 6],
            max_abs: [0.0; 6],
            max_tilt: 0.0,
            position_max: 0.0,
            effort: [0.0; 4],
            variation: [0.0; 4],
            previous_inputs: [0.0; 4],
            saturated: 0,
            tail: VecDeque::with_capacity(tail.min(rows + 1)),
            jumps: Jumps::with_capacity(ratio, rows),
        }
    }

    /// Rows in the window so far.
    pub fn rows(&self) -> usize {
        self.n
    }

    /// Adds one row (row indices of [`crate::channels`]); rows before
    /// `t_from` are skipped.
    pub fn push(&mut self, row: &[f64]) {
        let r = channels::core(row);
        let t = r[T];
        self.first_seen.get_or_insert(t);
        if self.config.t_from.is_some_and(|from| t < from) {
            return;
        }
        if self.n == 0 {
            self.t_first = t;
        }
        self.t_last = t;
        let mut errors = [0.0; 6];
        for (k, axis) in AXES.iter().enumerate() {
            let e = axis.error(r[axis.r], r[axis.y]);
            errors[k] = e;
            self.sum_sq[k] += e * e;
            self.max_abs[k] = self.max_abs[k].max(e.abs());
        }
        // tilt(φ, θ)² ≤ φ² + θ² (see `tilt`): skip the trigonometry when
        // even that bound, with room for rounding, cannot raise the maximum.
        // NaN angles fail the comparison and go to `tilt`.
        let bound_sq = r[ROLL] * r[ROLL] + r[PITCH] * r[PITCH];
        let may_raise = bound_sq * (1.0 + 1e-6) + 1e-18 >= self.max_tilt * self.max_tilt;
        if may_raise || bound_sq.is_nan() {
            self.max_tilt = self.max_tilt.max(tilt(r[ROLL], r[PITCH]));
        }
        let d = position_error(r);
        if d > self.position_max || d.is_nan() {
            self.position_max = d;
        }
        for (j, &c) in INPUTS.iter().enumerate() {
            self.effort[j] += r[c] * r[c];
            if self.n > 0 {
                self.variation[j] += (r[c] - self.previous_inputs[j]).abs();
            }
            self.previous_inputs[j] = r[c];
        }
        if (r[STATUS] as u32) & self.config.saturated_mask != 0 {
            self.saturated += 1;
        }
        self.jumps.push(r);
        self.push_tail(t, errors);
        self.n += 1;
    }

    /// Keeps `(t, errors)` for the steady-state mean and drops the rows that
    /// can no longer be in the tail: the tail starts at
    /// `t_end − f (t_end − t_from)`, which only grows with `t_end ≥ t`.
    fn push_tail(&mut self, t: f64, errors: [f64; 6]) {
        self.tail.push_back((t, errors));
        let f = self.config.steady_state_fraction;
        // NOTE: the margin keeps rows the rounding of the bound could drop
        // wrongly; `finish` cuts the tail exactly.
        let bound = t - f * (t - self.t_first) - 1e-9 * (t.abs() + 1.0);
        while self.tail.len() > 1 && self.tail.front().is_some_and(|&(ti, _)| ti < bound) {
            self.tail.pop_front();
        }
    }

    /// The metrics of the rows pushed.
    ///
    /// # Errors
    ///
    /// [`MetricsError::WindowTooShort`] when fewer than two rows lie in the
    /// window.
    pub fn finish(&self) -> Result<Metrics, MetricsError> {
        if self.n < 2 {
            let t_from = self.config.t_from.or(self.first_seen).unwrap_or(0.0);
            return Err(MetricsError::WindowTooShort {
                t_from,
                rows: self.n,
            });
        }
        let (t_from, t_end) = (self.t_first, self.t_last);
        let duration = t_end - t_from;
        let n = self.n as f64;
        // The steady-state tail: the last `steady_state_fraction` of the
        // window, at least one row.
        let t_tail = t_end - self.config.steady_state_fraction * duration;
        let start = self
            .tail
            .partition_point(|&(t, _)| t < t_tail)
            .min(self.tail.len() - 1);
        let mut tail_sum = [0.0; 6];
        for (_, e) in self.tail.range(start..) {
            for k in 0..6 {
                tail_sum[k] += e[k];
            }
        }
        let tail_len = (self.tail.len() - start) as f64;
        let axis = |k: usize| AxisMetrics {
            rmse: (self.sum_sq[k] / n).sqrt(),
            max_abs_error: self.max_abs[k],
            steady_state_error: tail_sum[k] / tail_len,
            step: self
                .jumps
                .since_last(k)
                .and_then(|(s, target)| step_metrics(s, k, AXES[k].angle, target, &self.config)),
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
            samples: self.n,
            axes: Axes {
                x: axis(0),
                y: axis(1),
                z: axis(2),
                roll: axis(3),
                pitch: axis(4),
                yaw: axis(5),
            },
            max_tilt: self.max_tilt,
            control_effort_rms: per_input(self.effort.map(|s| (s / n).sqrt())),
            chattering: per_input(self.variation.map(|s| s / duration)),
            saturated_fraction: self.saturated as f64 / n,
            position_max_error: self.position_max,
        })
    }
}

impl Recorder for Window {
    #[inline]
    fn record(&mut self, row: &[f64]) {
        self.push(row);
    }
}
