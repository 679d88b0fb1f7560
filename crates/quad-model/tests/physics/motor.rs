//! Motors: first-order lag, ideal motors, command limits.

use nalgebra::Vector3;
use quad_model::{Environment, Params, State};

use crate::common::{no_ground_effect, plant};

fn step_response(start: State) {
    let tau = 0.05;
    let params = Params {
        motor_time_constant: tau,
        ..no_ground_effect()
    };
    let target = 300.0;
    let mut s = start;
    let h = params.hover_rotor_speed();
    s.rotor_speed = [0.0, h, h, h];
    let mut p = plant(params, s);
    let dt = 1e-3;
    let n = (tau / dt).round() as usize;
    for _ in 0..n {
        p.step(&[target, h, h, h], &Environment::CALM, dt);
    }
    let reached = p.state().rotor_speed[0] / target;
    assert!(
        (reached - (1.0 - (-1.0f64).exp())).abs() < 0.01 * 0.632,
        "{reached}"
    );
    assert!((p.state().rotor_speed[1] - h).abs() < 1e-9);
}

#[test]
fn rotor_step_response_reaches_63_percent_at_the_time_constant_in_flight() {
    step_response(State::at_rest(Vector3::new(0.0, 0.0, 100.0)));
}

#[test]
fn rotor_step_response_reaches_63_percent_at_the_time_constant_on_the_ground() {
    let mut s = State::on_ground();
    s.position.z = 0.0;
    step_response(s);
}

#[test]
fn ideal_motors_take_the_clamped_command_at_once() {
    let params = no_ground_effect();
    let mut p = plant(params, State::at_rest(Vector3::new(0.0, 0.0, 10.0)));
    p.step(&[250.0, 1e4, -5.0, f64::NAN], &Environment::CALM, 1e-3);
    assert_eq!(
        p.state().rotor_speed,
        [
            250.0,
            params.rotor_speed_max,
            params.rotor_speed_min,
            params.rotor_speed_min
        ]
    );
}

#[test]
fn lagging_rotor_speeds_stay_within_limits() {
    let params = Params {
        motor_time_constant: 0.01,
        rotor_speed_min: 50.0,
        ..no_ground_effect()
    };
    let mut s = State::at_rest(Vector3::new(0.0, 0.0, 1e3));
    s.rotor_speed = [50.0; 4];
    let mut p = plant(params, s);
    for k in 0..500 {
        let c = if k % 100 < 50 { 1e4 } else { -1e4 };
        p.step(&[c, -c, c, 0.0], &Environment::CALM, 2e-3);
        for w in p.state().rotor_speed {
            assert!((params.rotor_speed_min..=params.rotor_speed_max).contains(&w));
        }
    }
}

#[test]
fn wrench_uses_the_actual_rotor_speeds_not_the_command() {
    let params = Params {
        motor_time_constant: 0.05,
        ..no_ground_effect()
    };
    let mut p = plant(params, State::at_rest(Vector3::new(0.0, 0.0, 10.0)));
    p.step(&[300.0; 4], &Environment::CALM, 1e-3);
    let w = p.state().rotor_speed[0];
    assert!(w > 0.0 && w < 300.0);
    let u = p.wrench();
    assert!((u.u1 - 4.0 * params.thrust_coefficient * w * w).abs() < 1e-12);
    assert!(u.u2.abs() < 1e-15 && u.u3.abs() < 1e-15 && u.u4.abs() < 1e-15);
}

/// Issue 27: asymmetric motors (Gazebo's timeConstantUp/Down): a rotor
/// speeding up follows `1 − exp(−t/τ_up)`, one slowing down
/// `exp(−t/τ_down)`, each to RK4's accuracy, in flight and on the ground.
#[test]
fn rising_and_falling_rotors_follow_their_own_time_constants() {
    let (up, down) = (0.0125, 0.025);
    let params = Params {
        motor_time_constant: up,
        motor_time_constant_falling: Some(down),
        ..no_ground_effect()
    };
    params.validate().unwrap();
    for start in [
        State::at_rest(Vector3::new(0.0, 0.0, 100.0)),
        State::on_ground(),
    ] {
        let (lo, hi) = (100.0, 300.0);
        let mut s = start;
        s.rotor_speed = [lo, hi, lo, hi];
        let mut p = plant(params, s);
        let dt = 1e-4;
        let n = 200; // 20 ms
        for _ in 0..n {
            p.step(&[hi, lo, hi, lo], &Environment::CALM, dt);
        }
        let t = n as f64 * dt;
        let w = p.state().rotor_speed;
        let rising = hi - (hi - lo) * (-t / up).exp();
        let falling = lo + (hi - lo) * (-t / down).exp();
        for (i, want) in [rising, falling, rising, falling].into_iter().enumerate() {
            assert!(
                (w[i] - want).abs() < 1e-6,
                "rotor {}: {} vs {want}",
                i + 1,
                w[i]
            );
        }
    }
}

/// A falling time constant equal to the rising one is the symmetric lag,
/// bit for bit.
#[test]
fn equal_time_constants_are_the_symmetric_lag_bit_for_bit() {
    let sym = Params {
        motor_time_constant: 0.02,
        ..no_ground_effect()
    };
    let same = Params {
        motor_time_constant_falling: Some(0.02),
        ..sym
    };
    let mut s = State::at_rest(Vector3::new(0.0, 0.0, 10.0));
    s.rotor_speed = [200.0, 250.0, 230.0, 210.0];
    let (mut a, mut b) = (plant(sym, s), plant(same, s));
    for k in 0..500 {
        let c = 200.0 + 50.0 * ((k as f64) * 0.05).sin();
        let cmd = [c, 400.0 - c, c + 10.0, 390.0 - c];
        a.step(&cmd, &Environment::CALM, 1e-3);
        b.step(&cmd, &Environment::CALM, 1e-3);
    }
    assert_eq!(a.state(), b.state());
}
