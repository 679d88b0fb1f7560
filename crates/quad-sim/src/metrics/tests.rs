//! The metrics of synthetic responses match their closed forms, and the
//! online window gives the numbers of a pass over the whole log.

use std::f64::consts::{PI, TAU};

use super::*;
use crate::channels::{
    CORE_COUNT, Layout, PITCH, ROLL, STATUS, T, U3, X, X_REF, Y, Y_REF, YAW, YAW_REF, Z, Z_REF,
};

const DT: f64 = 1e-3;

/// A log of `n` rows at 1 kHz whose column `c` is `f(c, t)`.
fn log_of(n: usize, f: impl Fn(usize, f64) -> f64) -> Log {
    let mut log = Log::with_capacity(Layout::new(&[]), n);
    for k in 0..n {
        let t = k as f64 * DT;
        let mut row = [0.0; CORE_COUNT];
        for (c, v) in row.iter_mut().enumerate() {
            *v = f(c, t);
        }
        row[T] = t;
        log.push(&row);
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
    let y = compute_default(&smooth).axes.y.step.unwrap();
    assert_eq!(y.t_step, 0.0, "a smooth move has no jump");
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
    // The default mask is quad-control's Status::SATURATED (bits 0 and 1).
    assert_eq!(compute_default(&log).saturated_fraction, 1.0);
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
    // position_max_error is not in the JSON: it reads back as NaN.
    assert!(back.position_max_error.is_nan() && !text.contains("position_max_error"));
    m.axes.x.rmse = 0.0;
    m.position_max_error = 0.0;
    let mut back = back;
    back.axes.x.rmse = 0.0;
    back.position_max_error = 0.0;
    assert_eq!(back, m);
}

/// The definitions of the module doc, computed the obvious way over the
/// whole log (backwards search for the last jump, the tail found after the
/// fact): an independent reference for the online window's bookkeeping.
mod reference {
    use super::*;

    pub fn last_jump(w: &[&[f64]], c: usize, ratio: f64) -> usize {
        let change = |k: usize| (w[k][c] - w[k - 1][c]).abs();
        (1..w.len())
            .rev()
            .find(|&k| {
                let d = change(k);
                let tiny = 1e-9 * w[k][c].abs().max(w[k - 1][c].abs()) + 1e-12;
                let before = if k >= 2 { change(k - 1) } else { 0.0 };
                let after = if k + 1 < w.len() { change(k + 1) } else { 0.0 };
                d > 0.0 && d > tiny && d > ratio * before.max(after)
            })
            .unwrap_or(0)
    }

    pub fn steady_state_error(w: &[&[f64]], y: usize, r: usize, fraction: f64) -> f64 {
        let (t0, t1) = (w[0][T], w[w.len() - 1][T]);
        let t_tail = t1 - fraction * (t1 - t0);
        let tail: Vec<f64> = w
            .iter()
            .filter(|row| row[T] >= t_tail)
            .map(|row| row[r] - row[y])
            .collect();
        tail.iter().sum::<f64>() / tail.len() as f64
    }
}

#[test]
fn online_window_finds_the_reference_last_jumps_and_tails() {
    // 30 000 rows (enough to compact the step buffer) with steps of the
    // references at different rows, ramps and noise-like wiggles.
    let wiggle = |t: f64, k: f64| 1e-3 * (37.0 * t + k).sin();
    let log = log_of(30_001, |c, t| match c {
        X_REF => f64::from(u8::from(t >= 5.0)) * 2.0,
        X => (2.0 * (1.0 - (-(t - 5.0).max(0.0) / 0.3).exp())) + wiggle(t, 1.0),
        Y_REF => {
            if t >= 12.0 {
                -1.5
            } else if t >= 3.0 {
                1.0
            } else {
                0.0
            }
        }
        Y => (t / 30.0) + wiggle(t, 2.0),
        Z_REF => 1.0 + 0.01 * t,
        Z => 1.0 + 0.01 * t - 0.02 * (-t).exp(),
        ROLL_REF => f64::from(u8::from(t >= 29.0)) * 0.1,
        ROLL => wiggle(t, 3.0),
        YAW_REF => 0.5,
        YAW => 0.5 * (1.0 - (-t / 0.2).exp()),
        _ => 0.0,
    });
    for from in [None, Some(0.0), Some(4.0), Some(20.0)] {
        let config = MetricsConfig {
            t_from: from,
            ..MetricsConfig::default()
        };
        let m = compute(&log, &config).unwrap();
        let w: Vec<&[f64]> = log
            .rows()
            .filter(|r| from.is_none_or(|f| r[T] >= f))
            .collect();
        let axes = [
            (&m.axes.x, X, X_REF),
            (&m.axes.y, Y, Y_REF),
            (&m.axes.z, Z, Z_REF),
            (&m.axes.roll, ROLL, ROLL_REF),
        ];
        for (axis, y, r) in axes {
            let k0 = reference::last_jump(&w, r, config.step_jump_ratio);
            let step = axis.step.as_ref().unwrap();
            assert_eq!(step.t_step, w[k0][T], "from {from:?}, column {y}");
            assert_eq!(step.initial, w[k0][y]);
            let sse = reference::steady_state_error(&w, y, r, config.steady_state_fraction);
            assert!(
                (axis.steady_state_error - sse).abs() <= 1e-12 * (1.0 + sse.abs()),
                "{} vs {sse}",
                axis.steady_state_error
            );
        }
    }
}
