//! `quadsim.Scenario`: a parsed scenario file, editable by dotted key.

use std::path::PathBuf;

use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use quad_scenario::{self as sc, Override, Plan};

use crate::convert;
use crate::errors;

/// A scenario: the typed content of a scenario file (`[sim]`, `[vehicle]`,
/// `[[mission]]`, ...), with its parsed document (for errors located in its
/// file) and the name of where it came from.
///
/// Build it with `Scenario.load(path)`, `Scenario.from_toml(text)`,
/// `Scenario.from_dict(d)` or `Scenario(source)`; edit it by dotted key
/// (`sc["vehicle.mass"] = 0.8`, `sc["mission[1].altitude"] = 2`), each edit
/// checked against the schema at once.
#[pyclass(module = "quadsim", from_py_object)]
#[derive(Clone)]
pub struct Scenario {
    /// The typed scenario.
    pub inner: sc::Scenario,
    /// The document it was typed from: overrides are set on it, and
    /// validation errors are located in its source.
    doc: sc::Document,
    /// Where it came from (a path, `<string>`, `<dict>`), for error messages.
    pub origin: String,
}

/// Where a scenario argument comes from.
enum Source {
    Path(PathBuf),
    Text(String, &'static str),
    Table(toml::Table),
    Typed(Box<Scenario>),
}

fn source(obj: &Bound<'_, PyAny>) -> PyResult<Source> {
    if let Ok(s) = obj.cast::<Scenario>() {
        return Ok(Source::Typed(Box::new(s.borrow().clone())));
    }
    if let Ok(dict) = obj.cast::<PyDict>() {
        return Ok(Source::Table(convert::dict_to_table(dict, "")?));
    }
    if obj.is_instance_of::<PyString>() {
        let s: String = obj.extract()?;
        // A path has no newline and no `=`; TOML text of a scenario has both
        // or at least the `name = ...` assignment.
        return Ok(if s.contains('\n') || s.contains('=') {
            Source::Text(s, "<string>")
        } else {
            Source::Path(PathBuf::from(s))
        });
    }
    if obj.hasattr("__fspath__")? {
        let os = obj.py().import("os")?;
        let path: PathBuf = os.call_method1("fspath", (obj,))?.extract()?;
        return Ok(Source::Path(path));
    }
    let ty = obj.get_type().name()?;
    Err(crate::errors::argument(format!(
        "scenario: expected a path, TOML text, a dict or a quadsim.Scenario, got {ty}"
    )))
}

/// Parses any scenario argument with `overrides` set on its document.
pub fn resolve(obj: &Bound<'_, PyAny>, overrides: &[Override]) -> PyResult<Scenario> {
    let py = obj.py();
    let doc = match source(obj)? {
        Source::Typed(s) if overrides.is_empty() => return Ok(*s),
        Source::Typed(s) => s.doc,
        Source::Table(table) => sc::Document::from_table(table, "<dict>"),
        Source::Text(text, origin) => py
            .detach(|| sc::Document::parse(&text, origin))
            .map_err(|e| errors::from_scenario(&e))?,
        Source::Path(path) => py
            .detach(|| sc::Document::load(&path))
            .map_err(|e| errors::from_scenario(&e))?,
    };
    Scenario::typed(py, doc, overrides)
}

impl Scenario {
    /// `doc` with `overrides` set, typed.
    fn typed(py: Python<'_>, mut doc: sc::Document, overrides: &[Override]) -> PyResult<Self> {
        let inner = py
            .detach(|| {
                doc.apply(overrides)?;
                doc.scenario()
            })
            .map_err(|e| errors::from_scenario(&e))?;
        let origin = doc.origin().to_string();
        Ok(Self { inner, doc, origin })
    }

    /// The scenario as TOML text.
    pub fn toml_text(&self) -> PyResult<String> {
        toml::to_string(&self.inner).map_err(|e| {
            errors::scenario(format!(
                "{}: cannot write the scenario as TOML: {e}",
                self.origin
            ))
        })
    }

    /// The scenario as a TOML value (every key, defaults included).
    fn toml_value(&self) -> PyResult<toml::Value> {
        toml::Value::try_from(&self.inner).map_err(|e| {
            errors::scenario(format!(
                "{}: cannot write the scenario as TOML: {e}",
                self.origin
            ))
        })
    }

    /// Validates the scenario into a [`Plan`], its errors located in its
    /// file when it came from one.
    pub fn plan(&self) -> PyResult<Plan> {
        self.doc
            .plan_of(&self.inner)
            .map_err(|e| errors::from_scenario(&e))
    }
}

#[pymethods]
impl Scenario {
    /// `Scenario(source, overrides=None, **overrides)`: a path, TOML text, a
    /// dict or another Scenario, with overrides applied.
    #[new]
    #[pyo3(signature = (source, overrides = None, **kwargs))]
    fn new(
        source: &Bound<'_, PyAny>,
        overrides: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        resolve(source, &convert::overrides(overrides, kwargs)?)
    }

    /// Reads and parses the scenario file at `path`.
    #[staticmethod]
    fn load(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = crate::args::path(path, "path")?;
        let doc = sc::Document::load(&path).map_err(|e| errors::from_scenario(&e))?;
        Self::typed(py, doc, &[])
    }

