//! A scenario as a parsed TOML document: the one path from any source (a
//! file, `--set` overrides, a Python dict, a sweep's sampled values) to the
//! typed [`Scenario`] and its [`Plan`].
//!
//! The source is parsed once; overrides are set on the parsed table (never
//! on text); the table is then typed by serde, the sections whose schema
//! depends on a tag (`[controller]` by `kind`, each `[[mission]]` segment by
//! `type`) by their kind. Errors name the key, and the file's line and
//! column when the key is the file's (the [`Spans`] of its source), so a
//! file and the same file with a no-op `--set` are refused alike, with the
//! same message.

use std::path::Path;

use serde::Deserialize;

use super::Plan;
use super::build::Needs;
use super::classify::{classify, syntax};
use super::error::{ScenarioError, Tagged};
use super::key::KeyPath;
use super::overrides::Override;
use super::schema::{Scenario, SegmentKind, SegmentSpec};
use super::spans::Spans;
use crate::controller::{ControllerKind, ControllerSpec};

/// A parsed scenario document, with where its keys were in its source.
#[derive(Clone, Debug)]
pub struct Document {
    table: toml::Table,
    spans: Spans,
    origin: String,
    /// The key and the argument of every override set, in order: an error
    /// at one of these keys is the override's.
    overridden: Vec<(String, String)>,
    /// What an override is called in errors (`--set` on the command line).
    override_label: &'static str,
}

