//! The paper's experiments (Figs. 3-6) with Table 2's gains and with the
//! tuned preset, against the paper's claims: steady state "within
//! approximately 0.5 s" for roll, pitch, yaw and altitude (section 4-1) and
//! "within approximately 3 s" for x and y (section 4-2). Where Table 2 cannot
//! meet a claim, the measured settling time must match what its surface
//! slope predicts, ln 50 / λ.

use crate::common::{run, settling, surface_settling};

const PAPER: &str = "controller.preset=\"paper\"";

/// "Within approximately 0.5 s" (section 4-1) with a 10 % margin, s.
const INNER_CLAIM: f64 = 0.55;
const TUNED: &str = "controller.preset=\"tuned\"";

#[test]
fn fig3_table2_attitude_settles_within_half_a_second() {
    let (_, m) = run("fig3-inner-loop", &[PAPER]);
    for (name, axis) in [
        ("roll", &m.axes.roll),
        ("pitch", &m.axes.pitch),
        ("yaw", &m.axes.yaw),
    ] {
        let t = settling(axis, name);
        // Surface slope k = 10: 0.39 s on the surface. Off it the switching
        // term η sign(s) adds to the linear reaching, so the step may settle
        // a little sooner (yaw: 0.37 s) but not by much.
        assert!(t > 0.8 * surface_settling(10.0) && t < 0.5, "{name}: {t} s");
        assert!(
            axis.steady_state_error.unwrap().abs() < 1e-3,
            "{name}: {axis:?}"
        );
    }
}

#[test]
fn fig3_table2_altitude_settles_as_slowly_as_its_slope_k7_predicts() {
    let (_, m) = run("fig3-inner-loop", &[PAPER]);
    let t = settling(&m.axes.z, "z");
    // k7 = 1: ln 50 = 3.9 s on the surface, far from the 0.5 s claim.
    let predicted = surface_settling(1.0);
    assert!(
        t > predicted && t < predicted + 0.4,
        "z settles in {t} s, surface predicts {predicted} s"
    );
}

#[test]
fn fig3_tuned_preset_meets_the_inner_loop_claim() {
    let (_, m) = run("fig3-inner-loop", &[TUNED]);
    // Yaw included: the 0.5 m altitude step takes the rotors' headroom at
    // the same time, and the allocation's bounded yaw/thrust trade with the
    // yaw loop's braking surface share it (docs/reproduction.md).
    for (name, axis) in [
        ("roll", &m.axes.roll),
        ("pitch", &m.axes.pitch),
        ("z", &m.axes.z),
        ("yaw", &m.axes.yaw),
    ] {
        let t = settling(axis, name);
        assert!(t < INNER_CLAIM, "{name}: {t} s");
        assert!(
            axis.step.as_ref().unwrap().overshoot_percent < 10.0,
            "{name}: {axis:?}"
        );
    }
}

#[test]
fn fig4_disturbed_inner_loops_meet_the_claim_with_the_tuned_preset() {
    let (_, m) = run("fig4-inner-loop-disturbed", &[TUNED]);
    for (name, axis) in [
        ("roll", &m.axes.roll),
        ("pitch", &m.axes.pitch),
        ("z", &m.axes.z),
        ("yaw", &m.axes.yaw),
    ] {
        let t = settling(axis, name);
        assert!(t < INNER_CLAIM, "{name}: {t} s");
    }
    assert!(
        m.axes.z.steady_state_error.unwrap().abs() < 0.01,
        "{:?}",
        m.axes.z
    );
}

/// Fig. 4 without its wind and noise: the plant 15 % heavier than the
/// controller's model is the only disturbance left, a matched one.
const FIG4_MASS_ONLY: [&str; 10] = [
    PAPER,
    "wind.mean=[0,0,0]",
    "wind.gust=[]",
    "wind.dryden.wind_speed_20ft=0",
    "noise.position.sigma=[0,0,0]",
    "noise.velocity.sigma=[0,0,0]",
    "noise.attitude.sigma=[0,0,0]",
    "noise.body_rate.sigma=[0,0,0]",
    "sim.duration=12",
    "mission[1].duration=11",
];

/// The steady altitude error (m) of Fig. 4 under the mass mismatch alone,
/// Table 2's gains and the altitude switching gain `eta` (m/s², None: the
/// preset's).
fn fig4_mass_only_altitude_error(eta: Option<f64>) -> f64 {
    let mut sets: Vec<String> = FIG4_MASS_ONLY.iter().map(|s| s.to_string()).collect();
    if let Some(eta) = eta {
        sets.push(format!("controller.gains.z.switching={eta}"));
    }
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    run("fig4-inner-loop-disturbed", &sets)
        .1
        .axes
        .z
        .steady_state_error
        .unwrap()
}

