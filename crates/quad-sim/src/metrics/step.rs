//! Step responses: the last jump of each reference, found online, and the
//! rise time, overshoot and settling time of the response after it.
//!
//! A jump is a row k whose change `d_k = |r_k − r_{k−1}|` of the reference
//! is above rounding (`1e-9` relative plus `1e-12` absolute) and more than
//! [`MetricsConfig::step_jump_ratio`] times the changes just before and
//! after it (`d_{k−1}`, `d_{k+1}`, zero beyond the window's ends). Row k is
//! decided when row k+1 arrives (the last row when the window ends); the
//! last jump wins, the window's first row without one.

use super::{AXES, MetricsConfig, StepMetrics};
use crate::channels::{CORE_COUNT, T};

/// Values kept per buffered row: `t`, then the measured value of the six
/// axes.
type Sample = [f64; 7];

/// Per axis: the reference of the last two rows and their changes.
#[derive(Clone, Copy, Debug, Default)]
struct Track {
    /// r_{i−1}, r_{i−2}.
    r1: f64,
    r2: f64,
    /// d_{i−1}, d_{i−2}.
    d1: f64,
    d2: f64,
    /// Window row index of the last jump (0: none yet).
    start: usize,
}

impl Track {
    /// Whether row `k = i − 1` (r1, its change d1) is a jump, given the
    /// change `after` of the row following it.
    fn is_jump(&self, k: usize, after: f64, ratio: f64) -> bool {
        let d = self.d1;
        if d > 0.0 {
            let tiny = 1e-9 * self.r1.abs().max(self.r2.abs()) + 1e-12;
            let before = if k >= 2 { self.d2 } else { 0.0 };
            d > tiny && d > ratio * before.max(after)
        } else {
            false
        }
    }
}

/// The jump detectors of the six references and the samples since the
/// earliest of their last jumps.
#[derive(Clone, Debug)]
pub(super) struct Jumps {
    ratio: f64,
    tracks: [Track; 6],
    /// Rows pushed.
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
            n: 0,
            samples: Vec::with_capacity(rows),
            base: 0,
        }
    }

    /// Adds window row `i = n` (row indices of [`crate::channels`]).
    pub(super) fn push(&mut self, row: &[f64; CORE_COUNT]) {
        let i = self.n;
        let mut sample = [0.0; 7];
        sample[0] = row[T];
        for (k, axis) in AXES.iter().enumerate() {
            let r = row[axis.r];
            let track = &mut self.tracks[k];
            let d = if i >= 1 { (r - track.r1).abs() } else { 0.0 };
            if i >= 2 && track.is_jump(i - 1, d, self.ratio) {
                track.start = i - 1;
            }
            track.r2 = track.r1;
            track.r1 = r;
            track.d2 = track.d1;
            track.d1 = d;
            sample[1 + k] = row[axis.y];
        }
        self.samples.push(sample);
        self.n += 1;
        self.compact();
    }

    /// Drops the samples before every axis' last jump, once they are many.
    fn compact(&mut self) {
        let keep_from = self.tracks.iter().map(|t| t.start).min().unwrap_or(0);
        let drop = keep_from - self.base;
        if drop >= 4096 && drop * 2 >= self.samples.len() {
            self.samples.drain(..drop);
            self.base = keep_from;
        }
    }

    /// Axis `k`'s samples from its last jump on, and its final reference
    /// (the last row's, `r1`);
    /// `None` without rows.
    pub(super) fn since_last(&self, k: usize) -> Option<(&[Sample], f64)> {
        if self.n == 0 {
            return None;
        }
        let track = &self.tracks[k];
        // The last row is decided now, with nothing after it.
        let last = self.n - 1;
        let start = if last >= 1 && track.is_jump(last, 0.0, self.ratio) {
            last
        } else {
            track.start
        };
        Some((&self.samples[start - self.base..], track.r1))
    }
}

/// The response of axis `k` (sample column `1 + k`) to the step at the
/// first of `s` towards `target`; `None` when `|Δ| < min_step`.
pub(super) fn step_metrics(
    s: &[Sample],
    k: usize,
    angle: bool,
    target: f64,
    config: &MetricsConfig,
) -> Option<StepMetrics> {
    let y = |i: usize| s[i][1 + k];
    let t = |i: usize| s[i][0];
    let t_step = t(0);
    let initial = y(0);
    // Error to the final reference; progress from y0 towards r_f is Δ - e.
    let e = |i: usize| {
        let e = target - y(i);
        if angle { super::wrap_angle(e) } else { e }
    };
    let amplitude = e(0);
    if amplitude.is_nan() || amplitude.abs() < config.min_step {
        return None;
    }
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
