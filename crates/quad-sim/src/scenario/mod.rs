//! Scenario files: the TOML schema, parsing with located errors and `--set`
//! overrides, and validation into a [`Plan`].

mod build;
mod error;
mod parse;
pub mod schema;

use std::path::Path;

pub use build::{OutputPlan, Plan};
pub use error::{Location, ScenarioError};
pub use parse::{lookup, parse, parse_document};
pub use schema::Scenario;

/// Reads and parses the scenario file at `path`, applying `overrides`
/// (`KEY=VALUE`, dotted keys).
pub fn load(path: &Path, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let origin = path.display().to_string();
    let source = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
        path: origin.clone(),
        message: e.to_string(),
    })?;
    parse(&source, &origin, overrides)
}

/// Reads, parses and validates the scenario at `path`.
pub fn plan_file(path: &Path, overrides: &[String]) -> Result<Plan, ScenarioError> {
    load(path, overrides)?.plan(&path.display().to_string())
}
