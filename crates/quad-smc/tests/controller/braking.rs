//! The yaw loop's braking surface `s = −ė − σ(e)`,
//! `σ(e) = sign(e) min(λ |e|, √(2 α_b |e|))` (docs/control-law.md,
//! section 1): the linear surface near the reference, a braking parabola
//! beyond `|e| = 2 α_b / λ²`, and V = ½ (e² + s²) still decreasing.

use approx::assert_relative_eq;
use quad_smc::{AxisGains, SlidingAxis, Switching};

const SAT: Switching<f64> = Switching::Saturation {
    boundary_layer: 0.2,
};

fn gains() -> AxisGains<f64> {
    AxisGains::new(14.0, 20.0, 10.0)
}

#[test]
fn zero_braking_and_small_errors_keep_the_linear_surface_bit_for_bit() {
    let g = gains();
    let mut linear = SlidingAxis::new(g, SAT);
    let mut off = SlidingAxis::new(g, SAT).with_braking(0.0);
    let mut braking = SlidingAxis::new(g, SAT).with_braking(10.0);
    // 2 α_b / λ² = 0.102 rad: within it the two surfaces are one.
    for (e, e_dot) in [(0.1, -0.3), (-0.05, 2.0), (0.0, 0.0), (0.5, 1.0)] {
        let a = linear.update(e, e_dot, 0.3, 1e-3);
        assert_eq!(off.update(e, e_dot, 0.3, 1e-3), a);
        if e.abs() <= 2.0 * 10.0 / (14.0 * 14.0) {
            assert_eq!(braking.update(e, e_dot, 0.3, 1e-3), a);
        }
    }
}

#[test]
fn on_the_parabola_the_command_brakes_at_alpha_b() {
    // s = 0 with |e| beyond the linear region: ė = −√(2 α_b e), and
    // ẍ = ẍ_d + σ'(e) ė + e − κ s + reach(0) = −α_b + e (σ' = α_b / σ).
    let (alpha, e) = (10.0, 0.4);
    let mut axis = SlidingAxis::new(gains(), SAT).with_braking(alpha);
    let e_dot = -(2.0 * alpha * e).sqrt();
    let st = axis.update(e, e_dot, 0.0, 1e-3);
    assert!(st.sliding.abs() < 1e-12);
    assert_relative_eq!(st.acceleration, -alpha + e, max_relative = 1e-12);
    // At rest, s = −√(2 α_b e) and the command accelerates toward the
    // reference: e + κ √(2 α_b e) + η.
    let st = axis.update(e, 0.0, 0.0, 1e-3);
    assert_relative_eq!(st.sliding, -(2.0 * alpha * e).sqrt(), max_relative = 1e-12);
    assert_relative_eq!(
        st.acceleration,
        e + 20.0 * (2.0 * alpha * e).sqrt() + 10.0,
        max_relative = 1e-12
    );
}

/// A rest-to-rest step of 0.5 on ẍ = clip(a, a_max), exact zero-order hold
/// at 1 kHz, for 3 s; returns the overshoot (fraction of the step), the 2 %
/// settling time (s), and whether V = ½ (e² + s²) fell at every unsaturated
/// step with |s| outside 1.5 times the boundary layer.
fn step_response(axis: &mut SlidingAxis<f64>, a_max: f64) -> (f64, f64, bool) {
    let dt = 1e-3;
    let (mut x, mut v) = (0.0_f64, 0.0_f64);
    let (mut peak, mut settled) = (0.0_f64, 0.0);
    let mut descent = true;
    let mut prev: Option<(f64, f64, bool)> = None;
    for k in 0..3000 {
        let st = axis.update(0.5 - x, -v, 0.0, dt);
        if (0.5 - x).abs() > 0.01 {
            settled = (k + 1) as f64 * dt;
        }
        let a = st.acceleration.clamp(-a_max, a_max);
        if let Some((v_prev, s_prev, free)) = prev {
            if free && s_prev.abs() > 0.3 && st.lyapunov >= v_prev {
                descent = false;
            }
        }
        prev = Some((st.lyapunov, st.sliding, a == st.acceleration));
        x += v * dt + 0.5 * a * dt * dt;
        v += a * dt;
        peak = peak.max(x);
    }
    ((peak - 0.5) / 0.5, settled, descent)
}

#[test]
fn with_limited_authority_the_parabola_stops_where_the_linear_surface_overshoots() {
    // 8 rad/s² of authority: the linear surface asks for λ |e| = 7 rad/s at
    // e = 0.5 rad, which takes 3 rad to stop; the parabola with α_b = 0.8
    // of the authority never asks for more than it can stop.
    let a_max = 8.0;
    let (overshoot_linear, settled_linear, _) =
        step_response(&mut SlidingAxis::new(gains(), SAT), a_max);
    let mut braking = SlidingAxis::new(gains(), SAT).with_braking(0.8 * a_max);
    let (overshoot, settled, _) = step_response(&mut braking, a_max);
    assert!(overshoot_linear > 0.1, "linear: {overshoot_linear}");
    assert!(overshoot < 0.01, "braking: {overshoot}");
    // Bang-bang, the fastest any law can do: 2 √(0.5 / a_max) = 0.5 s.
    let bang_bang = 2.0 * (0.5 / a_max).sqrt();
    assert!(settled < 1.1 * bang_bang, "{settled} s");
    assert!(settled_linear > 1.3 * bang_bang, "{settled_linear} s");
    // With the authority to follow it, V decreases outside the layer.
    for start in [10.0, 3.0] {
        let mut axis = SlidingAxis::new(gains(), SAT).with_braking(start);
        assert!(step_response(&mut axis, 1e6).2, "α_b = {start}");
    }
}
