//! Outer and inner loops at separate rates; motors-off resets the controller.

use quad_control::{AttitudeReference, Measurement, PositionReference, Setpoint};
use quad_smc::{Config, Controller, Switching};

use crate::common::at_rest;

#[test]
fn inner_loop_holds_the_outer_demand_between_outer_updates() {
    let mut c = Controller::new(Config::<f64>::tuned()).unwrap();
    let meas = at_rest::<f64>([0.0, 0.0, 1.0]);
    let sp = Setpoint::Position(PositionReference::hold([1.0, 0.0, 1.0], 0.0));
    c.update_outer(&meas, &sp, 0.01);
    let a = c.update_inner(&meas, 0.001);
    for _ in 0..9 {
        let b = c.update_inner(&meas, 0.001);
        assert_eq!(b.attitude_reference, a.attitude_reference);
        assert_eq!(b.loops.x, a.loops.x);
    }
    assert!(a.attitude_reference[1] > 0.0);
}

#[test]
fn controller_starts_with_motors_off() {
    let mut c = Controller::new(Config::<f64>::tuned()).unwrap();
    let out = c.update_inner(&at_rest([0.0; 3]), 0.001);
    assert!(out.status.motors_off);
    assert_eq!(out.rotor_speed, [0.0; 4]);
}

#[test]
fn motors_off_commands_minimum_speed_and_resets_the_integrators() {
    let mut config = Config::<f64>::tuned();
    config.model.rotor_speed_min = 50.0;
    config.switching.attitude = Switching::SuperTwisting {
        alpha: 5.0,
        beta: 10.0,
    };
    let mut c = Controller::new(config).unwrap();
    let mut fresh = Controller::new(config).unwrap();
    let meas = at_rest::<f64>([0.0, 0.0, 1.0]);
    let sp = Setpoint::Attitude(AttitudeReference::hold([0.1, -0.1, 0.2], 1.2));
    for _ in 0..50 {
        c.update(&meas, &sp, 0.001);
    }
    let off = c.update(&meas, &Setpoint::MotorsOff, 0.001);
    assert!(off.status.motors_off);
    assert_eq!(off.rotor_speed, [50.0; 4]);
    assert_eq!(off.u[1..], [0.0; 3]);
    // After motors-off the controller behaves as a fresh one.
    let a = c.update(&meas, &sp, 0.001);
    let b = fresh.update(&meas, &sp, 0.001);
    assert_eq!(a, b);
}

#[test]
fn feedforward_off_ignores_reference_derivatives() {
    let meas = at_rest::<f64>([0.0, 0.0, 1.0]);
    let r = PositionReference {
        position: [0.0, 0.0, 1.0],
        velocity: [1.0, 0.0, 0.0],
        acceleration: [2.0, 0.0, 0.0],
        ..PositionReference::default()
    };
    let mut paper = Controller::new(Config::<f64>::paper()).unwrap();
    let out = paper.update(&meas, &Setpoint::Position(r), 0.01);
    assert_eq!(out.attitude_reference[1], 0.0);
    let mut tuned = Controller::new(Config::<f64>::tuned()).unwrap();
    let out = tuned.update(&meas, &Setpoint::Position(r), 0.01);
    assert!(out.attitude_reference[1] > 0.0);
}

#[test]
fn body_rates_are_converted_to_euler_rates_for_the_laws() {
    // At φ = 0.5 rad, a pure body yaw rate r gives θ̇ = −sφ r (eq. (7)); the
    // pitch loop sees that rate as its error rate.
    let mut c = Controller::new(Config::<f64>::tuned()).unwrap();
    let meas = Measurement::<f64> {
        position: [0.0, 0.0, 1.0],
        attitude: [0.5, 0.0, 0.0],
        body_rate: [0.0, 0.0, 1.0],
        ..Measurement::default()
    };
    let sp = Setpoint::Attitude(AttitudeReference::hold([0.5, 0.0, 0.0], 1.0));
    let out = c.update(&meas, &sp, 0.001);
    assert!((out.loops.pitch.error_rate - 0.5f64.sin()).abs() < 1e-12);
    assert!((out.loops.yaw.error_rate + 0.5f64.cos()).abs() < 1e-12);
}
