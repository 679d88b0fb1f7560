//! Pure roll, pitch and yaw torques give the angular acceleration τ / I at
//! the start; thrust tilts as the conventions say.

use nalgebra::Vector3;
use quad_model::{Environment, Params, State, derivative};

use crate::common::{no_ground_effect, plant};

fn gyro_off() -> Params {
    Params {
        rotor_inertia: 0.0,
        ..no_ground_effect()
    }
}

fn at(speeds: [f64; 4]) -> State {
    let mut s = State::at_rest(Vector3::new(0.0, 0.0, 10.0));
    s.rotor_speed = speeds;
    s
}

fn check(speeds: [f64; 4], expected: Vector3<f64>) {
    let params = gyro_off();
    let d = derivative(&params, &at(speeds), &speeds, &Environment::CALM);
    assert!(
        (d.body_rate - expected).amax() < 1e-12 * expected.amax(),
        "{:?} vs {expected:?}",
        d.body_rate
    );
    // One plant step from rest: only one rate grows, linearly.
    let mut p = plant(params, at(speeds));
    let dt = 1e-3;
    p.step(&speeds, &Environment::CALM, dt);
    assert!((p.state().body_rate - expected * dt).amax() < 1e-9 * expected.amax() * dt);
}

#[test]
fn roll_torque_from_rotors_4_and_2_gives_tau_over_ixx() {
    // The sum of the pair's squared speeds is kept at 2 h², so neither the
    // thrust nor the yaw torque changes.
    let (p, h) = (gyro_off(), gyro_off().hover_rotor_speed());
    let e = 0.1 * h * h;
    let tau = p.arm_length * p.thrust_coefficient * 2.0 * e;
    let (lo, hi) = ((h * h - e).sqrt(), (h * h + e).sqrt());
    check([h, lo, h, hi], Vector3::new(tau / p.inertia.x, 0.0, 0.0));
}

#[test]
fn pitch_torque_from_rotors_1_and_3_gives_tau_over_iyy() {
    // The sum of the pair's squared speeds is kept at 2 h², so neither the
    // thrust nor the yaw torque changes.
    let (p, h) = (gyro_off(), gyro_off().hover_rotor_speed());
    let e = 0.1 * h * h;
    let tau = p.arm_length * p.thrust_coefficient * 2.0 * e;
    let (lo, hi) = ((h * h - e).sqrt(), (h * h + e).sqrt());
    check([hi, h, lo, h], Vector3::new(0.0, tau / p.inertia.y, 0.0));
}

#[test]
fn yaw_torque_from_rotor_drag_uses_d_and_gives_tau_over_izz() {
    let (p, h, e) = (gyro_off(), gyro_off().hover_rotor_speed(), 10.0);
    // Rotors 2 and 4 (clockwise) faster: the reaction turns the body
    // counter-clockwise, positive yaw.
    let tau = 2.0 * p.torque_coefficient * ((h + e) * (h + e) - (h - e) * (h - e));
    check(
        [h - e, h + e, h - e, h + e],
        Vector3::new(0.0, 0.0, tau / p.inertia.z),
    );
}

#[test]
fn disturbance_torque_gives_tau_over_i_on_each_axis() {
    let params = gyro_off();
    let env = Environment {
        torque: Vector3::new(0.01, -0.02, 0.003),
        ..Environment::CALM
    };
    let d = derivative(&params, &at([0.0; 4]), &[0.0; 4], &env);
    let expected = env.torque.component_div(&params.inertia);
    assert!((d.body_rate - expected).amax() < 1e-15);
}

#[test]
fn positive_roll_tilts_thrust_towards_minus_y_and_positive_pitch_towards_plus_x() {
    let params = no_ground_effect();
    let h = params.hover_rotor_speed();
    let mut s = at([h; 4]).with_euler(0.1, 0.0, 0.0);
    let d = derivative(&params, &s, &[h; 4], &Environment::CALM);
    assert!((d.velocity.y + params.gravity * 0.1f64.sin()).abs() < 1e-12);
    assert!(d.velocity.x.abs() < 1e-15);
    s = s.with_euler(0.0, 0.1, 0.0);
    let d = derivative(&params, &s, &[h; 4], &Environment::CALM);
    assert!((d.velocity.x - params.gravity * 0.1f64.sin()).abs() < 1e-12);
    assert!(d.velocity.y.abs() < 1e-15);
}

#[test]
fn euler_rates_of_a_pure_yaw_rate_turn_nose_towards_plus_y() {
    let params = no_ground_effect();
    let mut s = at([0.0; 4]);
    s.body_rate = Vector3::new(0.0, 0.0, 1.0);
    let mut p = plant(params, s);
    for _ in 0..10 {
        p.step(&[0.0; 4], &Environment::CALM, 0.01);
    }
    let e = p.state().euler();
    assert!((e.yaw - 0.1).abs() < 1e-10);
    assert!(e.roll.abs() < 1e-15 && e.pitch.abs() < 1e-15);
    assert!((p.state().attitude * Vector3::x()).y > 0.0);
}
