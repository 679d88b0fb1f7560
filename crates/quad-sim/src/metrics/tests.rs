//! The metrics of synthetic responses match their closed forms, and the
//! online window gives the numbers of a pass over the whole log.

use std::f64::consts::{PI, TAU};

use super::*;
use crate::channels::{
    CORE_COUNT, Layout, PHASE, PITCH, PITCH_REF, ROLL, SEGMENT, STATUS, T, U3, X, X_REF, Y, Y_REF,
    YAW, YAW_REF, Z, Z_REF,
};

const DT: f64 = 1e-3;

/// The altitude added to `z` and `z_ref` of [`log_of`]'s rows, m: the
/// vehicle is airborne.
const ALT: f64 = 10.0;

/// A log of `n` rows at 1 kHz whose column `c` is `f(c, t)`, hovering at
/// [`ALT`] above `z` (phase `Hovering`, segment 0).
fn log_of(n: usize, f: impl Fn(usize, f64) -> f64) -> Log {
    raw_log(n, |c, t| match c {
        Z | Z_REF => ALT + f(c, t),
        PHASE => 2.0,
        _ => f(c, t),
    })
}

/// A log of `n` rows at 1 kHz whose column `c` is exactly `f(c, t)`.
fn raw_log(n: usize, f: impl Fn(usize, f64) -> f64) -> Log {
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
    assert_eq!(step.initial, ALT);
    assert_eq!(step.target, ALT + delta);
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
        assert!((x.rmse.unwrap() - e.abs()).abs() < 1e-12);
        assert!((x.max_abs_error.unwrap() - e.abs()).abs() < 1e-12);
        // A ramp is not held: no steady-state error.
        assert_eq!(x.steady_state_error, None);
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
    let (chattering, effort) = (m.chattering.unwrap(), m.control_effort_rms.unwrap());
    assert!(
        (chattering.u3 - 4.0 * a * f).abs() < 1e-3 * 4.0 * a * f,
        "{}",
        chattering.u3
    );
    assert!((effort.u3 - a / 2f64.sqrt()).abs() < 1e-3);
    assert_eq!(chattering.u1, 0.0);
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
    let y = compute_default(&smooth).axes.y;
    assert_eq!(y.step, None, "a smooth move has no step");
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
    assert_eq!(m.axes.z.rmse, Some(0.0));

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
    assert!((yaw.rmse.unwrap() - 0.02).abs() < 1e-12);
    assert!((yaw.steady_state_error.unwrap() - 0.02).abs() < 1e-12);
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
    assert!((m.max_tilt.unwrap() - (0.3f64.cos() * 0.4f64.cos()).acos()).abs() < 1e-12);
    assert!((m.saturated_fraction.unwrap() - 0.25).abs() < 1e-12);
    // The default mask is quad-control's Status::SATURATED (bits 0 and 1).
    assert_eq!(compute_default(&log).saturated_fraction, Some(1.0));
}

#[test]
fn metrics_round_trip_through_json_with_nulls() {
    let log = z_step(1001, 1.0, |t| 0.5 * t);
    let mut m = compute_default(&log);
    m.axes.x.rmse = None;
    let text = serde_json::to_string_pretty(&m).unwrap();
    assert!(text.contains("\"settling_time\": null"), "{text}");
    assert!(text.contains("\"rmse\": null"), "{text}");
    assert!(text.contains("\"roll\""));
    let back: Metrics = serde_json::from_str(&text).unwrap();
    assert_eq!(back.axes.x.rmse, None);
    // position_max_error is not in the JSON: it reads back as NaN.
    assert!(back.position_max_error.is_nan() && !text.contains("position_max_error"));
    m.position_max_error = 0.0;
    let mut back = back;
    back.position_max_error = 0.0;
    assert_eq!(back, m);
}

/// The definitions of docs/metrics.md, computed the obvious way over the
/// whole log (backwards search for the last step, the tail found after the
/// fact): an independent reference for the online window's bookkeeping.
mod reference {
    use super::*;

    /// The last step of reference column `c` (measured column `y`) among
    /// rows `from..` of `rows`: a change of at least `min`, over `ratio`
    /// times its neighbours', the reference before row 0 being `y`.
    pub fn last_step(rows: &[&[f64]], from: usize, c: usize, y: usize, min: f64) -> Option<usize> {
        let change = |k: usize| {
            if k == 0 {
                (rows[0][c] - rows[0][y]).abs()
            } else {
                (rows[k][c] - rows[k - 1][c]).abs()
            }
        };
        (from..rows.len()).rev().find(|&k| {
            let d = change(k);
            let before = if k >= 1 { change(k - 1) } else { 0.0 };
            let after = if k + 1 < rows.len() {
                change(k + 1)
            } else {
                0.0
            };
            d >= min && d > 10.0 * before.max(after)
        })
    }

