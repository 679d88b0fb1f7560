//! The plant over SIMD lanes against the scalar `Plant`: 4,096 vehicles,
//! block-resident (each block of lanes, or each scalar plant, takes all its
//! steps before the next: a sweep's order), per CPU-second of this thread.
//! Prints the ratio scalar time / lane time per lane type as the median and
//! range of alternated rounds, with the load average.
//!
//! `cargo run --release -p quad-model --example plant_lanes [ROUNDS] [STEPS]`

use std::hint::black_box;

use nalgebra::Vector3;
use quad_lanes::{f32x8, f32x16, f64x4, f64x8};
use quad_model::lanes::{LaneEnvironment, LaneState, PlantLane};
use quad_model::{Environment, Model, Params, Plant, State, step};

const VEHICLES: usize = 4096;

/// This thread's CPU time, s (Linux: the scheduler's run time).
fn cpu_time() -> f64 {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").expect("schedstat");
    let ns: u64 = text.split_whitespace().next().unwrap().parse().unwrap();
    ns as f64 * 1e-9
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .unwrap_or_default()
        .split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ")
}

/// Vehicle `i`: the paper's, its mass and motors varied, hovering at 2 m
/// with a small rotor differential, in a light wind.
fn vehicle(i: usize) -> (Params, State, [f64; 4], Environment) {
    let mut p = Params::paper();
    p.mass *= 1.0 + 0.1 * ((i % 7) as f64 / 7.0);
    p.motor_time_constant = 0.02;
    let hover = p.hover_rotor_speed();
    let s = State {
        rotor_speed: [hover; 4],
        ..State::at_rest(Vector3::new(0.0, 0.0, 2.0))
    };
    let d = 1e-3 * (i % 5) as f64;
    let cmd = [hover * (1.0 + d), hover, hover * (1.0 - d), hover];
    let env = Environment {
        wind: Vector3::new(1.0, 0.5 * (i % 3) as f64, 0.0),
        ..Environment::CALM
    };
    (p, s, cmd, env)
}

fn scalar(steps: usize) -> f64 {
    let mut sum = 0.0;
    for i in 0..VEHICLES {
        let (p, s, cmd, env) = vehicle(i);
        let mut plant = Plant::new(p, s).unwrap();
        for _ in 0..steps {
            plant.step(black_box(&cmd), &env, 0.001);
        }
        sum += plant.state().position.z;
    }
    sum
}

fn lanes<L: PlantLane>(steps: usize) -> f64 {
    let mut sum = 0.0;
    for block in 0..VEHICLES / L::LANES {
        let v = |i: usize| vehicle(block * L::LANES + i);
        let model = Model::<L>::from_models(|i| Model::new(&v(i).0));
        let mut state = LaneState::<L>::from_states(|i| v(i).1);
        let cmds: Vec<[f64; 4]> = (0..L::LANES).map(|i| v(i).2).collect();
        let lit = <L::Scalar as quad_lanes::Real>::lit;
        let cmd: [L; 4] = core::array::from_fn(|r| L::from_fn(|i| lit(cmds[i][r])));
        let env = LaneEnvironment::<L>::from_environments(|i| v(i).3);
        for _ in 0..steps {
            step::<L, false>(&model, &mut state, black_box(&cmd), &env, lit(0.001));
        }
        for i in 0..L::LANES {
            sum += state.state(i).position.z;
        }
    }
    sum
}

fn timed(f: impl FnOnce() -> f64) -> (f64, f64) {
    let t0 = cpu_time();
    let r = black_box(f());
    (cpu_time() - t0, r)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let rounds: usize = args.next().map_or(7, |a| a.parse().unwrap());
    let steps: usize = args.next().map_or(500, |a| a.parse().unwrap());
    println!(
        "plant step, {VEHICLES} vehicles x {steps} steps, block-resident; load before: {}",
        load()
    );
    type Run = (&'static str, fn(usize) -> f64);
    let kinds: [Run; 4] = [
        ("f64x4", lanes::<f64x4>),
        ("f64x8", lanes::<f64x8>),
        ("f32x8", lanes::<f32x8>),
        ("f32x16", lanes::<f32x16>),
    ];
    let mut ratios = vec![Vec::new(); kinds.len()];
    let mut scalar_rate = Vec::new();
    for _ in 0..rounds {
        for (k, (_, f)) in kinds.iter().enumerate() {
            // Alternate: scalar, lanes, scalar, lanes...
            let (ts, zs) = timed(|| scalar(steps));
            let (tl, zl) = timed(|| f(steps));
            assert!((zs - zl).abs() < 1e-3 * VEHICLES as f64, "{zs} vs {zl}");
            ratios[k].push(ts / tl);
            scalar_rate.push((VEHICLES * steps) as f64 / ts);
        }
    }
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[0], v[v.len() - 1])
    };
    let (m, lo, hi) = stats(&mut scalar_rate);
    println!(
        "scalar Plant::step: {:.2e} steps per CPU-second (median) [{lo:.2e}, {hi:.2e}]",
        m
    );
    for (k, (name, _)) in kinds.iter().enumerate() {
        let (m, lo, hi) = stats(&mut ratios[k]);
        println!("{name:>7}: {m:.2}x the scalar plant [{lo:.2}, {hi:.2}] over {rounds} rounds");
    }
    println!("load after: {}", load());
}
