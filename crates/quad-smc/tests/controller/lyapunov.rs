//! V = ½(e² + s²) decreases monotonically outside the boundary layer, on a
//! double integrator that is exactly the controller's model of one axis.

use quad_control::{AttitudeReference, Measurement, Setpoint};
use quad_smc::{AxisGains, Config, Controller, SlidingAxis, Switching};

/// Exact zero-order-hold step of ẍ = a over dt.
fn step(x: &mut f64, v: &mut f64, a: f64, dt: f64) {
    *x += *v * dt + 0.5 * a * dt * dt;
    *v += a * dt;
}

fn switchings() -> [(Switching<f64>, f64); 3] {
    [
        (Switching::Sign, 0.0),
        (
            Switching::Saturation {
                boundary_layer: 0.2,
            },
            0.2,
        ),
        (
            Switching::Tanh {
                boundary_layer: 0.2,
            },
            0.2,
        ),
    ]
}

/// Runs one axis from (x0, v0) to the reference x_d = 1 for 5/min(λ, κ) s
/// (V̇ ≤ −2 min(λ, κ) V, so V falls by at least e^-10) and
/// checks V_{k+1} < V_k whenever |s_k| lies outside the boundary layer
/// (for `sign`, outside the band η·dt that one step can cross).
fn descent(gains: AxisGains<f64>, sw: Switching<f64>, layer: f64, x0: f64, v0: f64) {
    let dt = 1e-5;
    let mut axis = SlidingAxis::new(gains, sw);
    let (mut x, mut v) = (x0, v0);
    let band = layer.max(10.0 * gains.switching * dt);
    let mut prev: Option<(f64, f64)> = None;
    let v0_lyap = axis.update(1.0 - x, -v, 0.0, dt).lyapunov;
    let t_end = 5.0 / gains.slope.min(gains.linear);
    for _ in 0..(t_end / dt) as usize {
        let st = axis.update(1.0 - x, -v, 0.0, dt);
        if let Some((v_prev, s_prev)) = prev {
            if s_prev.abs() > band && v_prev > 1e-12 {
                assert!(
                    st.lyapunov < v_prev,
                    "{sw:?}: V rose {v_prev} -> {}",
                    st.lyapunov
                );
            }
        }
        prev = Some((st.lyapunov, st.sliding));
        step(&mut x, &mut v, st.acceleration, dt);
    }
    let v_end = axis.update(1.0 - x, -v, 0.0, dt).lyapunov;
    assert!(v_end < 1e-3 * v0_lyap, "{sw:?}: V {v0_lyap} -> {v_end}");
}

#[test]
fn lyapunov_function_decreases_outside_the_boundary_layer() {
    for (sw, layer) in switchings() {
        for gains in [
            AxisGains::from_paper_pair(10.0, 20.0),
            AxisGains::new(12.0, 20.0, 2.0),
            AxisGains::new(2.5, 3.0, 0.5),
        ] {
            descent(gains, sw, layer, 0.0, 0.0);
            descent(gains, sw, layer, 3.0, -4.0);
        }
    }
}

#[test]
fn lyapunov_derivative_matches_its_closed_form() {
    // V̇ = −λ e² − κ s² − η s sw(s), evaluated by a central difference.
    let gains = AxisGains::new(4.0, 6.0, 1.5);
    for (sw, _) in switchings() {
        let mut axis = SlidingAxis::new(gains, sw);
        let (x, v, dt) = (0.3, 0.7, 1e-6);
        let st = axis.update(1.0 - x, -v, 0.0, dt);
        let (mut x1, mut v1) = (x, v);
        step(&mut x1, &mut v1, st.acceleration, dt);
        let st1 = axis.update(1.0 - x1, -v1, 0.0, dt);
        let vdot = (st1.lyapunov - st.lyapunov) / dt;
        let s = st.sliding;
        let swv = match sw {
            Switching::Sign => s.signum(),
            Switching::Saturation { boundary_layer } => (s / boundary_layer).clamp(-1.0, 1.0),
            Switching::Tanh { boundary_layer } => (s / boundary_layer).tanh(),
            Switching::SuperTwisting { .. } => unreachable!(),
        };
        let e = st.error;
        let expected = -4.0 * e * e - 6.0 * s * s - 1.5 * s * swv;
        assert!(
            (vdot - expected).abs() < 1e-4 * expected.abs(),
            "{sw:?}: {vdot} vs {expected}"
        );
    }
}

#[test]
fn full_controller_roll_lyapunov_decreases_on_a_roll_only_rigid_body() {
    // Roll only, level pitch and yaw: p = φ̇ and Ixx φ̈ = τφ exactly, so the
    // rigid body is the controller's own model of the roll axis.
    for (sw, layer) in switchings() {
        let mut config = Config::<f64>::tuned();
        config.switching.attitude = sw;
        let ixx = config.model.ixx;
        let eta = config.gains.roll.switching;
        let mut c = Controller::new(config).unwrap();
        let sp = Setpoint::Attitude(AttitudeReference::hold([0.2, 0.0, 0.0], 1.0));
        let dt = 1e-5;
        let (mut phi, mut p) = (0.0, 0.0);
        let band = layer.max(10.0 * eta * dt);
        let mut prev: Option<(f64, f64)> = None;
        for _ in 0..(0.5 / dt) as usize {
            let meas = Measurement {
                position: [0.0, 0.0, 1.0],
                attitude: [phi, 0.0, 0.0],
                body_rate: [p, 0.0, 0.0],
                ..Measurement::default()
            };
            let out = c.update(&meas, &sp, dt);
            assert!(!out.status.rotor_saturated, "{:?}", out.status);
            let st = out.loops.roll;
            if let Some((v_prev, s_prev)) = prev {
                if s_prev.abs() > band && v_prev > 1e-12 {
                    assert!(
                        st.lyapunov < v_prev,
                        "{sw:?}: V rose {v_prev} -> {}",
                        st.lyapunov
                    );
                }
            }
            prev = Some((st.lyapunov, st.sliding));
            step(&mut phi, &mut p, out.u[1] / ixx, dt);
        }
        assert!((phi - 0.2).abs() < 1e-3, "{sw:?}: φ = {phi}");
    }
}