    /// The mean error over the last `fraction` of the window `w`, if the
    /// reference is held there.
    pub fn steady_state_error(
        w: &[&[f64]],
        y: usize,
        r: usize,
        fraction: f64,
        min: f64,
    ) -> Option<f64> {
        let (t0, t1) = (w[0][T], w[w.len() - 1][T]);
        let t_tail = t1 - fraction * (t1 - t0);
        let tail: Vec<&&[f64]> = w.iter().filter(|row| row[T] >= t_tail).collect();
        let refs = tail.iter().map(|row| row[r]);
        let spread =
            refs.clone().fold(f64::NEG_INFINITY, f64::max) - refs.fold(f64::INFINITY, f64::min);
        let sum: f64 = tail.iter().map(|row| row[r] - row[y]).sum();
        (spread < min).then(|| sum / tail.len() as f64)
    }
}

#[test]
fn online_window_finds_the_reference_last_steps_and_tails() {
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
    let all: Vec<&[f64]> = log.rows().collect();
    for from in [None, Some(0.0), Some(4.0), Some(20.0)] {
        let config = MetricsConfig {
            t_from: from,
            ..MetricsConfig::default()
        };
        let m = compute(&log, &config).unwrap();
        let start = all
            .iter()
            .position(|r| from.is_none_or(|f| r[T] >= f))
            .unwrap();
        let w = &all[start..];
        let axes = [
            (&m.axes.x, X, X_REF, 0.01),
            (&m.axes.y, Y, Y_REF, 0.01),
            (&m.axes.z, Z, Z_REF, 0.01),
            (&m.axes.roll, ROLL, ROLL_REF, PI / 180.0),
            (&m.axes.yaw, YAW, YAW_REF, PI / 180.0),
        ];
        for (axis, y, r, min) in axes {
            let k0 = reference::last_step(&all, start, r, y, min);
            match (&axis.step, k0) {
                (Some(step), Some(k0)) => {
                    assert_eq!(step.t_step, all[k0][T], "from {from:?}, column {y}");
                    assert_eq!(step.initial, all[k0][y]);
                }
                (None, None) => {}
                (step, k0) => panic!("from {from:?}, column {y}: {step:?} vs {k0:?}"),
            }
            let sse = reference::steady_state_error(w, y, r, config.steady_state_fraction, min);
            match (axis.steady_state_error, sse) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} vs {b}")
                }
                (None, None) => {}
                (a, b) => panic!("from {from:?}, column {y}: {a:?} vs {b:?}"),
            }
        }
        // y's last step, at 12 s, is before a window from 20 s.
        let y_step = m.axes.y.step.as_ref().map(|s| s.t_step);
        if from.is_some_and(|f| f > 12.0) {
            assert_eq!(y_step, None);
        } else {
            assert!((y_step.unwrap() - 12.0).abs() < 1e-9);
        }
    }
}

/// A flight that takes off from and lands on the ground, with a wild roll
/// reference on the ground (the tilt limit, as at a real touchdown): the
/// rows on the ground count for nothing.
#[test]
fn the_ground_before_take_off_and_after_touchdown_does_not_count() {
    // 0-1 s on the ground (Idle, then TakingOff), 1-9 s airborne at 1 m
    // with a constant 0.01 rad roll error, 9-10 s on the ground again
    // (Landing, then Landed) with roll_ref = 0.5 rad.
    let log = raw_log(10_001, |c, t| {
        let flying = (1.0..9.0).contains(&t);
        match c {
            Z | Z_REF if flying => 1.0,
            ROLL_REF if flying => 0.01,
            ROLL_REF => 0.5,
            PITCH_REF if t >= 9.0 => -0.14,
            PHASE if t < 0.5 => 0.0,
            PHASE if t < 1.0 => 1.0,
            PHASE if t < 9.5 => 5.0,
            PHASE => 6.0,
            U3 if !flying => 7.0,
            STATUS if !flying => 1.0,
            _ => 0.0,
        }
    });
    let m = compute_default(&log);
    assert_eq!(m.samples, 10_001);
    assert_eq!(m.airborne_samples, 8000);
    assert!((m.airborne_duration - 7.999).abs() < 1e-9);
    let roll = &m.axes.roll;
    assert_eq!(roll.samples, 8000);
    assert!((roll.max_abs_error.unwrap() - 0.01).abs() < 1e-15);
    assert!((roll.rmse.unwrap() - 0.01).abs() < 1e-15);
    assert!((roll.steady_state_error.unwrap() - 0.01).abs() < 1e-15);
    // The held -8 deg pitch reference after touchdown is no steady-state
    // error; the roll reference's jump on the ground is no step.
    assert_eq!(m.axes.pitch.steady_state_error, Some(0.0));
    assert!(roll.step.is_none() && m.axes.pitch.step.is_none());
    assert_eq!(m.saturated_fraction, Some(0.0));
    assert_eq!(m.chattering.unwrap().u3, 0.0);
    assert_eq!(m.max_tilt, Some(0.0));
}

