//! Parameter and state validation: errors name the field.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quad_model::{Environment, ParamError, Params, Plant, State};

fn state_error(state: State) -> ParamError {
    Plant::new(Params::paper(), state).unwrap_err()
}

fn field_of(e: &ParamError) -> &'static str {
    match e {
        ParamError::NotFinite { field, .. }
        | ParamError::OutOfRange { field, .. }
        | ParamError::Inconsistent { field, .. }
        | ParamError::InvalidState { field, .. } => field,
        _ => "?",
    }
}

#[test]
fn invalid_params_are_rejected_by_name() {
    let params = Params {
        mass: -1.0,
        ..Params::paper()
    };
    let e = Plant::new(params, State::on_ground()).unwrap_err();
    assert_eq!(field_of(&e), "mass");
    assert!(e.to_string().contains("`mass`"));
}

#[test]
fn initial_state_below_the_ground_is_rejected_naming_position_z() {
    let e = state_error(State::at_rest(Vector3::new(0.0, 0.0, -0.1)));
    assert!(matches!(
        e,
        ParamError::InvalidState {
            field: "position.z",
            ..
        }
    ));
    assert_eq!(
        e.to_string(),
        "state `position.z` must be at least 0 (above the ground), got -0.1"
    );
}

#[test]
fn non_finite_state_components_are_rejected_by_name() {
    let mut s = State::on_ground();
    s.velocity.y = f64::NAN;
    assert_eq!(field_of(&state_error(s)), "velocity.y");
    let mut s = State::on_ground();
    s.body_rate.z = f64::INFINITY;
    assert_eq!(field_of(&state_error(s)), "body_rate.z");
}

#[test]
fn rotor_speed_outside_limits_is_rejected_by_name() {
    let mut s = State::on_ground();
    s.rotor_speed[2] = 500.0;
    assert_eq!(field_of(&state_error(s)), "rotor_speed[2]");
    s.rotor_speed[2] = -1.0;
    assert_eq!(field_of(&state_error(s)), "rotor_speed[2]");
}

#[test]
fn non_unit_quaternion_is_rejected() {
    let mut s = State::on_ground();
    s.attitude = UnitQuaternion::new_unchecked(Quaternion::new(2.0, 0.0, 0.0, 0.0));
    assert_eq!(field_of(&state_error(s)), "attitude");
}

#[test]
fn set_state_validates_and_reset_returns_to_the_start() {
    let start = State::at_rest(Vector3::new(0.0, 0.0, 3.0));
    let mut p = Plant::new(Params::paper(), start).unwrap();
    p.step(&[0.0; 4], &Environment::CALM, 0.01);
    let before = *p.state();
    assert!(
        p.set_state(State::at_rest(Vector3::new(0.0, 0.0, -1.0)))
            .is_err()
    );
    assert_eq!(*p.state(), before);
    p.set_state(State::at_rest(Vector3::new(0.0, 0.0, 7.0)))
        .unwrap();
    assert_eq!(p.state().position.z, 7.0);
    assert!((p.time() - 0.01).abs() < 1e-15);
    p.reset();
    assert_eq!(*p.state(), start);
    assert_eq!(p.time(), 0.0);
}

#[test]
fn non_positive_dt_leaves_the_plant_unchanged() {
    let mut p = Plant::new(Params::paper(), State::at_rest(Vector3::new(0.0, 0.0, 3.0))).unwrap();
    let before = *p.state();
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        p.step(&[0.0; 4], &Environment::CALM, dt);
    }
    assert_eq!(*p.state(), before);
    assert_eq!(p.time(), 0.0);
}
