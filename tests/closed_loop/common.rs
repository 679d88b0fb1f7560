//! Running shipped scenarios with overrides, and reading their metrics.

use quad_scenario as scenario;
use quad_sim::Flight;
use quad_sim::metrics::{AxisMetrics, Metrics};
use std::path::PathBuf;

/// The shipped scenario `scenarios/<name>.toml`.
pub fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(format!("{name}.toml"))
}

/// Flies a shipped scenario with `overrides` (`KEY=VALUE`), as `quad run`
/// does; returns the flight and its metrics over `output.metrics_from..`.
pub fn run(name: &str, overrides: &[&str]) -> (Flight, Metrics) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let plan =
        scenario::plan_file(&scenario_path(name), &overrides).unwrap_or_else(|e| panic!("{e}"));
    let flight = plan.fly(|_| {}).unwrap();
    let e = &flight.evaluation;
    assert!(
        !e.termination.is_diverged(),
        "{name} {overrides:?}: {}",
        e.termination
    );
    let m = e.metrics.clone().unwrap();
    (flight, m)
}

/// The 2 % settling time of an axis' step, s; panics if it has no step or
/// never settles.
pub fn settling(axis: &AxisMetrics, name: &str) -> f64 {
    let step = axis
        .step
        .as_ref()
        .unwrap_or_else(|| panic!("{name}: no step"));
    step.settling_time
        .unwrap_or_else(|| panic!("{name}: never settles ({axis:?})"))
}

/// 2 % settling time on a sliding surface of slope λ: e(t) = e0 exp(−λ t).
pub fn surface_settling(slope: f64) -> f64 {
    50f64.ln() / slope
}