#[test]
fn the_tail_is_the_end_of_the_airborne_span_after_a_long_time_landed() {
    // 1-21 s airborne with a roll error growing as 0.01 + 0.001 t rad, then
    // 19 s landed (more rows than the window keeps without a reason, so its
    // samples are compacted while on the ground) with another reference.
    // (A bound on the tail taken from the latest row rather than the latest
    // airborne row would drop the tail there.)
    // The tail is the last 5 % of the airborne span, [20.0, 20.999] s: its
    // mean error is 0.01 + 0.001 * 20.4995 rad.
    // No reference jumps while airborne, so no step keeps samples.
    let log = raw_log(40_001, |c, t| {
        let flying = (1.0..21.0).contains(&t);
        match c {
            Z if flying => 1.0,
            Z_REF => 1.0,
            ROLL_REF if t < 21.0 => 0.01 + 0.001 * t,
            ROLL_REF => 0.3,
            PHASE if t < 1.0 => 1.0,
            PHASE if flying => 2.0,
            PHASE => 6.0,
            _ => 0.0,
        }
    });
    let m = compute_default(&log);
    assert_eq!(m.airborne_samples, 20_000);
    let expected = 0.01 + 0.001 * 20.4995;
    let roll = m.axes.roll.steady_state_error.unwrap();
    assert!((roll - expected).abs() < 1e-9, "{roll} against {expected}");
    // A reference that moves in the tail is not held.
    let log = raw_log(40_001, |c, t| {
        let flying = (1.0..21.0).contains(&t);
        match c {
            Z | Z_REF if flying => 1.0,
            ROLL_REF if flying => 0.1 * t,
            PHASE if flying => 2.0,
            PHASE => 6.0,
            _ => 0.0,
        }
    });
    assert_eq!(compute_default(&log).axes.roll.steady_state_error, None);
}

/// An attitude step references z, roll, pitch and yaw only: x and y have
/// no metrics (the paper's Fig. 3), and a ground-only log has none at all.
#[test]
fn axes_without_a_reference_have_no_metrics() {
    use quad_guidance::Segment;
    let segments: [Segment<f64>; 1] = [Segment::AttitudeStep {
        attitude: [0.1, 0.0, 0.0],
        z: 10.0,
        duration: 1.0,
    }];
    let scope = Scope::of_mission(&segments, &[0]);
    let config = MetricsConfig {
        scope,
        ..MetricsConfig::default()
    };
    let log = log_of(2001, |c, t| match c {
        X => 3.0 * t,
        Y => -t,
        ROLL_REF => 0.1,
        ROLL => 0.1 * (1.0 - (-t / 0.1).exp()),
        SEGMENT => 0.0,
        _ => 0.0,
    });
    let m = compute(&log, &config).unwrap();
    for a in [&m.axes.x, &m.axes.y] {
        assert_eq!(
            (
                a.samples,
                a.rmse,
                a.max_abs_error,
                a.steady_state_error,
                &a.step
            ),
            (0, None, None, None, &None)
        );
    }
    let step = m.axes.roll.step.as_ref().unwrap();
    assert!((step.rise_time.unwrap() - 0.1 * 9f64.ln()).abs() < 1e-5);
    assert!(m.axes.z.rmse.is_some() && m.axes.yaw.rmse.is_some());
    assert!(m.position_max_error.is_nan(), "x, y not commanded");

    let ground = raw_log(100, |c, _| if c == PHASE { 2.0 } else { 0.0 });
    let m = compute_default(&ground);
    assert_eq!(m.airborne_samples, 0);
    assert_eq!((m.max_tilt, m.saturated_fraction), (None, None));
    assert!(m.chattering.is_none() && m.control_effort_rms.is_none());
    assert!(
        m.axes
            .iter()
            .all(|(_, a)| a.rmse.is_none() && a.step.is_none())
    );
}

/// A jump below the smallest step (1 cm, 1 deg) is no step, however it
/// stands out: a 1 mm "step" has no overshoot.
#[test]
fn a_millimetre_jump_is_no_step() {
    for (size, stepped) in [(0.001, false), (0.009, false), (0.0101, true)] {
        let log = log_of(3001, |c, t| match c {
            X_REF if t >= 1.0 => size,
            // Underdamped: 50 % overshoot on the first swing.
            X if t >= 1.0 => size * (1.0 - (-(t - 1.0) / 0.1).exp() * (30.0 * (t - 1.0)).cos()),
            _ => 0.0,
        });
        let x = compute_default(&log).axes.x;
        assert_eq!(x.step.is_some(), stepped, "{size}");
    }
    assert_eq!(scope::STEP_MIN_POSITION, 0.01);
    assert!((scope::STEP_MIN_ANGLE.to_degrees() - 1.0).abs() < 1e-12);
}
