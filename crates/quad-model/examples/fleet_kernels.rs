//! The batched plant ([`Fleet`]) of every kernel this CPU runs, in `f64` and
//! `f32`, against the scalar `Plant`: 4,096 vehicles (the paper's, varied),
//! block-resident (a fleet of one block's vehicles takes all its steps
//! before the next: a sweep's order), then fleet-resident (one fleet of
//! them all, every block each step: a vector environment's order), per
//! CPU-second of this thread. Prints
//! the ratio scalar time / fleet time per kernel and precision as the
//! median [min, max] of alternated rounds (scalar, fleet, scalar, ...), with
//! the load average.
//!
//! `cargo run --release -p quad-model --features batch --example fleet_kernels [ROUNDS] [STEPS]`
//! (`--features avx512` for the AVX-512 kernel where the CPU has it;
//! `QUADSIM_KERNEL=avx2` measures that kernel only)

use std::hint::black_box;

use nalgebra::Vector3;
use quad_model::batch::{Fleet, KERNEL_ENV, Kernel, Precision};
use quad_model::{Environment, Params, Plant, State};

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

/// One fleet per block of the kernel's lanes, each stepped `steps` times.
fn fleet(kernel: Kernel, precision: Precision, steps: usize) -> f64 {
    let lanes = kernel.lanes(precision);
    let mut sum = 0.0;
    for block in 0..VEHICLES / lanes {
        let v: Vec<_> = (0..lanes).map(|i| vehicle(block * lanes + i)).collect();
        let start: Vec<(Params, State)> = v.iter().map(|v| (v.0, v.1)).collect();
        let commands: Vec<[f64; 4]> = v.iter().map(|v| v.2).collect();
        let envs: Vec<Environment> = v.iter().map(|v| v.3).collect();
        let mut fleet = Fleet::with_kernel(&start, precision, kernel).unwrap();
        for _ in 0..steps {
            fleet.step(black_box(&commands), &envs, 0.001);
        }
        sum += (0..lanes).map(|i| fleet.state(i).position.z).sum::<f64>();
    }
    sum
}

/// One fleet of all the vehicles, stepped `steps` times (every block each
/// step: a vector environment's order).
fn whole_fleet(kernel: Kernel, precision: Precision, steps: usize) -> f64 {
    let v: Vec<_> = (0..VEHICLES).map(vehicle).collect();
    let start: Vec<(Params, State)> = v.iter().map(|v| (v.0, v.1)).collect();
    let commands: Vec<[f64; 4]> = v.iter().map(|v| v.2).collect();
    let envs: Vec<Environment> = v.iter().map(|v| v.3).collect();
    let mut fleet = Fleet::with_kernel(&start, precision, kernel).unwrap();
    for _ in 0..steps {
        fleet.step(black_box(&commands), &envs, 0.001);
    }
    (0..VEHICLES).map(|i| fleet.state(i).position.z).sum()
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
        "plant step, {VEHICLES} vehicles x {steps} steps; best kernel {}; load before: {}",
        Kernel::best(),
        load()
    );
    if let Ok(name) = std::env::var(KERNEL_ENV) {
        if Kernel::from_name(&name).is_none() {
            let names: Vec<&str> = Kernel::ALL.into_iter().map(Kernel::name).collect();
            eprintln!("{KERNEL_ENV}={name}: must be one of {}", names.join(", "));
            std::process::exit(2);
        }
    }
    let mut kinds = Vec::new();
    for kernel in Kernel::ALL {
        let only = std::env::var(KERNEL_ENV).ok();
        if only.is_some_and(|k| Kernel::from_name(&k) != Some(kernel)) {
            continue;
        }
        if !kernel.is_available() {
            println!("{kernel}: not available on this CPU or in this build, skipped");
            continue;
        }
        for precision in [Precision::F64, Precision::F32] {
            kinds.push((kernel, precision));
        }
    }
    if kinds.is_empty() {
        eprintln!("no kernel to measure");
        std::process::exit(2);
    }
    type Run = fn(Kernel, Precision, usize) -> f64;
    let orders: [(&str, Run); 2] = [
        ("block-resident (a fleet per block, all its steps)", fleet),
        (
            "fleet-resident (one fleet of all, every block each step)",
            whole_fleet,
        ),
    ];
    for (order, run) in orders {
        let mut ratios = vec![Vec::new(); kinds.len()];
        let mut scalar_rate = Vec::new();
        for _ in 0..rounds {
            for (k, &(kernel, precision)) in kinds.iter().enumerate() {
                let (ts, zs) = timed(|| scalar(steps));
                let (tl, zl) = timed(|| run(kernel, precision, steps));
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
        println!("{order}:");
        println!(
            "  scalar Plant::step: {m:.2e} steps per CPU-second (median) [{lo:.2e}, {hi:.2e}]"
        );
        for (k, (kernel, precision)) in kinds.iter().enumerate() {
            let (m, lo, hi) = stats(&mut ratios[k]);
            let lanes = kernel.lanes(*precision);
            let name = format!("{kernel} {precision:?} x{lanes}");
            println!(
                "  {name:>16}: {m:.2}x the scalar plant [{lo:.2}, {hi:.2}] over {rounds} rounds"
            );
        }
    }
    println!("load after: {}", load());
}
