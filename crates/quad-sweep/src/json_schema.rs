//! The JSON Schema of sweep files, beside quad-scenario's of scenario
//! files (the same generator and tidying: [`quad_scenario::json_schema`]).

pub use quad_scenario::json_schema::{
    SCENARIO_FILE, SWEEP_FILE, for_editors, reference, scenario, to_text,
};
use serde_json::Value;

use crate::schema::SweepFile;

/// The JSON Schema of a sweep file.
pub fn sweep() -> Value {
    quad_scenario::json_schema::generate::<SweepFile>("quadsim sweep")
}

#[cfg(test)]
#[path = "json_schema_tests.rs"]
mod tests;