    /// Parses scenario TOML text; `origin` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, origin = None), text_signature = "(text, origin=\"<string>\")")]
    fn from_toml(
        py: Python<'_>,
        text: &Bound<'_, PyAny>,
        origin: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let text = crate::args::string(text, "text")?;
        let origin =
            crate::args::optional_string(origin, "origin")?.unwrap_or_else(|| "<string>".into());
        let doc = sc::Document::parse(&text, &origin).map_err(|e| errors::from_scenario(&e))?;
        Self::typed(py, doc, &[])
    }

    /// A scenario from a dict with the file's structure
    /// (`{"name": "x", "sim": {"duration": 5.0}, "mission": [{...}]}`).
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !d.is_instance_of::<PyDict>() {
            return Err(errors::argument(format!(
                "d = {}: expected a dict with a scenario file's structure",
                crate::args::shown(d)
            )));
        }
        resolve(d, &[])
    }

    /// The scenario's name (its output folder).
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    #[setter]
    fn set_name(&mut self, py: Python<'_>, name: &Bound<'_, PyAny>) -> PyResult<()> {
        let name = crate::args::string(name, "name")?;
        let set = Override::new("name", toml::Value::String(name))
            .map_err(|e| errors::from_scenario(&e))?;
        *self = Self::typed(py, self.doc.clone(), &[set])?;
        Ok(())
    }

    /// Where the scenario came from: a path, `<string>` or `<dict>`.
    #[getter]
    fn origin(&self) -> &str {
        &self.origin
    }

    /// Checks every value and builds the run without running it (what
    /// `quad check` does). Raises ScenarioError or SimulationError.
    fn validate(&self, py: Python<'_>) -> PyResult<()> {
        let plan = self.plan()?;
        py.detach(|| quad_sim::Simulation::new(plan.setup).map(drop))
            .map_err(|e| errors::from_setup(&self.origin, &e))
    }

    /// The scenario as TOML text (every key, defaults included).
    fn to_toml(&self) -> PyResult<String> {
        self.toml_text()
    }

    /// The scenario as a dict (every key, defaults included).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::from_toml(py, &self.toml_value()?)
    }

    /// A copy with `overrides` applied.
    #[pyo3(signature = (overrides = None, **kwargs))]
    fn replace(
        &self,
        py: Python<'_>,
        overrides: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let overrides = convert::overrides(overrides, kwargs)?;
        Self::typed(py, self.doc.clone(), &overrides)
    }

    /// The value at dotted `key` (`"sim.duration"`, `"mission[0].type"`);
    /// KeyError when the key is not set (an optional key left to its preset).
    fn __getitem__<'py>(
        &self,
        py: Python<'py>,
        key: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let key = &crate::args::string(key, "key")?;
        let root = self.toml_value()?;
        match convert::lookup(&root, key)? {
            Some(v) => convert::from_toml(py, v),
            None => Err(PyKeyError::new_err(format!(
                "`{key}` is not set in the scenario (an optional key takes its preset's value)"
            ))),
        }
    }

    /// The value at dotted `key`, or `default` when it is not set.
    #[pyo3(signature = (key, default = None))]
    fn get<'py>(
        &self,
        py: Python<'py>,
        key: &Bound<'py, PyAny>,
        default: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let key = &crate::args::string(key, "key")?;
        let root = self.toml_value()?;
        match convert::lookup(&root, key)? {
            Some(v) => convert::from_toml(py, v),
            None => Ok(default.unwrap_or_else(|| py.None().into_bound(py))),
        }
    }

    fn __contains__(&self, key: &Bound<'_, PyAny>) -> PyResult<bool> {
        let key = &crate::args::string(key, "key")?;
        Ok(convert::lookup(&self.toml_value()?, key)?.is_some())
    }

    /// Sets dotted `key` to `value`, as `--set key=value` does; raises
    /// ScenarioError for an unknown key (with the nearest valid one) or a
    /// value of the wrong type. The scenario is unchanged on error.
    fn __setitem__(&mut self, key: &Bound<'_, PyAny>, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let key = &crate::args::string(key, "key")?;
        let assignment = convert::assignment(key, value)?;
        *self = Self::typed(value.py(), self.doc.clone(), &[assignment])?;
        Ok(())
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Scenario>()
            .is_ok_and(|o| o.borrow().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, origin={:?})",
            self.inner.name, self.origin
        )
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py
            .import("quadsim._quadsim")?
            .getattr("_restore_scenario")?;
        let args = PyTuple::new(py, [self.toml_text()?, self.origin.clone()])?;
        Ok((restore, args))
    }
}

/// Rebuilds a pickled [`Scenario`] from its TOML text and origin.
#[pyfunction]
#[pyo3(name = "_restore_scenario")]
pub fn restore_scenario(py: Python<'_>, text: &str, origin: &str) -> PyResult<Scenario> {
    let doc = sc::Document::parse(text, origin).map_err(|e| errors::from_scenario(&e))?;
    Scenario::typed(py, doc, &[])
}
