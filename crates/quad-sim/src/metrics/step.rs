//! Step responses: the last step of each commanded reference, found online,
//! and the rise time, overshoot and settling time of the response after it.
//!
//! A jump is a row k whose change `d_k = |r_k − r_{k−1}|` of the reference
//! is at least the axis' smallest step ([`step_min`]: 1 cm, 1°) and more
//! than [`MetricsConfig::step_jump_ratio`] times the changes just before
//! and after it (`d_{k−1}`, `d_{k+1}`, zero beyond the run's ends). Every
//! row of the run is watched, the rows before the window too, and before
//! the first row the reference is taken to be the measured value (a run
//! that starts away from its first reference starts with a step). A jump is
//! a *step* when its row is in the window and the axis is commanded there
//! ([`super::scope`]); row k is decided when row k+1 arrives (the last row
//! when the window ends); the last step wins. An axis without one has no
//! step metrics.

use super::scope::{AxisSet, step_min};
use super::{AXES, MetricsConfig, StepMetrics};
use crate::channels::CORE_COUNT;

/// One window row as the step responses need it: `t`, the measured value of
/// the six axes, and the axes commanded in it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sample {
    t: f64,
    y: [f64; 6],
    commanded: AxisSet,
}

/// Per axis: the reference of the last row, the last two changes, the last
/// step and the last commanded reference.
#[derive(Clone, Copy, Debug, Default)]
struct Track {
    /// r_{i−1}.
    r1: f64,
    /// d_{i−1}, d_{i−2}.
    d1: f64,
    d2: f64,
    /// Window sample index of the last step.
    start: Option<usize>,
    /// The reference of the last window row that commands the axis.
    last_commanded: Option<f64>,
}

impl Track {
    /// Whether the row before the newest (change d1, d2 before it) is a
    /// jump, given the change `after` of the newest row.
    #[inline]
    fn is_jump(&self, after: f64, ratio: f64, min: f64) -> bool {
        let d = self.d1;
        d >= min && d > ratio * self.d2.max(after)
    }
}

/// How often, in window samples, [`Jumps`] looks for samples it no longer
/// needs: the buffer holds at most this many more than it must.
const COMPACT_EVERY: usize = 1024;

/// The step detectors of the six references and the window samples since
/// the earliest of their last steps.
#[derive(Clone, Debug)]
pub(super) struct Jumps {
    ratio: f64,
    tracks: [Track; 6],
    /// Rows seen (window or not).
    seen: usize,
    /// The previous row's window sample index and commanded axes, if it was
    /// in the window.
    previous: Option<(usize, AxisSet)>,
    /// Window rows pushed.
    n: usize,
    /// Samples from window row `base` on.
    samples: Vec<Sample>,
    base: usize,
}

impl Jumps {
    /// Detectors with room for `rows` samples.
    pub(super) fn with_capacity(ratio: f64, rows: usize) -> Self {
        Self {
            ratio,
            tracks: [Track::default(); 6],
            seen: 0,
            previous: None,
            n: 0,
            samples: Vec::with_capacity(rows),
            base: 0,
        }
    }

    /// Watches one row of the run; `window` gives the axes it commands when
    /// it is in the metrics window (`None` before the window).
    #[inline]
    pub(super) fn push(&mut self, row: &[f64; CORE_COUNT], window: Option<AxisSet>) {
        let first = self.seen == 0;
        for (k, axis) in AXES.iter().enumerate() {
            let r = row[axis.r];
            let track = &mut self.tracks[k];
            let before = if first { row[axis.y] } else { track.r1 };
            let d = if axis.angle {
                super::wrap_angle(r - before).abs()
            } else {
                (r - before).abs()
            };
            if !first
                && let Some((index, commanded)) = self.previous
                && commanded.contains(k)
                && track.is_jump(d, self.ratio, step_min(k))
            {
                track.start = Some(index);
            }
            track.r1 = r;
            track.d2 = track.d1;
            track.d1 = d;
            if let Some(commanded) = window
                && commanded.contains(k)
            {
                track.last_commanded = Some(r);
            }
        }
        self.seen += 1;
        self.previous = window.map(|commanded| (self.n, commanded));
        if let Some(commanded) = window {
            let mut y = [0.0; 6];
            for (k, axis) in AXES.iter().enumerate() {
                y[k] = row[axis.y];
            }
            self.samples.push(Sample {
                t: row[crate::channels::T],
                y,
                commanded,
            });
            self.n += 1;
            self.compact();
        }
    }