impl Document {
    /// Parses TOML text; `origin` names it in errors (a path or
    /// `<string>`).
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Syntax`] with the line and column.
    pub fn parse(source: &str, origin: &str) -> Result<Self, ScenarioError> {
        let table: toml::Table = toml::from_str(source).map_err(|e| syntax(origin, source, &e))?;
        Ok(Self {
            table,
            spans: Spans::of(source),
            origin: origin.to_string(),
            overridden: Vec::new(),
            override_label: "override",
        })
    }

    /// Reads and parses the file at `path`.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Io`] when it cannot be read, or a syntax error.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let origin = path.display().to_string();
        let source = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: origin.clone(),
            message: e.to_string(),
        })?;
        Self::parse(&source, &origin)
    }

    /// A document built in code (a Python dict): no source, so errors name
    /// keys only.
    pub fn from_table(table: toml::Table, origin: &str) -> Self {
        Self {
            table,
            spans: Spans::default(),
            origin: origin.to_string(),
            overridden: Vec::new(),
            override_label: "override",
        }
    }

    /// The document of a typed scenario (every key, defaults included).
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Type`] when a value has no TOML form (a seed beyond
    /// TOML's integers).
    pub fn from_scenario(scenario: &Scenario, origin: &str) -> Result<Self, ScenarioError> {
        let table = toml::Table::try_from(scenario).map_err(|e| ScenarioError::Type {
            origin: origin.to_string(),
            at: None,
            key: String::new(),
            message: format!("the scenario has no TOML form: {e}"),
        })?;
        Ok(Self::from_table(table, origin))
    }

    /// Where the document came from.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// Names the overrides `label` in errors (`"--set"` for the command
    /// line's; `"override"` by default): `--set vehicle.mass=-1: invalid
    /// value for ...`.
    #[must_use]
    pub fn overrides_called(mut self, label: &'static str) -> Self {
        self.override_label = label;
        self
    }

    /// `e` blamed on the override that set its key, if one did and the key
    /// is not (or no longer) in the file: its origin is `--set ARG`.
    fn blame(&self, e: ScenarioError) -> ScenarioError {
        if e.location().is_some() {
            return e;
        }
        let Some(key) = e.key() else { return e };
        let set_it = |k: &String| {
            key == k
                || key
                    .strip_prefix(k.as_str())
                    .is_some_and(|rest| rest.starts_with(['.', '[']))
        };
        match self.overridden.iter().rev().find(|(k, _)| set_it(k)) {
            Some((_, arg)) => {
                let origin = format!("{} {arg}", self.override_label);
                e.with_origin(&origin)
            }
            None => e,
        }
    }

    /// The parsed table.
    pub fn table(&self) -> &toml::Table {
        &self.table
    }

    /// The value at `key`, if set.
    pub fn get(&self, key: &KeyPath) -> Option<&toml::Value> {
        let mut parts = key.parts().iter();
        let first = parts.next()?;
        let mut node = self.table.get(first.name.as_str())?;
        if let Some(i) = first.index {
            node = node.get(i)?;
        }
        for part in parts {
            node = node.get(part.name.as_str())?;
            if let Some(i) = part.index {
                node = node.get(i)?;
            }
        }
        Some(node)
    }

    /// Sets one override. The key no longer points into the source: an
    /// error about it is the override's.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Override`] when the key cannot be set (an array
    /// index past the end, a key below a value).
    pub fn set(&mut self, o: &Override) -> Result<(), ScenarioError> {
        self.switch_controller_kind(&o.key, &o.value);
        o.key
            .set(&mut self.table, o.value.clone())
            .map_err(|message| ScenarioError::Override {
                arg: o.arg.clone(),
                message,
            })?;
        let key = o.key.to_string();
        self.spans.forget(&key);
        self.overridden.push((key, o.arg.clone()));
        Ok(())
    }

    /// Sets `key` to `value` (an override built in code: a sweep's sampled
    /// value); no text is formatted or parsed unless it fails.
    ///
    /// # Errors
    ///
    /// See [`Document::set`].
    pub fn set_value(&mut self, key: &KeyPath, value: toml::Value) -> Result<(), ScenarioError> {
        self.switch_controller_kind(key, &value);
        if let Err(message) = key.set(&mut self.table, value.clone()) {
            return Err(ScenarioError::Override {
                arg: format!("{key}={value}"),
                message,
            });
        }
        if !self.spans.is_empty() {
            self.spans.forget(&key.to_string());
        }
        Ok(())
    }

    /// Before `controller.kind` is set to another kind than the document's
    /// (absent: `"smc"`): drops the `[controller]` keys of the old kind, and
    /// keeps `[controller.model]`, the vehicle the controller believes, which
    /// every kind shares. So `--set controller.kind=pid` flies a scenario
    /// written for the sliding-mode controller with the PID's default tuning
    /// and the same model (and the same model uncertainty).
    fn switch_controller_kind(&mut self, key: &KeyPath, value: &toml::Value) {
        if key.to_string() != "controller.kind" {
            return;
        }
        let Some(toml::Value::Table(controller)) = self.table.get_mut("controller") else {
            return;
        };
        let current = controller
            .get("kind")
            .and_then(toml::Value::as_str)
            .unwrap_or(ControllerKind::default().name());
        if value.as_str() == Some(current) {
            return;
        }
        controller.retain(|k, _| k == "model");
        self.spans.forget("controller");
    }

    /// This document without its source's places: what a sweep's runs start
    /// from (their keys were checked against the file at load; their errors
    /// are their own values').
    #[must_use]
    pub fn without_spans(mut self) -> Self {
        self.spans = Spans::default();
        self
    }

    /// Sets every override, in order.
    ///
    /// # Errors
    ///
    /// See [`Document::set`].
    pub fn apply(&mut self, overrides: &[Override]) -> Result<(), ScenarioError> {
        overrides.iter().try_for_each(|o| self.set(o))
    }

    /// The typed scenario.
    ///
    /// # Errors
    ///
    /// The first error in the file's order: an unknown key (with the nearest
    /// valid one and the keys allowed there), a missing or mistyped value.
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        let root = self.typed::<Scenario>(toml::Value::Table(self.table.clone()), "");
        let controller = self.controller();
        let mission = self.mission();
        match (root, controller, mission) {
            (Ok(mut scenario), Ok((controller, python)), Ok(mission)) => {
                scenario.controller = controller;
                scenario.python_controller = python;
                scenario.mission = mission;
                Ok(scenario)
            }
            (root, controller, mission) => {
                let errors = [root.err(), controller.err(), mission.err()];
                Err(self.blame(first_in_file(errors.into_iter().flatten())))
            }
        }
    }

    /// The validated plan, its errors located in the source.
    ///
    /// # Errors
    ///
    /// See [`Document::scenario`] and [`Scenario::plan`].
    pub fn plan(&self) -> Result<Plan, ScenarioError> {
        self.plan_of(&self.scenario()?)
    }

    /// The validated plan of `scenario`, this document typed
    /// ([`Document::scenario`]), its errors located in the source.
    ///
    /// # Errors
    ///
    /// See [`Scenario::plan`].
    pub fn plan_of(&self, scenario: &Scenario) -> Result<Plan, ScenarioError> {
        scenario
            .plan_located(&self.origin, &self.spans, Needs::Mission)
            .map_err(|e| self.blame(e))
    }

    /// The validated plan of a document that gives only some tables of a
    /// scenario (a vehicle, a controller, noise, a world: what Python's
    /// `Plant`, `Controller` and env `world=` take), so no mission is
    /// needed; everything else as [`Document::plan`].
    ///
    /// # Errors
    ///
    /// See [`Document::scenario`] and [`Scenario::plan`].
    pub fn plan_tables(&self) -> Result<Plan, ScenarioError> {
        self.scenario()?
            .plan_located(&self.origin, &self.spans, Needs::Tables)
            .map_err(|e| self.blame(e))
    }

    /// `value`, the value at `prefix` (dotted), as a `T`.
    fn typed<T: for<'de> Deserialize<'de>>(
        &self,
        value: toml::Value,
        prefix: &str,
    ) -> Result<T, ScenarioError> {
        self.deserialize(value, prefix, |d| T::deserialize(d))
    }

    /// Runs `f` on a path-tracking deserializer of `value`, the value at
    /// `prefix`; errors are classified under the full dotted path.
    fn deserialize<T>(
        &self,
        value: toml::Value,
        prefix: &str,
        f: impl FnOnce(
            serde_path_to_error::Deserializer<'_, '_, toml::Value>,
        ) -> Result<T, toml::de::Error>,
    ) -> Result<T, ScenarioError> {
        let mut track = serde_path_to_error::Track::new();
        let result = f(serde_path_to_error::Deserializer::new(value, &mut track));
        result.map_err(|e| {
            let inner = track.path().to_string();
            let path = match (prefix.is_empty(), inner.as_str()) {
                (true, _) => inner.clone(),
                (false, "." | "") => prefix.to_string(),
                (false, p) if p.starts_with('[') => format!("{prefix}{p}"),
                (false, p) => format!("{prefix}.{p}"),
            };
            classify(&self.origin, Some(&self.spans), &path, e.message())
        })
    }

    /// `[controller]`, by its `kind` (default `"smc"`), or a Python
    /// controller (`kind = "python"`) with the default spec.
    fn controller(
        &self,
    ) -> Result<(ControllerSpec, Option<crate::controller::PythonController>), ScenarioError> {
        let Some(value) = self.table.get("controller") else {
            return Ok((ControllerSpec::default(), None));
        };
        let mut table = self.table_at(value, "controller", "a table ([controller])")?;
        if table.get("kind").and_then(toml::Value::as_str) == Some(crate::controller::PYTHON_KIND) {
            return self
                .python_controller(table)
                .map(|p| (ControllerSpec::default(), Some(p)));
        }
        let kind = match table.remove("kind") {
            None => ControllerKind::default(),
            Some(kind) => self.typed::<ControllerKind>(kind, "controller.kind")?,
        };
        self.deserialize(toml::Value::Table(table), "controller", |d| {
            crate::controller::deserialize_spec(kind, d)
        })
        .map(|spec| (spec, None))
        .map_err(|e| {
            with_tag(
                e,
                "kind",
                format!("a `kind = \"{}\"` controller", kind.name()),
            )
        })
    }

    /// `[controller]` of `kind = "python"`: `entry` (required,
    /// `module:Class`) and `args` (a table), nothing else.
    fn python_controller(
        &self,
        mut table: toml::Table,
    ) -> Result<crate::controller::PythonController, ScenarioError> {
        table.remove("kind");
        let invalid = |key: &str, value: String, allowed: &str| ScenarioError::Invalid {
            origin: self.origin.clone(),
            at: self.spans.value(key),
            key: key.to_owned(),
            value,
            allowed: allowed.to_owned(),
        };
        let entry = match table.remove("entry") {
            Some(toml::Value::String(e))
                if e.split_once(':')
                    .is_some_and(|(m, c)| !m.is_empty() && !c.is_empty()) =>
            {
                e
            }
            Some(other) => {
                return Err(invalid(
                    "controller.entry",
                    other.to_string(),
                    "must be \"module:Class\", a class of an importable module (e.g. \"pd:PD\")",
                ));
            }
            None => {
                return Err(invalid(
                    "controller.entry",
                    "missing".into(),
                    "is required with kind = \"python\": \"module:Class\" (e.g. \"pd:PD\")",
                ));
            }
        };
        let args = match table.remove("args") {
            None => toml::Table::new(),
            Some(toml::Value::Table(t)) => t,
            Some(other) => {
                return Err(invalid(
                    "controller.args",
                    other.to_string(),
                    "must be a table of the class's keyword arguments",
                ));
            }
        };
        if let Some(key) = table.keys().next() {
            return Err(invalid(
                &format!("controller.{key}"),
                String::new(),
                "is not a key of a `kind = \"python\"` controller: its keys are kind, entry, args",
            ));
        }
        Ok(crate::controller::PythonController { entry, args })
    }

    /// `[[mission]]`, each segment by its `type`.
    fn mission(&self) -> Result<Vec<SegmentSpec>, ScenarioError> {
        let Some(value) = self.table.get("mission") else {
            return Ok(Vec::new());
        };
        let items = value.as_array().ok_or_else(|| {
            self.type_error(
                "mission",
                "must be an array of tables ([[mission]] sections)",
            )
        })?;
        items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                let at = format!("mission[{i}]");
                let mut table = self.table_at(item, &at, "a table ([[mission]])")?;
                let kind = match table.remove("type") {
                    Some(kind) => self.typed::<SegmentKind>(kind, &format!("{at}.type"))?,
                    None => {
                        let kinds: Vec<&str> = SegmentKind::ALL.iter().map(|k| k.name()).collect();
                        return Err(ScenarioError::Invalid {
                            origin: self.origin.clone(),
                            at: self.spans.value(&at),
                            key: format!("{at}.type"),
                            value: "missing".into(),
                            allowed: format!("is required: one of {}", kinds.join(", ")),
                        });
                    }
                };
                self.deserialize(toml::Value::Table(table), &at, |d| kind.deserialize(d))
                    .map_err(|e| with_tag(e, "type", format!("a `{}` segment", kind.name())))
                    .map_err(other_kinds)
                    .map_err(|e| required_for(e, kind.name()))
            })
            .collect()
    }

    /// `value` (at `key`) as a table.
    fn table_at(
        &self,
        value: &toml::Value,
        key: &str,
        what: &str,
    ) -> Result<toml::Table, ScenarioError> {
        value
            .as_table()
            .cloned()
            .ok_or_else(|| self.type_error(key, &format!("must be {what}")))
    }

    fn type_error(&self, key: &str, message: &str) -> ScenarioError {
        ScenarioError::Type {
            origin: self.origin.clone(),
            at: self.spans.value(key),
            key: key.to_string(),
            message: message.to_string(),
        }
    }
}

