//! The committed schemas and reference page are the generated ones, and the
//! schemas say what the scenario reader does about tags and defaults.
//! (tests/python/test_schema.py validates every shipped file against them
//! and checks that broken ones are refused.)

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::{SCENARIO_FILE, SWEEP_FILE, for_editors, reference, scenario, sweep, to_text};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn assert_committed(path: &Path, generated: &str) {
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        committed == generated,
        "{} is not the generated file: run `cargo run -p quad-sweep --example schema` and commit the result",
        path.display()
    );
}

#[test]
fn the_committed_schemas_are_the_generated_ones() {
    assert_committed(
        &root().join("schemas").join(SCENARIO_FILE),
        &to_text(&for_editors(&scenario())),
    );
    assert_committed(
        &root().join("schemas").join(SWEEP_FILE),
        &to_text(&for_editors(&sweep())),
    );
}

#[test]
fn the_reference_page_is_the_generated_one() {
    assert_committed(
        &root().join("docs/scenario-format.md"),
        &reference(&scenario(), &sweep()),
    );
}

#[test]
fn the_schemas_are_draft_07_and_refuse_unknown_keys() {
    for schema in [scenario(), sweep()] {
        assert_eq!(schema["$schema"], "http://json-schema.org/draft-07/schema#");
        assert_eq!(schema["additionalProperties"], false);
    }
}

/// `node` with its `$ref` (or `allOf` of one `$ref`) followed.
fn resolve<'a>(schema: &'a Value, node: &'a Value) -> &'a Value {
    if let Some(r) = node.get("$ref").and_then(Value::as_str) {
        return resolve(schema, schema.pointer(r.trim_start_matches('#')).unwrap());
    }
    match node.get("allOf").and_then(Value::as_array) {
        Some(all) if all.len() == 1 => resolve(schema, &all[0]),
        _ => node,
    }
}

/// The variant of a tagged `oneOf` whose `tag` is `value`.
fn variant<'a>(schema: &'a Value, at: &str, tag: &str, value: &str) -> &'a Value {
    let node = resolve(schema, &schema["properties"][at]);
    let node = match node.get("items") {
        Some(items) => resolve(schema, items),
        None => node,
    };
    node["oneOf"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["properties"][tag]["const"] == value)
        .unwrap_or_else(|| panic!("no {at} variant {tag} = {value}"))
}

fn required(v: &Value) -> Vec<&str> {
    v["required"]
        .as_array()
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default()
}

#[test]
fn each_tagged_table_takes_its_own_keys_and_the_smc_kind_is_the_default() {
    let s = scenario();
    for kind in quad_sim::controller::ControllerKind::ALL {
        let v = variant(&s, "controller", "kind", kind.name());
        assert_eq!(v["additionalProperties"], false, "{}", kind.name());
        // `kind` is required but for the SMC, the reader's default.
        assert_eq!(
            required(v).contains(&"kind"),
            kind != quad_sim::controller::ControllerKind::Smc,
            "{}",
            kind.name()
        );
    }
    for kind in quad_scenario::schema::SegmentKind::ALL {
        let v = variant(&s, "mission", "type", kind.name());
        assert_eq!(v["additionalProperties"], false, "{}", kind.name());
        assert!(required(v).contains(&"type"), "{}", kind.name());
    }
}

#[test]
fn defaults_are_those_of_the_reader() {
    let s = scenario();
    let sim = s.pointer("/definitions/Sim/properties").unwrap();
    let d = quad_scenario::schema::Sim::default();
    assert_eq!(sim["duration"]["default"], d.duration);
    assert_eq!(sim["plant_dt"]["default"], d.plant_dt);
    assert_eq!(sim["inner_rate"]["default"], d.inner_rate);
    assert_eq!(sim["outer_rate"]["default"], d.outer_rate);
    assert_eq!(sim["plant_dt"]["maximum"], quad_scenario::MAX_PLANT_DT);
}
