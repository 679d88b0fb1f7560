//! RK4: fourth-order convergence on an aggressive trajectory, and agreement
//! with an independent adaptive Dormand-Prince 5(4) reference.

use nalgebra::Vector3;
use quad_model::{Environment, Params, State};

use crate::common::{max_diff, plant, reference};

/// Tilted, spinning, unequal rotors with lag, drag in wind, disturbances,
/// gyroscopic term on, high above the ground.
fn scenario() -> (Params, State, [f64; 4], Environment) {
    let params = Params {
        motor_time_constant: 0.05,
        ..Params::os4()
    };
    let mut s = State::at_rest(Vector3::new(1.0, 2.0, 500.0)).with_euler(0.5, -0.4, 1.0);
    s.velocity = Vector3::new(15.0, -12.0, 10.0);
    s.body_rate = Vector3::new(2.0, -1.5, 3.0);
    s.rotor_speed = [200.0, 230.0, 250.0, 190.0];
    let command = [320.0, 150.0, 280.0, 240.0];
    let env = Environment {
        wind: Vector3::new(3.0, -2.0, 1.0),
        force: Vector3::new(0.3, -0.2, 0.5),
        torque: Vector3::new(0.002, -0.001, 0.0005),
    };
    (params, s, command, env)
}

const T: f64 = 1.0;

fn plant_at(dt: f64) -> State {
    let (params, s, command, env) = scenario();
    let mut p = plant(params, s);
    let n = (T / dt).round() as usize;
    for _ in 0..n {
        p.step(&command, &env, dt);
    }
    assert!(!p.on_ground());
    *p.state()
}

fn reference_final() -> State {
    let (params, s, command, env) = scenario();
    // Drag is v|v|, whose second derivative jumps where a component of the
    // air-relative velocity crosses zero; the scenario must avoid that for
    // the order test to be clean.
    let mut min_rel = f64::INFINITY;
    let end = reference(&params, &s, &command, &env, T, 1e-13, |x| {
        min_rel = min_rel.min((x.velocity - env.wind).abs().min());
    });
    assert!(
        min_rel > 0.5,
        "air-relative velocity crosses zero ({min_rel})"
    );
    end
}

#[test]
fn rk4_error_falls_16x_when_dt_halves() {
    let exact = reference_final();
    let errors: Vec<f64> = [0.02, 0.01, 0.005]
        .iter()
        .map(|&dt| max_diff(&plant_at(dt), &exact))
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (12.0..=20.0).contains(&ratio),
            "errors {errors:?}, ratio {ratio}"
        );
    }
}

#[test]
fn rk4_agrees_with_dormand_prince_reference_to_1e_6() {
    let exact = reference_final();
    let err = max_diff(&plant_at(1e-3), &exact);
    assert!(err < 1e-6, "max error {err:e}");
}