    /// Drops the samples before every axis' last step, once they are many
    /// (looked at every [`COMPACT_EVERY`] samples, not on every row).
    fn compact(&mut self) {
        if self.n % COMPACT_EVERY != 0 {
            return;
        }
        let keep_from = self
            .tracks
            .iter()
            .map(|t| t.start.unwrap_or(self.n))
            .min()
            .unwrap_or(self.n);
        let drop = keep_from - self.base;
        if drop >= 4096 && drop * 2 >= self.samples.len() {
            self.samples.drain(..drop);
            self.base = keep_from;
        }
    }

    /// Axis `k`'s window samples from its last step on, and its final
    /// reference (that of the last row commanding it); `None` without a
    /// step.
    pub(super) fn since_last(&self, k: usize) -> Option<(&[Sample], f64)> {
        let track = &self.tracks[k];
        // The last row is decided now, with nothing after it.
        let start = match self.previous {
            Some((index, commanded))
                if commanded.contains(k) && track.is_jump(0.0, self.ratio, step_min(k)) =>
            {
                Some(index)
            }
            _ => track.start,
        }?;
        Some((&self.samples[start - self.base..], track.last_commanded?))
    }
}

/// The response of axis `k` to the step at the first of `s` towards
/// `target`, over the samples that command the axis; `None` when `|Δ|` is
/// below the axis' smallest step.
pub(super) fn step_metrics(
    s: &[Sample],
    k: usize,
    angle: bool,
    target: f64,
    config: &MetricsConfig,
) -> Option<StepMetrics> {
    let commanded = || s.iter().filter(|x| x.commanded.contains(k));
    let first = commanded().next()?;
    let t_step = first.t;
    let initial = first.y[k];
    // Error to the final reference; progress from y0 towards r_f is Δ - e.
    let error = |y: f64| {
        let e = target - y;
        if angle { super::wrap_angle(e) } else { e }
    };
    let amplitude = error(initial);
    if amplitude.is_nan() || amplitude.abs() < step_min(k) {
        return None;
    }
    // NOTE: `(t, e/Δ)` of each commanded sample, computed once for the
    // passes below (collected once per run, at `finish`, not per row).
    let rows: Vec<(f64, f64)> = commanded()
        .map(|x| (x.t, error(x.y[k]) / amplitude))
        .collect();
    let t = |i: usize| rows[i].0;
    // The error as a fraction of the step, 1 at y0 and 0 at r_f.
    let q = |i: usize| rows[i].1;
    // Fraction of the step done, 0 at y0 and 1 at r_f.
    let done = |i: usize| 1.0 - q(i);
    let len = rows.len();

    let first_reach = |level: f64, from: usize| -> Option<(usize, f64)> {
        (from..len).find(|&i| done(i) >= level).map(|i| {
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

    let overshoot_percent = (0..len)
        .map(|i| (done(i) - 1.0) * 100.0)
        .fold(0.0, f64::max);

    let band = config.settling_band;
    let outside = |i: usize| q(i).abs() > band;
    let settling_time = match (0..len).rev().find(|&i| outside(i)) {
        None => Some(0.0),
        Some(i) if i + 1 == len => None,
        Some(i) => {
            // Leaves the band for good between rows i and i+1.
            let (ei, ej) = (q(i), q(i + 1));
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
