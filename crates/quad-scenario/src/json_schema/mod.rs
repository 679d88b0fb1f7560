//! The published format of scenario and sweep files: their JSON Schemas
//! (draft-07, which Taplo and "Even Better TOML" read), generated with
//! `schemars` from the serde structs that read the files
//! ([`Scenario`],
//! quad-sweep's `SweepFile` through [`generate`]), and the reference page
//! `docs/scenario-format.md` ([`reference()`]) written from those schemas.
//!
//! The descriptions are the structs' doc comments (units included); the
//! defaults are the serde defaults; the ranges are those the validation
//! (`scenario/build/`, the controllers' `validate`) enforces. The committed
//! files `schemas/scenario.schema.json`, `schemas/sweep.schema.json` and
//! `docs/scenario-format.md` are checked against them by quad-sweep's
//! tests; `cargo run -p quad-sweep --example schema` rewrites them.

mod reference;

use schemars::generate::SchemaSettings;
use schemars::{JsonSchema, Schema};
use serde_json::Value;

pub use reference::reference;

use crate::Scenario;

/// The `$id`-less file name of a schema, as committed under `schemas/`.
pub const SCENARIO_FILE: &str = "scenario.schema.json";
/// The committed sweep schema's file name.
pub const SWEEP_FILE: &str = "sweep.schema.json";

/// The JSON Schema of a scenario file (TOML read as JSON).
pub fn scenario() -> Value {
    generate::<Scenario>("quadsim scenario")
}

/// A schema as pretty JSON with a final newline: the committed files' text.
pub fn to_text(schema: &Value) -> String {
    let mut text = serde_json::to_string_pretty(schema).expect("a JSON value serializes");
    text.push('\n');
    text
}

/// The JSON Schema of `T` (read from TOML as JSON), titled `title`, tidied
/// for TOML (see `tidy`).
pub fn generate<T: JsonSchema>(title: &str) -> Value {
    let schema: Schema = SchemaSettings::draft07()
        .into_generator()
        .into_root_schema_for::<T>();
    let mut value = schema.to_value();
    tidy(&mut value);
    if let Value::Object(root) = &mut value {
        root.insert("title".into(), Value::String(title.into()));
    }
    value
}

/// Drops what a TOML file cannot spell: `null` (TOML has no null: an
/// absent key is how an `Option` is left unset, so `Option<T>` is published
/// as `T`), and the defaults that say nothing a table's own fields do not
/// (whole tables: each key of a table states its own default).
fn tidy(value: &mut Value) {
    match value {
        Value::Object(map) => {
            if matches!(map.get("default"), Some(Value::Null | Value::Object(_))) {
                map.remove("default");
            }
            if let Some(Value::Array(types)) = map.get_mut("type") {
                types.retain(|t| t != "null");
                if types.len() == 1 {
                    let only = types.remove(0);
                    map.insert("type".into(), only);
                }
            }
            for key in ["anyOf", "oneOf"] {
                let Some(Value::Array(alternatives)) = map.get_mut(key) else {
                    continue;
                };
                alternatives.retain(|a| a.get("type").is_none_or(|t| t != "null"));
                if alternatives.len() == 1 {
                    let Some(Value::Object(only)) = alternatives.pop() else {
                        continue;
                    };
                    map.remove(key);
                    if only.contains_key("$ref") {
                        // NOTE: draft-07 ignores the siblings of a `$ref`
                        // (the description): wrapped as schemars does.
                        map.insert("allOf".into(), Value::Array(vec![Value::Object(only)]));
                    } else {
                        for (k, v) in only {
                            map.entry(k).or_insert(v);
                        }
                    }
                }
            }
            for v in map.values_mut() {
                tidy(v);
            }
        }
        Value::Array(items) => items.iter_mut().for_each(tidy),
        _ => {}
    }
}

/// schemars `transform` of `[controller]`: `kind` may be left out, and
/// means `"smc"` then (the scenario reader's default).
pub(crate) fn smc_kind_is_optional(schema: &mut Schema) {
    let Some(Value::Array(variants)) = schema.get_mut("oneOf") else {
        return;
    };
    for variant in variants {
        let is_smc = variant
            .pointer("/properties/kind/const")
            .is_some_and(|k| k == "smc");
        if !is_smc {
            continue;
        }
        if let Some(Value::Array(required)) = variant.get_mut("required") {
            required.retain(|r| r != "kind");
        }
        if let Some(Value::Object(kind)) = variant.pointer_mut("/properties/kind") {
            kind.insert("default".into(), Value::String("smc".into()));
        }
    }
}
