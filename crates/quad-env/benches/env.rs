//! Reinforcement-learning environment speed, in Rust (no Python):
//! - `env_step_rotor`: one `Env::step` (rotor speeds, hover task, one RK4
//!   step of 10 ms), throughput in env steps;
//! - `vec_env_4096_rotor`: one `VecEnv::step` of 4,096 sub-environments on
//!   rayon's pool (every core), throughput in env steps;
//! - `vec_env_4096_attitude`: the same with the attitude action mode (the
//!   sliding-mode controller through the trait at 1 kHz, ten RK4 steps per
//!   env step).
//!
//! `scripts/bench_gym.py` measures the same from Python.

use std::sync::Arc;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use quad_env::{ActionMode, Env, EnvConfig, OBS_DIM, Task, VecEnv};
use std::hint::black_box;

fn envs(c: &mut Criterion) {
    let mut group = c.benchmark_group("env");
    let config = EnvConfig::new(Task::Hover, ActionMode::RotorSpeeds);
    let mut env = Env::new(Arc::new(config.clone()), 0).unwrap();
    let hover = env.hover_action();
    let mut obs = [0.0f32; OBS_DIM];
    group.throughput(Throughput::Elements(1));
    group.bench_function("env_step_rotor", |b| {
        b.iter(|| {
            let s = env.step(black_box(&hover), &mut obs);
            if s.terminated || s.truncated {
                env.reset(None, &mut obs);
            }
            black_box(s)
        })
    });
    let n = 4096;
    for (name, mode) in [
        ("vec_env_4096_rotor", ActionMode::RotorSpeeds),
        ("vec_env_4096_attitude", ActionMode::AttitudeThrust),
    ] {
        let config = EnvConfig::new(Task::Hover, mode);
        let mut v = VecEnv::new(config, n, 0).unwrap();
        let hover = Env::new(Arc::new(EnvConfig::new(Task::Hover, mode)), 0)
            .unwrap()
            .hover_action();
        let actions: Vec<f32> = (0..n).flat_map(|_| hover.map(|a| a as f32)).collect();
        let mut obs = vec![0.0f32; n * OBS_DIM];
        let (mut r, mut te, mut tr) = (vec![0.0; n], vec![false; n], vec![false; n]);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(name, |b| {
            b.iter(|| v.step(black_box(&actions), &mut obs, &mut r, &mut te, &mut tr))
        });
    }
    group.finish();
}

criterion_group!(benches, envs);
criterion_main!(benches);
