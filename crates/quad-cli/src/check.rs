//! `quad check`, and the loading that `quad run` shares with it: read, parse
//! (with `--set`), validate, and build the simulation, so that every input
//! error shows before anything is run or written.

use std::path::Path;

use quad_scenario::{Plan, Scenario};
use quad_sim::{Setup, Simulation};

use crate::Verdict;
use crate::cli::CheckArgs;
use crate::error::CliError;

/// A scenario read, validated and ready to fly.
pub struct Loaded {
    /// The scenario as parsed (after the overrides).
    pub scenario: Scenario,
    /// What it became.
    pub plan: Plan,
}

/// Reads, parses and validates the scenario at `path` with the `--set`
/// overrides `sets`, and builds its simulation once (so that every input
/// error shows before anything is run or written).
///
/// # Errors
///
/// [`CliError::Scenario`] or [`CliError::Setup`].
pub fn load(path: &Path, sets: &[String]) -> Result<Loaded, CliError> {
    let origin = path.display().to_string();
    let doc = quad_scenario::document(path, sets)?.overrides_called("--set");
    let scenario = doc.scenario()?;
    let plan = doc.plan_of(&scenario)?;
    Simulation::new(plan.setup.clone()).map_err(|source| CliError::Setup { origin, source })?;
    Ok(Loaded { scenario, plan })
}

/// `quad check`: validates and prints one line.
///
/// # Errors
///
/// See [`load`].
pub fn check(args: &CheckArgs) -> Result<Verdict, CliError> {
    let loaded = load(&args.scenario, &args.overrides.set)?;
    let line = describe(&loaded.plan.setup, loaded.scenario.mission.len());
    crate::stdout::print(&format!("OK {line}\n"))?;
    Ok(Verdict::Success)
}

/// `name: 10 s, plant 1000 Hz, inner 1000 Hz, outer 200 Hz, 3 mission
/// segments`.
pub fn describe(setup: &Setup, segments: usize) -> String {
    let t = &setup.timing;
    let plant = 1.0 / t.plant_dt;
    let inner = plant / f64::from(t.inner_every);
    let outer = inner / f64::from(t.outer_every);
    let plural = if segments == 1 { "" } else { "s" };
    format!(
        "{}: {} s, plant {} Hz, inner {} Hz, outer {} Hz, {segments} mission segment{plural}",
        setup.name,
        short(t.duration),
        short(plant),
        short(inner),
        short(outer),
    )
}

/// A number with at most 6 significant decimals and no trailing zeros.
fn short(x: f64) -> String {
    let rounded = (x * 1e6).round() / 1e6;
    format!("{rounded}")
}
