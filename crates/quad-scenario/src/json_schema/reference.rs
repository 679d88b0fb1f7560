//! `docs/scenario-format.md`: the reference page of the scenario and sweep
//! formats, written from their JSON Schemas, one table per TOML table
//! (every key: its type, default, allowed range and description).

use std::fmt::Write;

use serde_json::Value;

/// The scenario's top-level keys in the order of the page (the order of
/// [`Scenario`](crate::Scenario)'s fields); keys not listed follow
/// alphabetically.
const SCENARIO_ORDER: [&str; 14] = [
    "name",
    "description",
    "sim",
    "vehicle",
    "controller",
    "initial",
    "mission",
    "wind",
    "disturbance",
    "noise",
    "estimator",
    "output",
    "pass",
    "limits",
];

/// The reference page of the scenario and sweep formats (Markdown).
pub fn reference(scenario: &Value, sweep: &Value) -> String {
    let mut page = String::from(
        "# Scenario and sweep files: the reference\n\n\
<!-- Generated from schemas/*.schema.json by `cargo run -p quad-sweep --example schema`; \
do not edit: quad-sweep's tests fail while this page differs from the generated one. -->\n\n\
Every key of a scenario file (`quad run FILE`, `quadsim.run(FILE)`) and of a sweep file \
(`quad sweep FILE`), with its type, default, allowed range and meaning. Units are SI \
(angles in rad). A key that is absent takes its default; \"—\" means none (the key is \
optional and its description says what absence means, or it is required). Unknown keys \
are refused. The same facts, as JSON Schemas an editor can check a file against while \
it is typed, are `schemas/scenario.schema.json` and `schemas/sweep.schema.json` \
(README, \"Scenario files in an editor\"); the commented starter scenario is `scenarios/starter.toml` \
(`quad init`).\n\n\
The ranges are those the scenario reader enforces on its own; some checks involve \
several keys (the loop rates must divide one another, a `helix` needs `climb_rate`, \
the controller's model must be able to hover) and are made when the scenario is \
checked (`quad check FILE`), with an error naming the key.\n\n",
    );
    page.push_str("## Scenario files\n\n");
    let mut w = Writer {
        root: scenario,
        out: &mut page,
    };
    let root = w.resolve(scenario);
    w.table(root, "", 3, Some(&SCENARIO_ORDER));
    page.push_str("## Sweep files\n\n");
    let mut w = Writer {
        root: sweep,
        out: &mut page,
    };
    let root = w.resolve(sweep);
    w.table(root, "", 3, None);
    while page.ends_with("\n\n") {
        page.pop();
    }
    page
}

struct Writer<'a> {
    root: &'a Value,
    out: &'a mut String,
}

/// A sub-table to describe after the current one.
struct Sub<'a> {
    /// Its heading: `[sim]`, `[[mission]] type = "hover"`.
    heading: String,
    /// Its key path, the prefix of its own sub-tables.
    path: String,
    schema: &'a Value,
}

