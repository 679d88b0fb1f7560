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

/// The schema as it is published for editors (`schemas/*.schema.json`):
/// the same files accepted and refused as by `schema`, said where the
/// mistake is.
///
/// - A table tagged by `kind` or `type` (a `oneOf` of one table per tag)
///   becomes one branch per tag, `if` the tag is that value `then` that
///   table (the untagged default's branch also when the tag is absent),
///   and the tag an `enum`: an editor (Taplo, which validates with the
///   `jsonschema` crate) reports the mistake in the one table the tag
///   selects (`"gainz" is not one of [...]`) instead of "not valid under
///   any of the schemas listed in the 'oneOf'". The table also lists
///   every key of every tag with its description, for completion.
/// - `additionalProperties: false` becomes `propertyNames` (the keys of
///   the table): the message names the unknown key and lists the allowed
///   ones (`"mas" is not one of ["air_density", ...]`) instead of
///   "Additional properties are not allowed".
pub fn for_editors(schema: &Value) -> Value {
    let mut schema = schema.clone();
    editors(&mut schema);
    schema
}

fn editors(value: &mut Value) {
    match value {
        Value::Object(map) => {
            for v in map.values_mut() {
                editors(v);
            }
            if map.get("additionalProperties") == Some(&Value::Bool(false)) {
                let keys: Vec<Value> = map
                    .get("properties")
                    .and_then(Value::as_object)
                    .map(|p| p.keys().cloned().map(Value::String).collect())
                    .unwrap_or_default();
                map.remove("additionalProperties");
                map.insert("propertyNames".into(), serde_json::json!({ "enum": keys }));
            }
            discriminate(map);
        }
        Value::Array(items) => items.iter_mut().for_each(editors),
        _ => {}
    }
}

/// The tag every table of `variants` fixes with a `const`, and its values.
fn tag_of(variants: &[Value]) -> Option<(String, Vec<Value>)> {
    let consts = |v: &Value| -> Vec<(String, Value)> {
        v.get("properties")
            .and_then(Value::as_object)
            .map(|p| {
                p.iter()
                    .filter_map(|(k, s)| s.get("const").map(|c| (k.clone(), c.clone())))
                    .collect()
            })
            .unwrap_or_default()
    };
    let first = consts(variants.first()?);
    let tag = first.iter().map(|(k, _)| k).find(|k| {
        variants
            .iter()
            .all(|v| consts(v).iter().any(|(name, _)| name == *k))
    })?;
    let values = variants
        .iter()
        .map(|v| v.pointer(&format!("/properties/{tag}/const")).cloned())
        .collect::<Option<Vec<_>>>()?;
    Some((tag.clone(), values))
}

/// A tagged `oneOf` of tables as `if`/`then` branches (see [`for_editors`]).
fn discriminate(map: &mut serde_json::Map<String, Value>) {
    let Some(Value::Array(variants)) = map.get("oneOf") else {
        return;
    };
    if !variants
        .iter()
        .all(|v| v.get("type") == Some(&Value::String("object".into())))
    {
        return;
    }
    let Some((tag, values)) = tag_of(variants) else {
        return;
    };
    let mut keys = serde_json::Map::new();
    let mut branches = Vec::new();
    let mut always = true;
    for (variant, value) in variants.iter().zip(&values) {
        let tag_required = variant
            .get("required")
            .and_then(Value::as_array)
            .is_some_and(|r| r.iter().any(|k| k.as_str() == Some(tag.as_str())));
        always &= tag_required;
        let mut when = serde_json::json!({ "properties": { &tag: { "const": value } } });
        if tag_required {
            when["required"] = serde_json::json!([&tag]);
        }
        branches.push(serde_json::json!({ "if": when, "then": variant }));
        for (k, p) in variant
            .get("properties")
            .and_then(Value::as_object)
            .into_iter()
            .flatten()
        {
            if *k != tag {
                let description = p.get("description").cloned().unwrap_or(Value::Null);
                keys.entry(k.clone())
                    .or_insert_with(|| serde_json::json!({ "description": description }));
            }
        }
    }
    let default = variants
        .iter()
        .find_map(|v| v.pointer(&format!("/properties/{tag}/default")).cloned());
    let names: Vec<String> = values.iter().map(ToString::to_string).collect();
    let mut tag_schema = serde_json::json!({
        "enum": values,
        "description": format!(
            "One of {}: the table's other keys depend on it.",
            names.join(", ")
        ),
    });
    if let Some(d) = default {
        tag_schema["default"] = d;
    }
    keys.insert(tag.clone(), tag_schema);
    map.remove("oneOf");
    map.insert("type".into(), Value::String("object".into()));
    map.insert("properties".into(), Value::Object(keys));
    if always {
        map.insert("required".into(), serde_json::json!([&tag]));
    }
    map.insert("allOf".into(), Value::Array(branches));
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
    // NOTE: `kind = "python"` is read by hand (document.rs), not by a
    // spec of quad-controllers' list: its variant is written here.
    variants.push(serde_json::json!({
        "description": "`kind = \"python\"`: a Python controller (docs/your-controller.md), flown by `python -m quadsim run`; the `quad` binary refuses it.",
        "type": "object",
        "properties": {
            "kind": { "type": "string", "const": "python" },
            "entry": {
                "description": "The controller: `module:Class`, a class (or a function returning a controller) of an importable module, e.g. `pd:PD`.",
                "type": "string",
                "pattern": "^[^:]+:[^:]+$"
            },
            "args": {
                "description": "The keyword arguments the class is called with.",
                "type": "object"
            }
        },
        "required": ["kind", "entry"],
        "additionalProperties": false
    }));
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
