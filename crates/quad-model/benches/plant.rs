//! Plant throughput: one RK4 step of the full model, and 10 s at 1 kHz.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use quad_model::{Environment, Params, Plant, State};

/// Hovering 20 m up, drag on (in a 2 m/s wind), motor lag on, a disturbance
/// force and torque, slightly unequal rotor commands: every step is a
/// free-flight RK4 step (checked below), none a cheap resting step.
fn setup() -> (Plant, [f64; 4], Environment) {
    let params = Params {
        motor_time_constant: 0.02,
        ..Params::os4()
    };
    let h = params.hover_rotor_speed();
    let mut s = State::at_rest(Vector3::new(0.0, 0.0, 20.0)).with_euler(0.02, -0.01, 0.3);
    s.rotor_speed = [h; 4];
    s.body_rate = Vector3::new(1e-3, -2e-3, 5e-4);
    let plant = Plant::new(params, s).expect("valid plant");
    let command = [h + 0.02, h - 0.01, h - 0.02, h + 0.01];
    let env = Environment {
        wind: Vector3::new(2.0, -1.0, 0.1),
        force: Vector3::new(0.05, -0.02, 0.01),
        torque: Vector3::new(1e-6, -2e-6, 5e-7),
    };
    (plant, command, env)
}

fn bench(c: &mut Criterion) {
    let (plant, command, env) = setup();
    let mut check = plant.clone();
    check.advance(&command, &env, 10.0, 10_000);
    assert!(
        check.state().position.z > 5.0,
        "the benchmark flight must stay airborne"
    );

    c.bench_function("plant_step_rk4", |b| {
        let mut p = plant.clone();
        b.iter(|| {
            // Stay on the 10 s flight checked above.
            if p.time() >= 10.0 {
                p.reset();
            }
            p.step(black_box(&command), black_box(&env), black_box(1e-3));
            black_box(p.state());
        });
    });
    c.bench_function("plant_10s_at_1khz", |b| {
        b.iter(|| {
            let mut p = plant.clone();
            for _ in 0..10_000 {
                p.step(black_box(&command), black_box(&env), 1e-3);
            }
            black_box(*p.state())
        });
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
