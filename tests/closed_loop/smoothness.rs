//! The flagship mission (`scenarios/full-mission.toml`: Dryden wind, sensor
//! noise, take-off to landing) flies smoothly with its estimator, and tracks
//! no worse than without it: the same flight with `estimator.kind = "none"`
//! is the comparison, flown here too.

use crate::common::run;
use quad_sim::channels::{PITCH_REF, ROLL_REF, T, W1_CMD, W4_CMD, Z};
use quad_sim::metrics::position_error;

/// Airborne: above 2 cm (the plant rests at z = 0).
const AIRBORNE: f64 = 0.02;

/// What the test measures over the airborne rows of a 1 kHz log.
#[derive(Debug)]
struct Smoothness {
    /// Fraction of rows with a rotor commanded to its lower limit (0 rad/s).
    rotor_floor: f64,
    /// RMS of the roll and pitch references above 20 Hz, rad (the larger).
    reference_jitter: f64,
    /// RMS and largest distance to the position reference, m.
    tracking_rms: f64,
    tracking_max: f64,
}

/// A second-order Butterworth high-pass at `cutoff` Hz for samples `dt` s
/// apart (bilinear transform, prewarped): the part of a signal above the
/// cutoff.
fn high_pass(x: &[f64], cutoff: f64, dt: f64) -> Vec<f64> {
    let k = (std::f64::consts::PI * cutoff * dt).tan();
    let q = std::f64::consts::FRAC_1_SQRT_2;
    let norm = 1.0 / (1.0 + k / q + k * k);
    let (b0, b1, b2) = (norm, -2.0 * norm, norm);
    let (a1, a2) = (2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm);
    let (mut x1, mut x2, mut y1, mut y2) = (x[0], x[0], 0.0, 0.0);
    x.iter()
        .map(|&x0| {
            let y0 = b0 * x0 + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
            (x2, x1, y2, y1) = (x1, x0, y1, y0);
            y0
        })
        .collect()
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn fly(estimator: &str) -> Smoothness {
    let (flight, _) = run(
        "full-mission",
        &[
            "output.decimation=1",
            &format!("estimator.kind=\"{estimator}\""),
        ],
    );
    let rows: Vec<&[f64]> = flight.log.rows().filter(|r| r[Z] > AIRBORNE).collect();
    let dt = rows[1][T] - rows[0][T];
    let floor = rows
        .iter()
        .filter(|r| r[W1_CMD..=W4_CMD].iter().any(|w| *w <= 0.0))
        .count();
    let jitter = [ROLL_REF, PITCH_REF].map(|c| {
        rms(&high_pass(
            &rows.iter().map(|r| r[c]).collect::<Vec<_>>(),
            20.0,
            dt,
        ))
    });
    let errors: Vec<f64> = rows.iter().map(|r| position_error(r)).collect();
    Smoothness {
        rotor_floor: floor as f64 / rows.len() as f64,
        reference_jitter: jitter[0].max(jitter[1]),
        tracking_rms: rms(&errors),
        tracking_max: errors.iter().copied().fold(0.0, f64::max),
    }
}

#[test]
fn the_full_mission_flies_smoothly_with_its_estimator_and_tracks_no_worse() {
    let with = fly("complementary");
    let without = fly("none");
    // The figures of docs/reproduction.md ("A whole mission").
    println!("with: {with:?}\nwithout: {without:?}");
    // Without the estimator the 1 cm position noise drives the rotors to
    // their floor and the attitude reference chatters: the test can tell.
    assert!(without.rotor_floor > 0.01, "without: {without:?}");
    assert!(
        without.reference_jitter > 1f64.to_radians(),
        "without: {without:?}"
    );
    // With it: no rotor at its lower limit in flight, and less than 1° RMS
    // of the references above 20 Hz.
    assert_eq!(with.rotor_floor, 0.0, "with: {with:?}");
    assert!(with.reference_jitter < 1f64.to_radians(), "with: {with:?}");
    // Tracking no worse.
    assert!(
        with.tracking_rms <= without.tracking_rms && with.tracking_max <= without.tracking_max,
        "with: {with:?}, without: {without:?}"
    );
}

#[test]
fn the_high_pass_passes_fast_and_stops_slow_sines() {
    // Its gain at 5, 20 and 100 Hz against the Butterworth magnitude
    // 1/√(1 + (fc/f)⁴) (to 2 %, warping at dt = 1 ms included).
    let dt = 0.001;
    for (f, want) in [
        (5.0, 0.0624),
        (20.0, std::f64::consts::FRAC_1_SQRT_2),
        (100.0, 0.9992),
    ] {
        let x: Vec<f64> = (0..20_000)
            .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 * dt).sin())
            .collect();
        let y = high_pass(&x, 20.0, dt);
        let gain = rms(&y[10_000..]) / rms(&x[10_000..]);
        assert!(
            (gain - want).abs() < 0.02 * want.max(0.1),
            "{f} Hz: gain {gain}, want {want}"
        );
    }
}
