//! The metrics window, computed online: every sum and extremum is folded in
//! as the rows arrive, in row order (so the floating-point results are those
//! of a pass over the finished log); only what the end of the run decides
//! is kept, as the window's samples (time, measured values, references and
//! commanded axes): those since each reference's last step (the step
//! response) and those that may still be in the steady-state tail (the last
//! [`MetricsConfig::steady_state_fraction`] of the airborne span, whose end
//! is known once the run ends). Each row is scoped first
//! ([`super::Scope::row`]): what does not count is skipped.

use super::scope::{AxisSet, RowScope, step_min};
use super::step::{Jumps, Sample, step_metrics};
use super::{AXES, Axes, AxisMetrics, Inputs, Metrics, MetricsConfig, MetricsError};
use super::{position_error, tilt};
use crate::channels::{
    self, CORE_COUNT, PHASE, PITCH, ROLL, SEGMENT, STATUS, T, U1, U2, U3, U4, Z,
};
use crate::record::Recorder;

/// The metrics of the rows from [`MetricsConfig::t_from`] on, accumulated
/// one row at a time ([`Window::push`], or as a
/// [`Recorder`]); [`Window::finish`] gives the [`Metrics`].
///
/// Memory: a few hundred bytes and the samples (13 values and the commanded
/// axes per row) since the earliest last step of the six references or
/// the start of the steady-state tail, whichever is first; never the rows
/// themselves.
#[derive(Clone, Debug)]
pub struct Window {
    config: MetricsConfig,
    /// Time of the first row seen (in the window or not), s.
    first_seen: Option<f64>,
    /// Rows in the window.
    n: usize,
    t_first: f64,
    t_last: f64,
    /// Per axis: rows tracked, sum of squared errors, largest |error|.
    tracked: [usize; 6],
    sum_sq: [f64; 6],
    max_abs: [f64; 6],
    /// Airborne rows in the window, the first one's time, the start of the
    /// current stretch of airborne rows and the length of those before.
    airborne: usize,
    t_airborne: f64,
    stretch_start: f64,
    closed_time: f64,
    /// The last airborne row: its window sample index and time.
    last_airborne: (usize, f64),
    max_tilt: f64,
    /// Largest distance to the position reference over the rows that
    /// command x, y and z, and their number.
    position_max: f64,
    position_rows: usize,
    effort: [f64; 4],
    variation: [f64; 4],
    /// The previous row's inputs and time, when it was airborne.
    previous: Option<([f64; 4], f64)>,
    saturated: usize,
    /// The scope of the previous row, by its `z > 0`, `phase` and `segment`
    /// (consecutive rows share it but at take-off, touchdown and a new
    /// segment).
    scope_of: Option<(bool, f64, f64, RowScope)>,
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
        Self {
            config,
            first_seen: None,
            n: 0,
            t_first: f64::NAN,
            t_last: f64::NAN,
            tracked: [0; 6],
            sum_sq: [0.0; 6],
            max_abs: [0.0; 6],
            airborne: 0,
            t_airborne: f64::NAN,
            stretch_start: f64::NAN,
            closed_time: 0.0,
            last_airborne: (0, f64::NAN),
            max_tilt: 0.0,
            position_max: 0.0,
            position_rows: 0,
            effort: [0.0; 4],
            variation: [0.0; 4],
            previous: None,
            saturated: 0,
            scope_of: None,
            jumps: Jumps::with_capacity(ratio, rows),
        }
    }

    /// Rows in the window so far.
    pub fn rows(&self) -> usize {
        self.n
    }

    /// Adds one row (row indices of [`crate::channels`]); rows before
    /// `t_from` only feed the step detectors, rows on the ground only count
    /// in the window's extent.
    pub fn push(&mut self, row: &[f64]) {
        let r = channels::core(row);
        let t = r[T];
        self.first_seen.get_or_insert(t);
        if self.config.t_from.is_some_and(|from| t < from) {
            self.jumps.push(r, None);
            return;
        }
        if self.n == 0 {
            self.t_first = t;
        }
        self.t_last = t;
        self.n += 1;
        let scope = self.scope(r);
        self.jumps.push(r, Some(scope.commanded));
        if self.jumps.compact_due() {
            self.jumps.compact(self.tail_bound());
        }
        if !scope.airborne {
            // A stretch of flight ends.
            if let Some((_, t_before)) = self.previous.take() {
                self.closed_time += t_before - self.stretch_start;
            }
            return;
        }
        if self.airborne == 0 {
            self.t_airborne = t;
        }
        self.airborne += 1;
        self.last_airborne = (self.n - 1, t);
        if scope.tracked == AxisSet::ALL {
            // The common case, without a test per axis.
            for k in 0..6 {
                self.track(k, r);
            }
        } else {
            for k in 0..6 {
                if scope.tracked.contains(k) {
                    self.track(k, r);
                }
            }
        }
        // tilt(φ, θ)² ≤ φ² + θ² (see `tilt`): skip the trigonometry when
        // even that bound, with room for rounding, cannot raise the maximum.
        // NaN angles fail the comparison and go to `tilt`.
        let bound_sq = r[ROLL] * r[ROLL] + r[PITCH] * r[PITCH];
        let may_raise = bound_sq * (1.0 + 1e-6) + 1e-18 >= self.max_tilt * self.max_tilt;
        if may_raise || bound_sq.is_nan() {
            self.max_tilt = self.max_tilt.max(tilt(r[ROLL], r[PITCH]));
        }
        // The distance to the position reference, where the mission sets
        // one (x, y and z commanded).
        if scope.commanded.bits() & 0b111 == 0b111 {
            let d = position_error(r);
            if d > self.position_max || d.is_nan() {
                self.position_max = d;
            }
            self.position_rows += 1;
        }
        let inputs = [r[U1], r[U2], r[U3], r[U4]];
        for (j, &u) in inputs.iter().enumerate() {
            self.effort[j] += u * u;
        }
        match self.previous {
            Some((before, _)) => {
                for j in 0..4 {
                    self.variation[j] += (inputs[j] - before[j]).abs();
                }
            }
            None => self.stretch_start = t,
        }
        self.previous = Some((inputs, t));
        if (r[STATUS] as u32) & self.config.saturated_mask != 0 {
            self.saturated += 1;
        }
    }

    /// Adds row `r`'s error of axis `k` to the tracking sums.
    #[inline(always)]
    fn track(&mut self, k: usize, r: &[f64; CORE_COUNT]) {
        let axis = AXES[k];
        let e = axis.error(r[axis.r], r[axis.y]);
        self.tracked[k] += 1;
        self.sum_sq[k] += e * e;
        // `max` without its NaN handling: a NaN |e| is not `>`, as
        // `f64::max` ignores it too.
        if e.abs() > self.max_abs[k] {
            self.max_abs[k] = e.abs();
        }
    }

    /// The scope of row `r`: the previous row's when it has the same
    /// airborne flag, phase and segment ([`super::Scope::row`] reads only
    /// those), else looked up.
    #[inline]
    fn scope(&mut self, r: &[f64; CORE_COUNT]) -> RowScope {
        let key = (r[Z] > super::scope::AIRBORNE_ABOVE, r[PHASE], r[SEGMENT]);
        if let Some((airborne, phase, segment, scope)) = self.scope_of
            && (airborne, phase.to_bits(), segment.to_bits())
                == (key.0, key.1.to_bits(), key.2.to_bits())
        {
            return scope;
        }
        let scope = self.config.scope.row(r);
        self.scope_of = Some((key.0, key.1, key.2, scope));
        scope
    }

    /// The time before which no row can be in the steady-state tail, s: the
    /// tail starts at `t_end − f (t_end − t_airborne)` with `t_end` the last
    /// airborne row's time, which only grows (+∞ before the first airborne
    /// row).
    fn tail_bound(&self) -> f64 {
        if self.airborne == 0 {
            return f64::INFINITY;
        }
        let t = self.last_airborne.1;
        let f = self.config.steady_state_fraction;
        // NOTE: the margin keeps rows the rounding of the bound could drop
        // wrongly; `finish` cuts the tail exactly.
        t - f * (t - self.t_airborne) - 1e-9 * (t.abs() + 1.0)
    }

    /// The steady-state error of axis `k`: the mean error over the tail's
    /// rows (`tail`) that command it, when it has some and their reference
    /// is held (it moves by less than the axis' smallest step).
    fn steady_state_error(tail: &[Sample], k: usize) -> Option<f64> {
        let axis = AXES[k];
        let (mut sum, mut count) = (0.0, 0usize);
        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
        for row in tail {
            if row.commanded.contains(k) {
                sum += axis.error(row.r[k], row.y[k]);
                count += 1;
                low = low.min(row.r[k]);
                high = high.max(row.r[k]);
            }
        }
        let held = high - low < step_min(k);
        (count > 0 && held).then(|| sum / count as f64)
    }

    /// The metrics of the rows pushed.
    ///
    /// # Errors
    ///
    /// [`MetricsError::WindowTooShort`] when fewer than two rows lie in the
    /// window.
    pub fn finish(&self) -> Result<Metrics, MetricsError> {
        if self.jumps.out_of_memory() {
            return Err(MetricsError::OutOfMemory { rows: self.n });
        }
        if self.n < 2 {
            let t_from = self.config.t_from.or(self.first_seen).unwrap_or(0.0);
            return Err(MetricsError::WindowTooShort {
                t_from,
                rows: self.n,
            });
        }
        let (t_from, t_end) = (self.t_first, self.t_last);
        let duration = t_end - t_from;
        // The steady-state tail: the last `steady_state_fraction` of the
        // airborne span, at least one row (the rows on the ground in it
        // command nothing).
        let tail: &[Sample] = if self.airborne > 0 {
            let (last, t_last) = self.last_airborne;
            let t_tail = t_last - self.config.steady_state_fraction * (t_last - self.t_airborne);
            let (samples, base) = self.jumps.samples();
            let samples = &samples[..=last - base];
            let start = samples.partition_point(|r| r.t < t_tail).min(last - base);
            &samples[start..]
        } else {
            &[]
        };
        let axis = |k: usize| {
            let n = self.tracked[k];
            let tracked = n > 0;
            AxisMetrics {
                samples: n,
                rmse: tracked.then(|| (self.sum_sq[k] / n as f64).sqrt()),
                max_abs_error: tracked.then_some(self.max_abs[k]),
                steady_state_error: Self::steady_state_error(tail, k),
                step: self.jumps.since_last(k).and_then(|(s, target)| {
                    step_metrics(s, k, AXES[k].angle, target, &self.config)
                }),
            }
        };
        let airborne = self.airborne > 0;
        let n = self.airborne as f64;
        let per_input = |v: [f64; 4]| Inputs {
            u1: v[0],
            u2: v[1],
            u3: v[2],
            u4: v[3],
        };
        // Written so that a run airborne throughout gets exactly
        // `t_end - t_from`.
        let airborne_time = match self.previous {
            Some((_, t_before)) => self.closed_time + (t_before - self.stretch_start),
            None => self.closed_time,
        };
        let flew = airborne_time > 0.0;
        Ok(Metrics {
            t_from,
            t_end,
            duration,
            samples: self.n,
            airborne_samples: self.airborne,
            airborne_duration: airborne_time,
            axes: Axes {
                x: axis(0),
                y: axis(1),
                z: axis(2),
                roll: axis(3),
                pitch: axis(4),
                yaw: axis(5),
            },
            max_tilt: airborne.then_some(self.max_tilt),
            control_effort_rms: airborne.then(|| per_input(self.effort.map(|s| (s / n).sqrt()))),
            chattering: flew.then(|| per_input(self.variation.map(|s| s / airborne_time))),
            saturated_fraction: airborne.then(|| self.saturated as f64 / n),
            position_max_error: if self.position_rows > 0 {
                self.position_max
            } else {
                f64::NAN
            },
        })
    }
}

impl Recorder for Window {
    #[inline]
    fn record(&mut self, row: &[f64]) {
        self.push(row);
    }
}
