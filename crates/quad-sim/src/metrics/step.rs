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

/// One window row as the end of the run needs it (the step responses and
/// the steady-state tail): `t`, the measured value and the reference of the
/// six axes, and the axes commanded in it (none on the ground).
#[derive(Clone, Copy, Debug)]
pub(super) struct Sample {
    pub(super) t: f64,
    pub(super) y: [f64; 6],
    pub(super) r: [f64; 6],
    pub(super) commanded: AxisSet,
}

/// Whether a change `d` of an axis' reference (`before` and `after` the
/// changes of the rows either side) is a jump, for smallest step `min`.
#[inline]
fn is_jump(d: f64, before: f64, after: f64, ratio: f64, min: f64) -> bool {
    d >= min && d > ratio * before.max(after)
}

/// How often, in window samples, [`Jumps`] looks for samples it no longer
/// needs: the buffer holds at most this many more than it must.
const COMPACT_EVERY: usize = 1024;

/// The step detectors of the six references and the window samples since
/// the earliest of their last steps and of the rows that may still be in
/// the steady-state tail (the window says which: [`Jumps::compact`]).
#[derive(Clone, Debug)]
pub(super) struct Jumps {
    ratio: f64,
    /// Per axis: the reference of the last row r_{i−1}, and the last two
    /// changes d_{i−1}, d_{i−2}.
    r1: [f64; 6],
    d1: [f64; 6],
    d2: [f64; 6],
    /// Some `d1` is at least its axis' smallest step (or NaN): the previous
    /// row may be a jump.
    candidates: bool,
    /// Per axis: the window sample index of the last step.
    start: [Option<usize>; 6],
    /// Per axis: the reference of the last window row that commands it.
    last_commanded: [Option<f64>; 6],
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
    /// A sample could not be kept: memory ran out.
    out_of_memory: bool,
}

impl Jumps {
    /// Detectors with room for `rows` samples.
    pub(super) fn with_capacity(ratio: f64, rows: usize) -> Self {
        Self {
            ratio,
            r1: [0.0; 6],
            d1: [0.0; 6],
            d2: [0.0; 6],
            candidates: false,
            start: [None; 6],
            last_commanded: [None; 6],
            seen: 0,
            previous: None,
            n: 0,
            samples: Vec::with_capacity(rows),
            base: 0,
            out_of_memory: false,
        }
    }

    /// Watches one row of the run; `window` gives the axes it commands when
    /// it is in the metrics window (`None` before the window).
    #[inline(always)]
    pub(super) fn push(&mut self, row: &[f64; CORE_COUNT], window: Option<AxisSet>) {
        let mut r = [0.0; 6];
        for (k, axis) in AXES.iter().enumerate() {
            r[k] = row[axis.r];
        }
        if self.held(&r, window) {
            // No reference moved: every change is +0, no row waits to be
            // decided, and the commanded references are those kept.
            self.d2 = self.d1;
            self.d1 = [0.0; 6];
            self.candidates = false;
        } else {
            self.moved(row, r, window);
        }
        self.seen += 1;
        self.previous = window.map(|commanded| (self.n, commanded));
        if let Some(commanded) = window {
            if self.samples.len() == self.samples.capacity() && !self.grow() {
                self.n += 1;
                return;
            }
            self.samples.push(Sample {
                t: row[crate::channels::T],
                y: AXES.map(|axis| row[axis.y]),
                r,
                commanded,
            });
            self.n += 1;
        }
    }

    /// Doubles the room for samples, `false` (and every later sample
    /// dropped, [`Jumps::out_of_memory`]) when the memory cannot be had: an
    /// allocation that fails is reported, never an abort.
    #[cold]
    fn grow(&mut self) -> bool {
        if !self.out_of_memory && self.samples.try_reserve(self.samples.len().max(64)).is_ok() {
            return true;
        }
        self.out_of_memory = true;
        false
    }

    /// Whether samples were dropped because memory ran out (the metrics
    /// cannot be computed).
    pub(super) fn out_of_memory(&self) -> bool {
        self.out_of_memory
    }

    /// Whether this row (references `r`, in the window with `window`) can
    /// take the fast path of [`Jumps::push`]: the previous row was in the
    /// window with the same commanded axes, its changes `d1` cannot make it
    /// a jump (`candidates`), and no reference moved (bit for bit).
    #[inline]
    fn held(&self, r: &[f64; 6], window: Option<AxisSet>) -> bool {
        let (Some((_, before)), Some(now)) = (self.previous, window) else {
            return false;
        };
        before == now && !self.candidates && r.map(f64::to_bits) == self.r1.map(f64::to_bits)
    }