impl<'a> Writer<'a> {
    /// `node` with a `$ref` (or an `allOf` of one `$ref`) followed.
    fn resolve(&self, node: &'a Value) -> &'a Value {
        if let Some(Value::String(r)) = node.get("$ref") {
            let path = r.trim_start_matches('#');
            return self.resolve(self.root.pointer(path).expect("schemars' $ref resolves"));
        }
        if let Some(Value::Array(all)) = node.get("allOf")
            && all.len() == 1
        {
            return self.resolve(&all[0]);
        }
        node
    }

    /// A table's rows, then its sub-tables, at heading level `level`.
    fn table(&mut self, node: &'a Value, path: &str, level: usize, order: Option<&[&str]>) {
        let node = self.resolve(node);
        if let Some(text) = description(node)
            && !path.is_empty()
        {
            let _ = writeln!(self.out, "{text}\n");
        }
        let Some(Value::Object(props)) = node.get("properties") else {
            return;
        };
        let required: Vec<&str> = match node.get("required") {
            Some(Value::Array(r)) => r.iter().filter_map(Value::as_str).collect(),
            _ => Vec::new(),
        };
        let mut keys: Vec<&String> = props.keys().collect();
        if let Some(order) = order {
            keys.sort_by_key(|k| order.iter().position(|o| o == k).unwrap_or(usize::MAX));
        }
        self.out
            .push_str("| key | type | default | allowed | description |\n|---|---|---|---|---|\n");
        let mut subs = Vec::new();
        for key in keys {
            let prop = &props[key.as_str()];
            let full = if path.is_empty() {
                key.to_string()
            } else {
                format!("{path}.{key}")
            };
            let target = self.resolve(prop);
            let (kind, sub) = self.kind(target, &full);
            subs.extend(sub);
            let default = match prop.get("default").or_else(|| target.get("default")) {
                Some(v) => format!("`{}`", toml_literal(v)),
                None if required.contains(&key.as_str()) => "required".to_string(),
                None => "—".to_string(),
            };
            let text = description(prop)
                .or_else(|| description(target))
                .unwrap_or_else(|| match target.get("const") {
                    Some(_) => "The kind of this table.".into(),
                    None => String::new(),
                });
            let _ = writeln!(
                self.out,
                "| `{full}` | {kind} | {default} | {} | {} |",
                allowed(target).unwrap_or_else(|| "—".into()),
                cell(&text)
            );
        }
        self.out.push('\n');
        for sub in subs {
            let hashes = "#".repeat(level);
            let _ = writeln!(self.out, "{hashes} `{}`\n", sub.heading);
            self.table(sub.schema, &sub.path, (level + 1).min(4), None);
        }
    }

    /// The type column of a key, and the sub-tables it opens.
    fn kind(&self, node: &'a Value, path: &str) -> (String, Vec<Sub<'a>>) {
        if node.get("properties").is_some() {
            let sub = Sub {
                heading: format!("[{path}]"),
                path: path.to_string(),
                schema: node,
            };
            return ("table".into(), vec![sub]);
        }
        if let Some(Value::Array(variants)) = node.get("oneOf")
            && let Some(subs) = self.tagged(variants, &format!("[{path}]"), path)
        {
            return ("table, by kind".into(), subs);
        }
        if node.get("type") == Some(&Value::String("array".into()))
            && let Some(items) = node.get("items")
        {
            let items = self.resolve(items);
            if items.get("properties").is_some() {
                let sub = Sub {
                    heading: format!("[[{path}]]"),
                    path: format!("{path}[i]"),
                    schema: items,
                };
                return ("array of tables".into(), vec![sub]);
            }
            if let Some(Value::Array(variants)) = items.get("oneOf")
                && let Some(subs) =
                    self.tagged(variants, &format!("[[{path}]]"), &format!("{path}[i]"))
            {
                return ("array of tables, by type".into(), subs);
            }
        }
        (self.type_name(node), Vec::new())
    }

    /// The variants of an internally tagged table (`kind`, `type`), each a
    /// sub-table, or `None` when `variants` are not tables.
    fn tagged(&self, variants: &'a [Value], heading: &str, path: &str) -> Option<Vec<Sub<'a>>> {
        let mut subs = Vec::new();
        for v in variants {
            let v = self.resolve(v);
            let Some(Value::Object(props)) = v.get("properties") else {
                return None;
            };
            let (tag, value) = props
                .iter()
                .find_map(|(k, p)| p.get("const").map(|c| (k, c)))?;
            subs.push(Sub {
                heading: format!("{heading} {tag} = {}", toml_literal(value)),
                path: path.to_string(),
                schema: v,
            });
        }
        Some(subs)
    }

    /// A value's type, in TOML terms.
    fn type_name(&self, node: &Value) -> String {
        let node = self.resolve(node);
        if let Some(c) = node.get("const") {
            return format!("`{}`", toml_literal(c));
        }
        if let Some(Value::Array(values)) = node.get("enum") {
            return values
                .iter()
                .map(|v| format!("`{}`", toml_literal(v)))
                .collect::<Vec<_>>()
                .join(", ");
        }
        for key in ["oneOf", "anyOf"] {
            if let Some(Value::Array(alts)) = node.get(key) {
                return alts
                    .iter()
                    .map(|a| self.type_name(a))
                    .collect::<Vec<_>>()
                    .join(" or ");
            }
        }
        match node.get("type").and_then(Value::as_str) {
            Some("number") => "float".into(),
            Some("integer") => "integer".into(),
            Some("boolean") => "boolean".into(),
            Some("string") => "string".into(),
            Some("object") => "table".into(),
            Some("array") => {
                let item = node
                    .get("items")
                    .map(|i| self.type_name(i))
                    .unwrap_or_else(|| "any".into());
                match (node.get("minItems"), node.get("maxItems")) {
                    (Some(a), Some(b)) if a == b => format!("[{item}; {a}]"),
                    _ => format!("array of {item}"),
                }
            }
            _ => "any".into(),
        }
    }
}

/// The allowed range of a value (its items' for an array), in words.
fn allowed(node: &Value) -> Option<String> {
    let mut parts = bounds(node);
    if let Some(items) = node.get("items") {
        let each = bounds(items);
        if !each.is_empty() {
            parts.push(format!("each {}", each.join(", ")));
        }
    }
    if let Some(n) = node.get("minItems")
        && node.get("maxItems") != Some(n)
    {
        parts.push(format!(
            "at least {n} item{}",
            if n == 1 { "" } else { "s" }
        ));
    }
    (!parts.is_empty()).then(|| parts.join(", "))
}

fn bounds(node: &Value) -> Vec<String> {
    let mut parts = Vec::new();
    let number = |k: &str| {
        node.get(k).map(|v| match v.as_f64() {
            Some(std::f64::consts::FRAC_PI_2) => "π/2".to_string(),
            _ if v.as_u64() == Some(i64::MAX as u64) => "2^63 − 1".to_string(),
            _ => toml_literal(v),
        })
    };
    match (number("exclusiveMinimum"), number("minimum")) {
        (Some(v), _) => parts.push(format!("> {v}")),
        (None, Some(v)) => parts.push(format!("≥ {v}")),
        _ => {}
    }
    match (number("exclusiveMaximum"), number("maximum")) {
        (Some(v), _) => parts.push(format!("< {v}")),
        (None, Some(v)) => parts.push(format!("≤ {v}")),
        _ => {}
    }
    parts
}

/// A description on one line.
fn description(node: &Value) -> Option<String> {
    let text = node.get("description")?.as_str()?;
    Some(text.split_whitespace().collect::<Vec<_>>().join(" "))
}

/// Text for a table cell: `|` escaped.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// A JSON value as TOML writes it.
fn toml_literal(v: &Value) -> String {
    match v {
        Value::String(s) => format!("{s:?}"),
        Value::Array(items) => format!(
            "[{}]",
            items
                .iter()
                .map(toml_literal)
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Value::Number(n) => {
            if n.is_f64() {
                let f = n.as_f64().unwrap_or(f64::NAN);
                if f == f.trunc() && f.abs() < 1e15 {
                    format!("{f:.1}")
                } else {
                    format!("{f}")
                }
            } else {
                n.to_string()
            }
        }
        Value::Object(map) => format!(
            "{{ {} }}",
            map.iter()
                .map(|(k, v)| format!("{k} = {}", toml_literal(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        other => other.to_string(),
    }
}
