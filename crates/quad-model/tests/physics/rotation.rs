//! Rigid-body rotation: a torque-free body conserves its world angular
//! momentum and kinetic energy; the gyroscopic rotor torque is `−ω × h_r`.

use nalgebra::Vector3;
use quad_model::{Environment, Params, State, derivative};

use crate::common::{body_momentum_world, no_ground_effect, plant};

fn energy(params: &Params, s: &State) -> f64 {
    0.5 * s.body_rate.dot(&params.inertia.component_mul(&s.body_rate))
}

#[test]
fn torque_free_tumbling_body_conserves_angular_momentum_and_energy() {
    let params = no_ground_effect();
    // Spin mostly about x_b, the intermediate principal axis (Iyy < Ixx <
    // Izz): the body tumbles (Dzhanibekov), a strongly nonlinear motion.
    let mut s0 = State::at_rest(Vector3::new(0.0, 0.0, 1e4)).with_euler(0.3, -0.2, 0.5);
    s0.body_rate = Vector3::new(4.0, 0.1, 0.2);
    let (l0, e0) = (body_momentum_world(&params, &s0), energy(&params, &s0));
    let mut p = plant(params, s0);
    let mut max_rate_y: f64 = 0.0;
    for _ in 0..10_000 {
        p.step(&[0.0; 4], &Environment::CALM, 1e-3);
        let s = p.state();
        max_rate_y = max_rate_y.max(s.body_rate.y.abs());
        let dl = (body_momentum_world(&params, s) - l0).norm() / l0.norm();
        let de = (energy(&params, s) - e0).abs() / e0;
        assert!(dl < 1e-9 && de < 1e-9, "dL {dl:e}, dE {de:e}");
    }
    assert!(max_rate_y > 1.0, "the body did not tumble");
}

#[test]
fn gyroscopic_torque_matches_closed_form_of_eq_9() {
    let params = Params {
        rotor_inertia: 6e-5,
        ..no_ground_effect()
    };
    let w = [200.0, 260.0, 210.0, 240.0];
    let mut s = State::at_rest(Vector3::new(0.0, 0.0, 10.0));
    s.rotor_speed = w;
    s.body_rate = Vector3::new(1.5, -2.0, 0.7);
    let (p, q, r) = (s.body_rate.x, s.body_rate.y, s.body_rate.z);
    let [ixx, iyy, izz] = [params.inertia.x, params.inertia.y, params.inertia.z];
    let (l, b, d, jr) = (
        params.arm_length,
        params.thrust_coefficient,
        params.torque_coefficient,
        params.rotor_inertia,
    );
    let sq = |x: f64| x * x;
    let omega_r = -w[0] + w[1] - w[2] + w[3];
    // Eq. (9) written with body rates: +J_r q Ω_r in roll, −J_r p Ω_r in pitch.
    let expected = Vector3::new(
        (q * r * (iyy - izz) + jr * q * omega_r + l * b * (sq(w[3]) - sq(w[1]))) / ixx,
        (p * r * (izz - ixx) - jr * p * omega_r + l * b * (sq(w[0]) - sq(w[2]))) / iyy,
        (p * q * (ixx - iyy) + d * (-sq(w[0]) + sq(w[1]) - sq(w[2]) + sq(w[3]))) / izz,
    );
    let got = derivative(&params, &s, &w, &Environment::CALM).body_rate;
    assert!(
        (got - expected).amax() < 1e-12 * expected.amax(),
        "{got:?} vs {expected:?}"
    );
}

#[test]
fn body_and_rotors_conserve_total_angular_momentum_without_external_torque() {
    // Rotors 1, 3 at one speed and 2, 4 at another: no roll or pitch torque,
    // Ω_r ≠ 0; a disturbance torque cancels the rotors' yaw drag torque. Then
    // nothing external acts on body + rotors about the centre of gravity, and
    // R_WB (I ω + h_r) with h_r = −J_r Ω_r z_b is conserved. With the opposite
    // gyroscopic sign it drifts at about |ω| |h_r| ≈ 1e-3 N·m.
    let params = Params {
        rotor_inertia: 6e-5,
        ..no_ground_effect()
    };
    let w = [200.0, 260.0, 200.0, 260.0];
    let omega_r = -w[0] + w[1] - w[2] + w[3];
    let yaw = params.torque_coefficient * (-w[0] * w[0] + w[1] * w[1] - w[2] * w[2] + w[3] * w[3]);
    let env = Environment {
        torque: Vector3::new(0.0, 0.0, -yaw),
        ..Environment::CALM
    };
    let mut s0 = State::at_rest(Vector3::new(0.0, 0.0, 1e3)).with_euler(0.2, 0.1, 0.0);
    s0.rotor_speed = w;
    s0.body_rate = Vector3::new(2.0, -1.0, 0.5);
    let total = |s: &State| {
        body_momentum_world(&params, s)
            + s.attitude * Vector3::new(0.0, 0.0, -params.rotor_inertia * omega_r)
    };
    let l0 = total(&s0);
    let mut p = plant(params, s0);
    for _ in 0..2000 {
        p.step(&w, &env, 1e-3);
        let dl = (total(p.state()) - l0).norm() / l0.norm();
        assert!(dl < 1e-9, "dL {dl:e}");
    }
    // The body momentum alone is not conserved: the rotors' share matters.
    let body = body_momentum_world(&params, p.state()) - body_momentum_world(&params, &s0);
    assert!(body.norm() > 1e-4 * l0.norm());
}
