//! Each axis on its own pushes the right way (ARCHITECTURE.md conventions).

use quad_control::{AttitudeReference, PositionReference, Setpoint};
use quad_smc::tilt::virtual_inputs;
use quad_smc::{Config, Output};

use crate::common::{at_rest, controller};

fn attitude_step(attitude: [f64; 3], z_ref: f64) -> Output<f64> {
    let mut c = controller(Config::<f64>::tuned());
    let meas = at_rest::<f64>([0.0, 0.0, 1.0]);
    let sp = Setpoint::Attitude(AttitudeReference::hold(attitude, z_ref));
    c.update(&meas, &sp, 0.001)
}

fn position_step(target: [f64; 3], yaw: f64) -> Output<f64> {
    let mut c = controller(Config::<f64>::tuned());
    let mut meas = at_rest::<f64>([0.0, 0.0, 1.0]);
    meas.attitude[2] = yaw;
    let sp = Setpoint::Position(PositionReference::hold(target, yaw));
    c.update(&meas, &sp, 0.001)
}

#[test]
fn roll_error_gives_positive_roll_torque_only() {
    let out = attitude_step([0.1, 0.0, 0.0], 1.0);
    assert!(out.u[1] > 0.0);
    assert!(out.u[2].abs() < 1e-12 && out.u[3].abs() < 1e-12);
}

#[test]
fn pitch_error_gives_positive_pitch_torque_only() {
    let out = attitude_step([0.0, 0.1, 0.0], 1.0);
    assert!(out.u[2] > 0.0);
    assert!(out.u[1].abs() < 1e-12 && out.u[3].abs() < 1e-12);
}

#[test]
fn yaw_error_gives_positive_yaw_torque_only() {
    let out = attitude_step([0.0, 0.0, 0.1], 1.0);
    assert!(out.u[3] > 0.0);
    assert!(out.u[1].abs() < 1e-12 && out.u[2].abs() < 1e-12);
}

#[test]
fn negative_errors_give_negative_torques() {
    let out = attitude_step([-0.1, -0.1, -0.1], 1.0);
    assert!(out.u[1] < 0.0 && out.u[2] < 0.0 && out.u[3] < 0.0);
}

#[test]
fn yaw_error_is_wrapped_the_short_way() {
    // From ψ = 0 to ψ_d = 2π − 0.1 is a −0.1 rad turn.
    let out = attitude_step([0.0, 0.0, 2.0 * core::f64::consts::PI - 0.1], 1.0);
    assert!(out.u[3] < 0.0);
    assert!((out.loops.yaw.error + 0.1).abs() < 1e-12);
}

#[test]
fn below_altitude_reference_raises_thrust_above_hover() {
    let mg = 0.65 * 9.8;
    assert!(attitude_step([0.0; 3], 1.5).u[0] > mg);
    assert!(attitude_step([0.0; 3], 0.5).u[0] < mg);
    assert!(position_step([0.0, 0.0, 1.5], 0.0).u[0] > mg);
}

#[test]
fn behind_in_x_pitches_nose_down_towards_plus_x() {
    let out = position_step([1.0, 0.0, 1.0], 0.0);
    let [phi_d, theta_d, _] = out.attitude_reference;
    assert!(theta_d > 0.0);
    assert!(phi_d.abs() < 1e-12);
}

#[test]
fn behind_in_y_rolls_negative_towards_plus_y() {
    let out = position_step([0.0, 1.0, 1.0], 0.0);
    let [phi_d, theta_d, _] = out.attitude_reference;
    assert!(phi_d < 0.0);
    assert!(theta_d.abs() < 1e-12);
}

#[test]
fn horizontal_demand_tilts_thrust_towards_the_target_at_any_yaw() {
    for yaw in [0.7, core::f64::consts::FRAC_PI_2, -2.5, 3.0] {
        for target in [
            [1.0, 0.0, 1.0],
            [0.0, -1.0, 1.0],
            [0.7, 0.7, 1.0],
            [-0.5, 0.5, 1.0],
        ] {
            let out = position_step(target, yaw);
            let [phi_d, theta_d, _] = out.attitude_reference;
            let [ux, uy] = virtual_inputs(phi_d, theta_d, yaw);
            let n = (ux * ux + uy * uy).sqrt();
            let dir = [target[0], target[1]];
            let dn = (dir[0] * dir[0] + dir[1] * dir[1]).sqrt();
            let cos = (ux * dir[0] + uy * dir[1]) / (n * dn);
            assert!(cos > 1.0 - 1e-9, "yaw {yaw} target {target:?}: cos {cos}");
        }
    }
}
