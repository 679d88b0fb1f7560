//! Scenario files: the TOML schema, one [`Document`] path from text,
//! overrides and dicts to the typed [`Scenario`] (errors with file, line,
//! column and key), and validation, section by section, into a [`Plan`]:
//! quad-sim's [`Setup`](quad_sim::Setup) and
//! [`EvaluationPlan`](quad_sim::EvaluationPlan), and what to write. The
//! `[controller]` specs of every kind ([`controller`]), the output formats
//! a scenario chooses ([`mod@format`]) and the published JSON Schemas
//! ([`json_schema`]) live here too.

mod build;
mod classify;
pub mod controller;
mod document;
mod error;
pub mod format;
pub mod json_schema;
mod key;
mod overrides;
mod parse;
pub mod schema;
mod spans;
pub mod vehicles;

use std::path::Path;

pub use build::Context;
pub use build::{MAX_LOG_ROWS, MAX_PLANT_DT, OutputPlan, Plan};
pub use document::Document;
pub use error::{Location, ScenarioError, Tagged};
pub use key::{KeyPart, KeyPath, lookup};
pub use overrides::Override;
pub use parse::{parse, parse_document};
pub use schema::Scenario;
pub use spans::Spans;

#[cfg(test)]
pub(crate) use build::testing;

/// Reads and parses the scenario file at `path`, applying `overrides`
/// (`KEY=VALUE`, dotted keys).
///
/// # Errors
///
/// The first [`ScenarioError`].
pub fn load(path: &Path, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    document(path, overrides)?.scenario()
}

/// Reads, parses and validates the scenario at `path` with `overrides`; its
/// errors are located in the file.
///
/// # Errors
///
/// The first [`ScenarioError`].
pub fn plan_file(path: &Path, overrides: &[String]) -> Result<Plan, ScenarioError> {
    document(path, overrides)?.plan()
}

/// The document of the file at `path` with `overrides` set.
///
/// # Errors
///
/// The first [`ScenarioError`].
pub fn document(path: &Path, overrides: &[String]) -> Result<Document, ScenarioError> {
    let mut doc = Document::load(path)?;
    doc.apply(&Override::parse_all(overrides)?)?;
    Ok(doc)
}
