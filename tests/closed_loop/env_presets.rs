//! Issue 27: an RL env flies any preset of the vehicle library, and its
//! domain randomization draws around that preset (scale factors of the
//! preset's values): the hover action holds every preset still, and the
//! draws stay within their fractions of the preset's mass, inertia and
//! thrust coefficient, with the X500's motor asymmetry kept.

use std::sync::Arc;

use quad_env::{ActionMode, Env, EnvConfig, InitialSpread, OBS_DIM, Task};
use quad_scenario::vehicles;
use quad_sim::sampling::Law;

fn config(preset: &str) -> EnvConfig {
    let mut c = EnvConfig::new(Task::Hover, ActionMode::RotorSpeeds);
    c.vehicle = vehicles::find(preset).unwrap().params;
    c.vehicle.ground_effect = false;
    c.spread = InitialSpread {
        position: 0.0,
        velocity: 0.0,
        tilt: 0.0,
        yaw: 0.0,
        body_rate: 0.0,
    };
    c
}

#[test]
fn the_hover_action_holds_every_preset_still() {
    for preset in vehicles::names() {
        let mut env = Env::new(Arc::new(config(preset)), 3).unwrap();
        let hover = env.hover_action();
        let mut obs = [0.0f32; OBS_DIM];
        for _ in 0..200 {
            assert!(!env.step(&hover, &mut obs).terminated, "{preset}");
        }
        // 4 b ω² = m g at level attitude, whatever the vehicle's size.
        assert!(env.state().velocity.norm() < 1e-6, "{preset}");
        assert_eq!(
            env.params().mass,
            vehicles::find(preset).unwrap().params.mass
        );
    }
}

#[test]
fn randomization_draws_fractions_of_the_preset() {
    for preset in vehicles::names() {
        let nominal = vehicles::find(preset).unwrap().params;
        let mut c = config(preset);
        let within = |low: f64, high: f64| Some(Law::Uniform { low, high });
        c.randomization.mass = within(0.8, 1.2);
        c.randomization.inertia = within(0.7, 1.3);
        c.randomization.thrust_coefficient = within(0.95, 1.05);
        c.randomization.motor_time_constant = within(0.01, 0.03);
        let mut env = Env::new(Arc::new(c), 11).unwrap();
        let mut obs = [0.0f32; OBS_DIM];
        for episode in 0..20 {
            env.reset(Some(episode), &mut obs);
            let p = *env.params();
            let m = p.mass / nominal.mass;
            assert!((0.8..=1.2).contains(&m), "{preset}: mass × {m}");
            let i = p.inertia.component_div(&nominal.inertia);
            assert!((0.7..=1.3).contains(&i.x), "{preset}: inertia × {i}");
            assert!((i.x - i.y).abs() < 1e-12 && (i.x - i.z).abs() < 1e-12);
            let b = p.thrust_coefficient / nominal.thrust_coefficient;
            assert!((0.95..=1.05).contains(&b), "{preset}: b × {b}");
            let ratio = p.falling_time_constant() / p.motor_time_constant;
            let want = if nominal.motor_time_constant > 0.0 {
                nominal.falling_time_constant() / nominal.motor_time_constant
            } else {
                1.0
            };
            assert!((ratio - want).abs() < 1e-12, "{preset}: τ ratio {ratio}");
            p.validate().unwrap();
        }
    }
}
