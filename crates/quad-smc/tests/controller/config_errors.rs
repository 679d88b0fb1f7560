//! Configuration errors name the offending field.

use quad_control::ModelError;
use quad_smc::{Config, ConfigError, Controller, ReferenceDerivative, Switching};

fn err(config: Config<f64>) -> String {
    Controller::new(config).unwrap_err().to_string()
}

#[test]
fn negative_gain_names_the_gain() {
    let mut c = Config::<f64>::tuned();
    c.gains.roll.slope = -1.0;
    assert_eq!(err(c), "gain `roll.slope` must be positive, got -1");
    let mut c = Config::<f64>::paper();
    c.gains.y.linear = 0.0;
    assert_eq!(err(c), "gain `y.linear` must be positive, got 0");
    let mut c = Config::<f64>::paper();
    c.gains.z.switching = f64::NAN;
    assert_eq!(err(c), "gain `z.switching` must be positive, got NaN");
    let mut c = Config::<f64>::paper();
    c.gains.pitch.slope = 1e9;
    assert!(err(c).contains("`pitch.slope`"));
}

#[test]
fn bad_model_parameter_names_the_field() {
    let mut c = Config::<f64>::tuned();
    c.model.mass = 0.0;
    assert_eq!(err(c), "`model.mass` must be positive and finite, got 0");
    let mut c = Config::<f64>::tuned();
    c.model.rotor_inertia = -1e-6;
    assert!(err(c).starts_with("`model.rotor_inertia` must be non-negative"));
    let mut c = Config::<f64>::tuned();
    c.model.rotor_speed_min = 500.0;
    assert!(err(c).contains("`model.rotor_speed_min`"));
    let mut c = Config::<f64>::tuned();
    c.model.rotor_speed_max = 100.0;
    assert!(matches!(
        Controller::new(c).unwrap_err(),
        ConfigError::Model(ModelError::CannotHover { .. })
    ));
}

#[test]
fn bad_switching_and_limits_name_the_field() {
    let mut c = Config::<f64>::tuned();
    c.switching.altitude = Switching::SuperTwisting {
        alpha: 1.0,
        beta: 1.0,
    };
    assert_eq!(
        err(c),
        "`switching.altitude`: super-twisting is only available for the attitude loop"
    );
    let mut c = Config::<f64>::tuned();
    c.switching.position = Switching::Tanh {
        boundary_layer: -0.1,
    };
    assert!(err(c).starts_with("`switching.position.boundary_layer`"));
    let mut c = Config::<f64>::tuned();
    c.switching.attitude = Switching::SuperTwisting {
        alpha: 1.0,
        beta: 0.0,
    };
    assert!(err(c).starts_with("`switching.attitude.beta`"));
    let mut c = Config::<f64>::tuned();
    c.tilt_max = 2.0;
    assert_eq!(err(c), "`tilt_max` must be in (0, π/2) rad, got 2");
    let mut c = Config::<f64>::tuned();
    c.attitude_reference_derivative = ReferenceDerivative::Filtered {
        time_constant: -1.0,
    };
    assert!(err(c).contains("`attitude_reference_derivative.time_constant`"));
}

#[test]
fn bad_yaw_trade_and_braking_name_the_field() {
    let mut c = Config::<f64>::tuned();
    c.yaw_trade_lower = -0.1;
    assert_eq!(err(c), "`yaw_trade_lower` must be in [0, 10], got -0.1");
    let mut c = Config::<f64>::tuned();
    c.yaw_braking = f64::INFINITY;
    assert_eq!(err(c), "`yaw_braking` must be in [0, 1e4] rad/s², got inf");
    let mut c = Config::<f64>::tuned();
    c.yaw_braking = 2e4;
    assert!(err(c).starts_with("`yaw_braking` must be in [0, 1e4]"));
    // The in-flight floor plus the raise must stay below hover thrust.
    let mut c = Config::<f64>::tuned();
    c.yaw_trade_raise = 0.8;
    assert_eq!(
        err(c),
        "`yaw_trade_raise` must be in [0, 1 − min_thrust_ratio), got 0.8"
    );
}

#[test]
fn presets_are_valid_in_both_precisions() {
    assert!(Config::<f64>::paper().validate().is_ok());
    assert!(Config::<f64>::tuned().validate().is_ok());
    assert!(Config::<f32>::paper().validate().is_ok());
    assert!(Config::<f32>::tuned().validate().is_ok());
}