    /// [`Jumps::push`]'s general path: the changes, the decision on the
    /// previous row, the commanded references.
    fn moved(&mut self, row: &[f64; CORE_COUNT], r: [f64; 6], window: Option<AxisSet>) {
        // Before the first row, the reference is the measured value.
        let before = if self.seen == 0 {
            AXES.map(|axis| row[axis.y])
        } else {
            self.r1
        };
        let mut d = [0.0; 6];
        for (k, axis) in AXES.iter().enumerate() {
            let change = r[k] - before[k];
            d[k] = if axis.angle {
                super::wrap_angle(change)
            } else {
                change
            }
            .abs();
        }
        // The previous row is decided now that its `after` is known.
        if let Some((index, commanded)) = self.previous {
            for (k, start) in self.start.iter_mut().enumerate() {
                if commanded.contains(k)
                    && is_jump(self.d1[k], self.d2[k], d[k], self.ratio, step_min(k))
                {
                    *start = Some(index);
                }
            }
        }
        self.r1 = r;
        self.d2 = self.d1;
        self.d1 = d;
        // NaN counts as a candidate: only the general path decides it.
        self.candidates = d
            .iter()
            .enumerate()
            .any(|(k, &d)| d >= step_min(k) || d.is_nan());
        if let Some(commanded) = window {
            for (k, last) in self.last_commanded.iter_mut().enumerate() {
                if commanded.contains(k) {
                    *last = Some(r[k]);
                }
            }
        }
    }

    /// Whether [`Jumps::compact`] is worth calling now: every
    /// [`COMPACT_EVERY`] samples, not on every row.
    #[inline]
    pub(super) fn compact_due(&self) -> bool {
        self.n % COMPACT_EVERY == 0
    }

    /// Drops the samples before every axis' last step and before
    /// `keep_after` (s: no earlier row can be in the steady-state tail), once
    /// they are many.
    pub(super) fn compact(&mut self, keep_after: f64) {
        let tail_from = self.base + self.samples.partition_point(|s| s.t < keep_after);
        let keep_from = self
            .start
            .iter()
            .map(|start| start.unwrap_or(self.n))
            .fold(tail_from, usize::min);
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
        // The last row is decided now, with nothing after it.
        let start = match self.previous {
            Some((index, commanded))
                if commanded.contains(k)
                    && is_jump(self.d1[k], self.d2[k], 0.0, self.ratio, step_min(k)) =>
            {
                Some(index)
            }
            _ => self.start[k],
        }?;
        Some((&self.samples[start - self.base..], self.last_commanded[k]?))
    }

    /// The samples kept, and the window sample index of the first.
    pub(super) fn samples(&self) -> (&[Sample], usize) {
        (&self.samples, self.base)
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
    // One pass over the commanded samples, in order: q = e/Δ is the error
    // as a fraction of the step (1 at y0, 0 at r_f), `done` = 1 − q the
    // fraction of the step done. Plain flags rather than `Option`s: this
    // loop runs over every sample since the step.
    let band = config.settling_band;
    // The sample before (`t0`, `q0`), for the crossings' interpolation.
    let (mut first_sample, mut t0, mut q0) = (true, 0.0, 0.0);
    // The 10 % and 90 % crossings (the 90 % one from the 10 % sample on).
    let (mut reached10, mut reached90, mut t10, mut t90) = (false, false, 0.0, 0.0);
    let mut overshoot_percent = 0.0_f64;
    // The last sample outside the band (`ti`, `qi`), and the one after it.
    let (mut out, mut back, mut ti, mut qi, mut tj, mut qj) = (false, false, 0.0, 0.0, 0.0, 0.0);
    for x in s {
        if !x.commanded.contains(k) {
            continue;
        }
        let (t, q) = (x.t, error(x.y[k]) / amplitude);
        let done = 1.0 - q;
        let reach = |level: f64| {
            if first_sample {
                t
            } else {
                interpolate(t0, 1.0 - q0, t, done, level)
            }
        };
        if !reached10 && done >= 0.1 {
            (reached10, t10) = (true, reach(0.1));
        }
        if reached10 && !reached90 && done >= 0.9 {
            (reached90, t90) = (true, reach(0.9));
        }
        // `max` without its NaN handling (a NaN is not `>`, as `f64::max`
        // ignores it too).
        let over = (done - 1.0) * 100.0;
        if over > overshoot_percent {
            overshoot_percent = over;
        }
        if q.abs() > band {
            (out, back, ti, qi) = (true, false, t, q);
        } else if out && !back {
            (back, tj, qj) = (true, t, q);
        }
        (first_sample, t0, q0) = (false, t, q);
    }
    let rise_time = reached90.then_some(t90 - t10);
    let settling_time = if !out {
        Some(0.0)
    } else if !back {
        None
    } else {
        // Leaves the band for good between samples i and j.
        let edge = if qi > 0.0 { band } else { -band };
        Some(interpolate(ti, qi, tj, qj, edge) - t_step)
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
