//! Ground contact and ground effect: rest at z = 0, lift-off, touchdown,
//! never below the ground; the Cheeseman-Bennett thrust gain.

use nalgebra::Vector3;
use quad_model::dynamics::ground_effect_gain;
use quad_model::{Environment, Params, State, derivative};

use crate::common::{plant, run};

#[test]
fn resting_on_the_ground_at_zero_thrust_stays_at_z_zero_exactly() {
    let mut p = plant(Params::paper(), State::on_ground());
    for _ in 0..5000 {
        p.step(&[0.0; 4], &Environment::CALM, 1e-3);
        assert_eq!(p.state().position, Vector3::zeros());
        assert_eq!(p.state().velocity, Vector3::zeros());
        assert!(p.on_ground());
    }
}

#[test]
fn thrust_below_weight_in_ground_effect_keeps_the_vehicle_resting() {
    // 0.8² · 4/3 ≈ 0.85 of the weight, ground effect included.
    let params = Params::paper();
    let w = 0.8 * params.hover_rotor_speed();
    let mut p = plant(params, State::on_ground());
    run(&mut p, &[w; 4], &Environment::CALM, 1e-3, 2000);
    assert_eq!(p.state().position.z, 0.0);
    assert!(p.on_ground());
}

#[test]
fn thrust_above_weight_lifts_off() {
    let params = Params::paper();
    let w = 1.1 * params.hover_rotor_speed();
    let mut p = plant(params, State::on_ground());
    p.step(&[w; 4], &Environment::CALM, 1e-3);
    assert!(p.state().position.z > 0.0 && p.state().velocity.z > 0.0);
    run(&mut p, &[w; 4], &Environment::CALM, 1e-3, 1000);
    let s = p.state();
    assert!(s.position.z > 0.5 && s.velocity.z > 0.0 && !p.on_ground());
}

#[test]
fn upward_disturbance_lifts_a_vehicle_with_stopped_rotors() {
    let params = Params::paper();
    let env = Environment {
        force: Vector3::new(0.0, 0.0, 2.0 * params.mass * params.gravity),
        ..Environment::CALM
    };
    let mut p = plant(params, State::on_ground());
    run(&mut p, &[0.0; 4], &env, 1e-3, 100);
    assert!(p.state().position.z > 0.0 && !p.on_ground());
}

#[test]
fn resting_vehicle_is_levelled_with_its_yaw_kept() {
    let s = State::on_ground().with_euler(0.2, -0.1, 1.0);
    let mut p = plant(Params::paper(), s);
    p.step(&[0.0; 4], &Environment::CALM, 1e-3);
    let e = p.state().euler();
    assert!(e.roll.abs() < 1e-12 && e.pitch.abs() < 1e-12);
    assert!((e.yaw - 1.0).abs() < 1e-12);
}

#[test]
fn touchdown_of_a_tumbling_vehicle_stops_and_levels_it() {
    let mut s = State::at_rest(Vector3::new(0.0, 0.0, 2.0)).with_euler(0.4, 0.3, -2.0);
    s.velocity = Vector3::new(1.0, 2.0, -1.0);
    s.body_rate = Vector3::new(1.0, -2.0, 3.0);
    let mut p = plant(Params::paper(), s);
    for _ in 0..3000 {
        p.step(&[0.0; 4], &Environment::CALM, 1e-3);
        assert!(p.state().position.z >= 0.0);
    }
    let s = p.state();
    assert!(p.on_ground());
    assert_eq!(s.position.z, 0.0);
    assert_eq!(s.velocity, Vector3::zeros());
    assert_eq!(s.body_rate, Vector3::zeros());
    let e = s.euler();
    assert!(e.roll.abs() < 1e-12 && e.pitch.abs() < 1e-12);
}

#[test]
fn vehicle_never_sinks_below_the_ground_under_varying_commands() {
    let params = Params {
        motor_time_constant: 0.02,
        ..Params::paper()
    };
    let h = params.hover_rotor_speed();
    let mut p = plant(params, State::on_ground());
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        // xorshift64*, uniform in [0, 1)
        seed ^= seed >> 12;
        seed ^= seed << 25;
        seed ^= seed >> 27;
        (seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut airborne = 0;
    let mut command = [0.0; 4];
    for step in 0..20_000 {
        if step % 50 == 0 {
            for c in &mut command {
                *c = h * (0.6 + 0.55 * next());
            }
        }
        let env = Environment {
            force: Vector3::new(0.0, 0.0, -3.0 * next()),
            ..Environment::CALM
        };
        p.step(&command, &env, 1e-3);
        assert!(p.state().position.z >= 0.0 && p.state().is_finite());
        if !p.on_ground() {
            airborne += 1;
        }
    }
    assert!(airborne > 100, "the test never left the ground");
}

#[test]
fn ground_effect_gain_follows_cheeseman_bennett_and_its_bound() {
    let params = Params::paper();
    let r = params.rotor_radius;
    let max = params.ground_effect_max_gain;
    assert!((ground_effect_gain(&params, r) - 16.0 / 15.0).abs() < 1e-15);
    assert!((ground_effect_gain(&params, 2.0 * r) - 64.0 / 63.0).abs() < 1e-15);
    assert_eq!(ground_effect_gain(&params, 0.0), max);
    assert_eq!(ground_effect_gain(&params, 0.5 * r), max);
    assert_eq!(ground_effect_gain(&params, 0.1 * r), max);
    assert!(ground_effect_gain(&params, 100.0) - 1.0 < 1e-5);
    assert!(ground_effect_gain(&params, 1e6) - 1.0 < 1e-14);
    let mut last = max;
    for i in 1..1000 {
        let g = ground_effect_gain(&params, i as f64 * 0.01);
        assert!(g <= last && g >= 1.0);
        last = g;
    }
    let off = Params {
        ground_effect: false,
        ..params
    };
    for z in [0.0, 0.5 * r, r, 10.0] {
        assert_eq!(ground_effect_gain(&off, z), 1.0);
    }
}

#[test]
fn ground_effect_raises_thrust_near_the_floor_but_not_the_torques() {
    let params = Params::paper();
    let h = params.hover_rotor_speed();
    let speeds = [h + 5.0, h - 3.0, h, h + 2.0];
    let state_at = |z: f64| {
        let mut s = State::at_rest(Vector3::new(0.0, 0.0, z));
        s.rotor_speed = speeds;
        s
    };
    let low = derivative(
        &params,
        &state_at(params.rotor_radius),
        &speeds,
        &Environment::CALM,
    );
    let high = derivative(&params, &state_at(1e6), &speeds, &Environment::CALM);
    let g = params.gravity;
    assert!(((low.velocity.z + g) / (high.velocity.z + g) - 16.0 / 15.0).abs() < 1e-12);
    assert_eq!(low.body_rate, high.body_rate);
}