/// An unknown key of a tagged table (`of`, e.g. a `hover` segment) also
/// allows its tag.
fn with_tag(mut e: ScenarioError, tag: &str, of: String) -> ScenarioError {
    if let ScenarioError::UnknownKey {
        allowed,
        tagged: tagged @ None,
        ..
    } = &mut e
    {
        allowed.insert(0, tag.to_string());
        *tagged = Some(Box::new(Tagged { of, note: None }));
    }
    e
}

/// An unknown key of a segment that other kinds of segment take is not a
/// typo: say which kinds take it instead of suggesting a spelling.
fn other_kinds(mut e: ScenarioError) -> ScenarioError {
    if let ScenarioError::UnknownKey {
        key,
        suggestion,
        tagged: Some(tagged),
        ..
    } = &mut e
    {
        let field = key.rsplit('.').next().unwrap_or(key);
        let kinds: Vec<String> = SegmentKind::ALL
            .into_iter()
            .filter(|k| {
                let mut probe = toml::Table::new();
                probe.insert(field.to_string(), toml::Value::Boolean(true));
                k.deserialize(toml::Value::Table(probe))
                    .err()
                    .is_none_or(|e| !e.message().starts_with("unknown field"))
            })
            .map(|k| format!("`{}`", k.name()))
            .collect();
        if !kinds.is_empty() {
            *suggestion = None;
            tagged.note = Some(format!(
                "`{field}` is a key of {} segments",
                kinds.join(", ")
            ));
        }
    }
    e
}

/// A missing key of a segment is required by its kind.
fn required_for(e: ScenarioError, kind: &str) -> ScenarioError {
    match e {
        ScenarioError::Type {
            origin,
            at,
            key,
            message,
        } if message == "this key is required" => ScenarioError::Invalid {
            origin,
            at,
            key,
            value: "missing".into(),
            allowed: format!("is required for a `{kind}` segment"),
        },
        e => e,
    }
}

/// The error that comes first in the file (located ones before the rest).
fn first_in_file(errors: impl Iterator<Item = ScenarioError>) -> ScenarioError {
    errors
        .min_by_key(|e| e.location().map_or((usize::MAX, 0), |l| (l.line, l.column)))
        .expect("called with at least one error")
}
