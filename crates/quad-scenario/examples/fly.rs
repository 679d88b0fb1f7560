//! Runs a shipped scenario once and prints why it stopped and how long the
//! simulation took: `cargo run --release -p quad-scenario --example fly -- scenarios/fig5-outer-loop.toml [KEY=VALUE...]`.

use quad_scenario as scenario;
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "scenarios/fig5-outer-loop.toml".into()),
    );
    let overrides: Vec<String> = args.collect();
    let plan = match scenario::plan_file(&path, &overrides) {
        Ok(plan) => plan,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let steps = plan.setup.timing.steps();
    let start = Instant::now();
    let flight = plan.fly(|_| {}).expect("validated");
    let elapsed = start.elapsed().as_secs_f64();
    println!(
        "{}: {} rows, {steps} plant steps in {:.2} ms ({:.2} M steps/s, evaluation included)",
        flight.evaluation.termination,
        flight.log.len(),
        elapsed * 1e3,
        steps as f64 / elapsed / 1e6
    );
}