#[test]
fn fig4_table2_altitude_rejects_the_mass_mismatch_with_eq27s_switching_gain_k8() {
    // A plant 15 % heavier than the model needs a commanded acceleration
    // d = g (m_p / m_c − 1) = 1.51 m/s² more than the model's hover. At rest
    // off the surface the law gives z̈_cmd = (1 + λκ) e + η sign(e), so an
    // equilibrium e = (d − η) / (1 + λκ) exists only while η < d. Eq. (27)'s
    // switching gain is k8 = 2 > d: no equilibrium off the surface, the loop
    // slides, and on s = 0 the error decays as exp(−λ t) (λ = k7 = 1, 11 s
    // after the step: e^-11 of it is left). Sampled at the altitude loop's
    // period T = 5 ms, sign switching slides only in a band: s moves by
    // (±η − d) T per update, so it stays within (η + d) T of 0 and its mean
    // within half of that; the error e = −s/λ on the surface keeps that
    // bias divided by λ (the quasi-sliding band of discrete-time SMC).
    let (g, mp, mc, lambda, kappa, eta, period) = (9.8, 0.75, 0.65, 1.0, 2.0, 2.0, 0.005);
    let d = g * (mp / mc - 1.0);
    let band = (eta + d) * period / (2.0 * lambda);
    let preset = fig4_mass_only_altitude_error(None);
    assert!(
        preset.abs() < band,
        "z error with η = k8: {preset} m, quasi-sliding band {band} m"
    );
    // Below d the closed form holds: η = 1 (the k7 that the attitude and
    // position pattern λ = η would give) and η = 1.3.
    for eta in [1.0, 1.3] {
        let expected = (d - eta) / (1.0 + lambda * kappa);
        let sse = fig4_mass_only_altitude_error(Some(eta));
        assert!(
            (sse - expected).abs() < 0.02 * expected,
            "η = {eta}: z error {sse} m, closed form {expected} m"
        );
    }
}

#[test]
fn fig5_table2_position_settles_as_slowly_as_its_slope_k9_predicts() {
    let (_, m) = run("fig5-outer-loop", &[PAPER]);
    let predicted = surface_settling(1.0);
    for (name, axis) in [("x", &m.axes.x), ("y", &m.axes.y)] {
        let t = settling(axis, name);
        // k9 = k11 = 1: 3.9 s on the surface; the claim of 3 s is not met.
        assert!(
            t > 3.0 && (t - predicted).abs() < 0.4,
            "{name}: {t} s, surface predicts {predicted} s"
        );
        assert!(
            axis.step.as_ref().unwrap().overshoot_percent < 2.0,
            "{name}: {axis:?}"
        );
    }
}

#[test]
fn fig5_tuned_preset_meets_the_outer_loop_claim() {
    let (_, m) = run("fig5-outer-loop", &[TUNED]);
    for (name, axis) in [("x", &m.axes.x), ("y", &m.axes.y)] {
        let t = settling(axis, name);
        assert!(t < 3.0, "{name}: {t} s");
        assert!(
            axis.steady_state_error.unwrap().abs() < 1e-3,
            "{name}: {axis:?}"
        );
    }
    // Time-scale separation: the attitude loop is the fast inner loop.
    let tilt = m.max_tilt.unwrap();
    assert!(tilt <= 30f64.to_radians() + 0.01, "tilt limit: {tilt}");
}

#[test]
fn fig6_disturbed_position_steps_settle_within_three_seconds_with_the_tuned_preset() {
    let (_, m) = run("fig6-outer-loop-disturbed", &[TUNED]);
    for (name, axis) in [("x", &m.axes.x), ("y", &m.axes.y)] {
        let t = settling(axis, name);
        assert!(t < 3.0, "{name}: {t} s");
        assert!(
            axis.steady_state_error.unwrap().abs() < 0.02,
            "{name}: {axis:?}"
        );
    }
    assert!(m.axes.z.max_abs_error.unwrap() < 0.05, "{:?}", m.axes.z);
}

#[test]
fn fig6_table2_gains_reject_the_disturbances_but_settle_slowly() {
    let (_, m) = run("fig6-outer-loop-disturbed", &[PAPER]);
    for (name, axis) in [("x", &m.axes.x), ("y", &m.axes.y)] {
        let t = settling(axis, name);
        assert!(t > 3.0 && t < 5.0, "{name}: {t} s");
        assert!(
            axis.steady_state_error.unwrap().abs() < 0.02,
            "{name}: {axis:?}"
        );
    }
}
