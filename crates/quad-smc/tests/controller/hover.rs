//! Zero error at hover gives hover thrust m g, zero torques and
//! rotor speeds sqrt(m g / 4 b).

use approx::assert_relative_eq;
use quad_control::{PositionReference, Real, Setpoint};
use quad_smc::Config;

use crate::common::{at_rest, controller, f};

fn hover_is_exact<T: Real>(config: Config<T>, tol: f64) {
    let mut c = controller(config);
    let meas = at_rest::<T>([0.5, -0.3, 1.0]);
    let sp = Setpoint::Position(PositionReference::hold(meas.position, T::zero()));
    let out = c.update(&meas, &sp, T::lit(0.001));
    let m = &config.model;
    let mg = f(m.mass) * f(m.gravity);
    let w = (mg / (4.0 * f(m.thrust_coefficient))).sqrt();
    assert_relative_eq!(f(out.u[0]), mg, max_relative = tol);
    for tau in &out.u[1..] {
        assert!(f(*tau).abs() < tol, "torque {}", f(*tau));
    }
    for wi in out.rotor_speed {
        assert_relative_eq!(f(wi), w, max_relative = tol);
    }
    assert!(out.status.is_nominal(), "{:?}", out.status);
    assert_eq!(out.attitude_reference.map(f), [0.0; 3]);
}

#[test]
fn zero_error_at_hover_gives_hover_thrust_and_no_torque_f64() {
    hover_is_exact(Config::<f64>::paper(), 1e-12);
    hover_is_exact(Config::<f64>::tuned(), 1e-12);
}

#[test]
fn zero_error_at_hover_gives_hover_thrust_and_no_torque_f32() {
    hover_is_exact(Config::<f32>::paper(), 1e-5);
    hover_is_exact(Config::<f32>::tuned(), 1e-5);
}

#[test]
fn hover_rotor_speed_matches_closed_form() {
    let m = Config::<f64>::paper().model;
    let closed_form = (0.65f64 * 9.8 / (4.0 * 3.13e-5)).sqrt();
    assert_relative_eq!(m.hover_rotor_speed(), closed_form, max_relative = 1e-12);
}
