//! Hover: rotor speeds `sqrt(m g / 4 b)` hold position and attitude.

use nalgebra::Vector3;
use quad_model::{Environment, Params, State};

use crate::common::{no_ground_effect, plant, run};

fn hover_holds(params: Params) {
    let w = params.hover_rotor_speed();
    let start = Vector3::new(1.0, -2.0, 5.0);
    let mut s0 = State::at_rest(start).with_euler(0.0, 0.0, 0.7);
    s0.rotor_speed = [w; 4];
    let mut p = plant(params, s0);
    run(&mut p, &[w; 4], &Environment::CALM, 1e-3, 10_000);
    let s = p.state();
    assert!((p.time() - 10.0).abs() < 1e-9);
    assert!(
        (s.position - start).amax() < 1e-9,
        "drift {:?}",
        s.position - start
    );
    assert!(s.velocity.amax() < 1e-9);
    assert!(s.attitude.angle_to(&s0.attitude) < 1e-9);
    assert!(s.body_rate.amax() < 1e-9);
}

#[test]
fn hover_rotor_speeds_hold_position_and_attitude_for_10_s() {
    hover_holds(no_ground_effect());
}

#[test]
fn hover_holds_with_motor_lag_and_gyroscopic_rotors() {
    hover_holds(Params {
        motor_time_constant: 0.03,
        ..quad_model::Params {
            ground_effect: false,
            ..Params::os4()
        }
    });
}
