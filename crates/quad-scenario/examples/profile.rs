//! The closed-loop benchmark's flight (the Fig. 5 step, tuned preset, 10 s
//! at 1 kHz) run N times, for instruction counts: criterion's wall times
//! move with the host's load, callgrind's counts do not.
//!
//! ```sh
//! cargo build --release -p quad-scenario --example profile
//! valgrind --tool=callgrind target/release/examples/profile fly 3
//! ```
//!
//! The modes: `sim` (the simulation and its log, as the benchmark
//! `fig5_tuned_10s_1khz`), `fly` (`flight::fly`: the simulation, its log and
//! the online evaluation, what `quad run` and `quadsim.run` do) and
//! `evaluate` (`flight::evaluate`: the online evaluation without a log, a
//! sweep run), and `bare` (the benchmark `plant_and_controller_10s_1khz`:
//! the RK4 plant and the SMC through the `FlightController` trait, nothing
//! else). Subtract a run of 1 from a run of N and divide by N - 1 for
//! the instructions of one flight without the start-up.

use std::hint::black_box;
use std::path::Path;

use quad_scenario as scenario;
use quad_sim::{Log, Simulation};

// benches/closed_loop.rs's bare loop, the same code.
#[path = "../benches/support/bare_loop.rs"]
mod bare;
use bare::bare_loop;

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "fly".into());
    let n: usize = match args.next().map(|s| s.parse()) {
        None => 1,
        Some(Ok(n)) => n,
        Some(Err(e)) => usage(&format!("the count must be a whole number: {e}")),
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig5-outer-loop.toml");
    // The benchmark's overrides (benches/closed_loop.rs).
    let overrides = [
        "controller.preset=\"tuned\"".to_string(),
        "sim.duration=10".to_string(),
        "mission[1].duration=9".to_string(),
    ];
    let plan = scenario::plan_file(&path, &overrides).unwrap_or_else(|e| usage(&e.to_string()));
    let mut smc = quad_smc::Controller::new(quad_smc::Config::<f64>::tuned()).expect("tuned");
    for _ in 0..n {
        match mode.as_str() {
            "sim" => {
                let mut sim = Simulation::new(plan.setup.clone()).expect("a valid setup");
                let mut log = Log::with_capacity(sim.layout(), sim.max_rows());
                black_box((sim.run(&mut log, |_| {}), log));
            }
            "fly" => {
                black_box(black_box(&plan).fly(|_| {}).expect("a valid plan"));
            }
            "evaluate" => {
                black_box(black_box(&plan).evaluate().expect("a valid plan"));
            }
            "bare" => {
                black_box(bare_loop(&mut smc));
            }
            other => usage(&format!("unknown mode `{other}`")),
        }
    }
}

fn usage(why: &str) -> ! {
    eprintln!("profile: {why}\nusage: profile sim|fly|evaluate|bare [COUNT]");
    std::process::exit(2)
}
