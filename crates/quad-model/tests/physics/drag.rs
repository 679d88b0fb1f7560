//! Quadratic drag: approach to the wind velocity and terminal velocity of a
//! fall match their closed forms.

use nalgebra::Vector3;
use quad_model::{Environment, Params, State};

use crate::common::{no_ground_effect, plant};

#[test]
fn hovering_vehicle_is_carried_to_the_wind_velocity_as_closed_form() {
    // Level hover: thrust balances gravity exactly, and per axis
    // m u̇ = −k u|u| for u = w − v, so u(t) = u0 / (1 + k u0 t / m).
    let params = no_ground_effect();
    let h = params.hover_rotor_speed();
    let mut s = State::at_rest(Vector3::new(0.0, 0.0, 100.0));
    s.rotor_speed = [h; 4];
    let env = Environment {
        wind: Vector3::new(5.0, -3.0, 0.0),
        ..Environment::CALM
    };
    let (k, m, dt) = (params.drag_gain(), params.mass, 1e-3);
    let mut p = plant(params, s);
    for step in 1..=30_000 {
        p.step(&[h; 4], &env, dt);
        if step % 1000 == 0 {
            let t = step as f64 * dt;
            for axis in 0..2 {
                let u0 = env.wind[axis];
                let u = u0 / (1.0 + k[axis] * u0.abs() * t / m);
                let v = env.wind[axis] - u;
                assert!(
                    (p.state().velocity[axis] - v).abs() < 1e-9,
                    "axis {axis}, t = {t}"
                );
            }
            assert!(p.state().velocity.z.abs() < 1e-12);
        }
    }
    // Well on the way to the wind speed (quadratic drag approaches it as 1/t).
    assert!((p.state().velocity - env.wind).norm() < 0.35 * env.wind.norm());
}

#[test]
fn falling_vehicle_reaches_terminal_velocity_minus_sqrt_mg_over_kz() {
    // m v̇ = −m g + k v² for v < 0: v(t) = −v_t tanh(g t / v_t).
    let params = Params::paper();
    let (k, m, g, dt) = (params.drag_gain().z, params.mass, params.gravity, 1e-3);
    let vt = (m * g / k).sqrt();
    let mut p = plant(params, State::at_rest(Vector3::new(0.0, 0.0, 2000.0)));
    for step in 1..=40_000 {
        p.step(&[0.0; 4], &Environment::CALM, dt);
        if step % 1000 == 0 {
            let t = step as f64 * dt;
            let v = -vt * (g * t / vt).tanh();
            assert!((p.state().velocity.z - v).abs() < 1e-9 * vt, "t = {t}");
        }
    }
    assert!(!p.on_ground());
    assert!((p.state().velocity.z + vt).abs() < 1e-6 * vt);
}
