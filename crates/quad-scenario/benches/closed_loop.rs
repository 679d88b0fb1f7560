//! Closed-loop speed, 1 kHz, 10 s (10,000 steps):
//! - `fig5_tuned_10s_1khz`: the whole `Simulation` (plant RK4, sensors,
//!   wind, guidance, the controller through the `FlightController` trait,
//!   divergence checks, a log row every step) on the Fig. 5 position step
//!   with the tuned preset, recording into a `Log`;
//! - `evaluate_10s_1khz`: that run's log evaluated afterwards (its rows
//!   replayed through the `Evaluator`: metrics, pass criteria, verdict);
//! - `fly_10s_1khz`: `flight::fly`, what `quad run` and `quadsim.run` do: the
//!   simulation with the log and the evaluation online;
//! - `evaluate_online_10s_1khz`: `flight::evaluate`, what a sweep run does:
//!   the evaluation online, no log;
//! - `pid_fly_10s_1khz`, `pid_evaluate_online_10s_1khz`, `se3_fly_10s_1khz`,
//!   `se3_evaluate_online_10s_1khz`: `fly` and `evaluate_online` with the
//!   baseline controllers (`controller.kind = "pid"`, `"se3"`, their default
//!   tuning) on the same step, so the three kinds' closed loops compare in
//!   one run;
//! - `plant_and_controller_10s_1khz` (and `pid_`, `se3_`): the bare loop a
//!   hand-written C version would have: RK4 plant step, Euler angles for the
//!   measurement, inner update every step, outer update every 5th, no log,
//!   with each controller through the `FlightController` trait.
//!
//! Steps per second = 10,000 / time (criterion prints it as throughput).

use criterion::{Criterion, criterion_group, criterion_main};
use quad_scenario as scenario;
use quad_sim::{Evaluator, Log, Simulation};
use std::hint::black_box;
use std::path::Path;

fn closed_loop(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig5-outer-loop.toml");
    let overrides = [
        "controller.preset=\"tuned\"".to_string(),
        "sim.duration=10".to_string(),
        "mission[1].duration=9".to_string(),
    ];
    let plan = scenario::plan_file(&path, &overrides).unwrap();
    let steps = plan.setup.timing.steps();
    let mut group = c.benchmark_group("closed_loop");
    group.throughput(criterion::Throughput::Elements(steps));
    let simulate = |plan: &quad_scenario::Plan| {
        let mut sim = Simulation::new(plan.setup.clone()).unwrap();
        let mut log = Log::with_capacity(sim.layout(), sim.max_rows());
        let termination = sim.run(&mut log, |_| {});
        (log, termination)
    };
    group.bench_function("fig5_tuned_10s_1khz", |b| {
        b.iter(|| black_box(simulate(black_box(&plan))))
    });
    let (log, termination) = simulate(&plan);
    group.bench_function("evaluate_10s_1khz", |b| {
        b.iter(|| {
            let mut evaluator = Evaluator::new(&plan.evaluation());
            for row in black_box(&log).rows() {
                evaluator.push(row);
            }
            black_box(evaluator.finish(termination, || unreachable!("the window has rows")))
        })
    });
    group.bench_function("fly_10s_1khz", |b| {
        b.iter(|| black_box(black_box(&plan).fly(|_| {}).unwrap()))
    });
    group.bench_function("evaluate_online_10s_1khz", |b| {
        b.iter(|| black_box(black_box(&plan).evaluate().unwrap()))
    });
    for kind in ["pid", "se3"] {
        let overrides = [
            format!("controller.kind=\"{kind}\""),
            "sim.duration=10".to_string(),
            "mission[1].duration=9".to_string(),
        ];
        let plan = scenario::plan_file(&path, &overrides).unwrap();
        assert_eq!(plan.setup.timing.steps(), steps);
        group.bench_function(format!("{kind}_fly_10s_1khz"), |b| {
            b.iter(|| black_box(black_box(&plan).fly(|_| {}).unwrap()))
        });
        group.bench_function(format!("{kind}_evaluate_online_10s_1khz"), |b| {
            b.iter(|| black_box(black_box(&plan).evaluate().unwrap()))
        });
    }
    group.finish();
}

// `bare_loop`: the loop a hand-written C version would have, shared with
// examples/profile.rs (which counts its instructions).
#[path = "support/bare_loop.rs"]
mod bare;
use bare::bare_loop;

fn plant_and_controller(c: &mut Criterion) {
    let mut group = c.benchmark_group("closed_loop");
    group.throughput(criterion::Throughput::Elements(10_000));
    let mut smc = quad_smc::Controller::new(quad_smc::Config::<f64>::tuned()).unwrap();
    group.bench_function("plant_and_controller_10s_1khz", |b| {
        b.iter(|| black_box(bare_loop(&mut smc)))
    });
    let mut pid = quad_pid::Controller::new(quad_pid::Config::<f64>::tuned()).unwrap();
    group.bench_function("pid_plant_and_controller_10s_1khz", |b| {
        b.iter(|| black_box(bare_loop(&mut pid)))
    });
    let mut se3 = quad_se3::Controller::new(quad_se3::Config::<f64>::tuned()).unwrap();
    group.bench_function("se3_plant_and_controller_10s_1khz", |b| {
        b.iter(|| black_box(bare_loop(&mut se3)))
    });
    group.finish();
}

criterion_group!(benches, closed_loop, plant_and_controller);
criterion_main!(benches);
