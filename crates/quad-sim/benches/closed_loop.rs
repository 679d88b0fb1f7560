//! Closed-loop speed: plant (RK4) + sensors + guidance + controller, 1 kHz,
//! 10 s of the Fig. 5 position step with the tuned preset, logging every
//! step. Reports the time of the whole run; steps per second = 10,000 / time.

use criterion::{Criterion, criterion_group, criterion_main};
use quad_sim::{Simulation, scenario};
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
    group.bench_function("fig5_tuned_10s_1khz", |b| {
        b.iter(|| {
            let sim = Simulation::new(black_box(plan.setup.clone())).unwrap();
            black_box(sim.run())
        })
    });
    group.finish();
}

criterion_group!(benches, closed_loop);
criterion_main!(benches);
