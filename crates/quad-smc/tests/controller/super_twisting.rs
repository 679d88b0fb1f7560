//! Super-twisting drives s to (near) zero in finite time on a double
//! integrator with a bounded matched disturbance of bounded derivative.

use quad_smc::{AxisGains, SlidingAxis, Switching};

#[test]
fn super_twisting_reaches_the_surface_in_finite_time_despite_a_disturbance() {
    // d(t) = D sin(ω t): |ḋ| ≤ L = D ω = 6.
    let (amp, omega) = (2.0f64, 3.0f64);
    let l = amp * omega;
    // Levant (1993): β > L, α² ≥ 4 L (β + L) / (β − L).
    let beta = 1.5 * l;
    let alpha = (4.0 * l * (beta + l) / (beta - l)).sqrt() * 1.05;
    let gains = AxisGains::new(10.0, 20.0, 1.0);
    let mut axis = SlidingAxis::new(gains, Switching::SuperTwisting { alpha, beta });
    let dt = 1e-5;
    let (mut x, mut v, mut t) = (0.0f64, 0.0f64, 0.0f64);
    let mut reached: Option<f64> = None;
    let mut worst_after = 0.0f64;
    while t < 4.0 {
        let st = axis.update(0.5 - x, -v, 0.0, dt);
        if st.sliding.abs() < 1e-3 {
            reached.get_or_insert(t);
        }
        if t > 2.0 {
            worst_after = worst_after.max(st.sliding.abs());
        }
        let a = st.acceleration + amp * (omega * t).sin();
        x += v * dt + 0.5 * a * dt * dt;
        v += a * dt;
        t += dt;
    }
    let reached = reached.expect("s reached the surface");
    assert!(reached < 2.0, "reached at {reached} s");
    assert!(worst_after < 1e-4, "|s| after 2 s up to {worst_after}");
    assert!((x - 0.5).abs() < 1e-4, "x = {x}");
}

#[test]
fn sign_switching_below_the_disturbance_does_not_reach_the_surface() {
    // The same disturbance with a first-order switching gain η < D: the
    // contrast that shows what the super-twisting integrator buys.
    let (amp, omega) = (2.0, 3.0);
    let gains = AxisGains::new(10.0, 0.001, 0.5);
    let mut axis = SlidingAxis::new(gains, Switching::Sign);
    let dt = 1e-5;
    let (mut x, mut v, mut t) = (0.0f64, 0.0f64, 0.0f64);
    let mut worst_after = 0.0f64;
    while t < 4.0 {
        let st = axis.update(0.5 - x, -v, 0.0, dt);
        if t > 2.0 {
            worst_after = worst_after.max(st.sliding.abs());
        }
        let a = st.acceleration + amp * (omega * t).sin();
        x += v * dt + 0.5 * a * dt * dt;
        v += a * dt;
        t += dt;
    }
    assert!(worst_after > 1e-2, "|s| stayed at {worst_after}");
}
