//! `quadsim.Sweep`, `quadsim.SweepResult` and the native halves of
//! `quadsim.sweep` and `quadsim.boundary`: quad-sim's Monte Carlo sweeps
//! (`quad sweep`) from Python. The runs, their seeds, the CSV and the
//! summary are quad-sim's; this module converts arguments and results.
//!
//! A `Sweep` pickles as its texts (the sweep file's and the base
//! scenario's), never as paths, so a batch of runs (`_sweep_batch`) can be
//! flown by a process or machine that has neither file; a `SweepResult`
//! pickles as its `Sweep` and its rows, every f64 as its bits.

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::{PyImportError, PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use quad_sim::sweep::output::{self, SweepSummary};
use quad_sim::sweep::schema::BoundarySpec;
use quad_sim::sweep::{
    self as qs, Adjustments, Law, RunEnd, RunMetrics, RunOutcome, RunResult, SweepError,
};

use crate::{convert, errors};

/// A sweep error as the CLI words it: bad files and keys are
/// `ScenarioError`s, a refused base scenario a `SimulationError`.
fn from_sweep(e: SweepError) -> PyErr {
    match &e {
        SweepError::Setup { .. } | SweepError::Threads { .. } => errors::simulation(e.to_string()),
        SweepError::Output(o) => errors::from_output(o),
        SweepError::Range { .. } => PyValueError::new_err(e.to_string()),
        _ => errors::scenario(e.to_string()),
    }
}

fn threads_arg(threads: Option<usize>) -> PyResult<Option<usize>> {
    if threads == Some(0) {
        return Err(PyValueError::new_err(
            "threads must be at least 1 (None: every core)",
        ));
    }
    Ok(threads)
}

/// A validated sweep: a sweep file (`[sweep]`, as `quad sweep` reads it),
/// its base scenario's text, and the command line's adjustments.
///
/// `Sweep(sweep, *, runs=None, seed=None, overrides=None)`: `sweep` is the
/// path of a sweep file or its TOML text (its `scenario = ...` relative to
/// the file's folder, or to the current directory for text), or another
/// `Sweep` (then adjusted as by `replace`); `runs`,
/// `seed` and `overrides` (a dict or a list of `"KEY=VALUE"`, added to the
/// file's) are `quad sweep --runs/--seed/--set`. Picklable as its texts.
#[pyclass(module = "quadsim", frozen)]
pub struct Sweep {
    inner: qs::Sweep,
    adjust: Adjustments,
}

impl Sweep {
    /// This sweep rebuilt from its texts with `more` adjustments on top:
    /// `runs`, `seed` and `boundary` replace, overrides are appended.
    fn adjusted(&self, py: Python<'_>, more: Adjustments) -> PyResult<Self> {
        let a = &self.adjust;
        let adjust = Adjustments {
            runs: more.runs.or(a.runs),
            seed: more.seed.or(a.seed),
            overrides: [a.overrides.clone(), more.overrides].concat(),
            boundary: more.boundary.or_else(|| a.boundary.clone()),
        };
        let s = &self.inner;
        py.detach(|| Self::rebuild(s.text(), &s.origin, s.dir(), s.scenario_source(), adjust))
    }

    fn rebuild(
        text: &str,
        origin: &str,
        dir: &Path,
        scenario: &str,
        adjust: Adjustments,
    ) -> PyResult<Self> {
        let inner =
            qs::Sweep::from_texts(text, origin, dir, scenario, &adjust).map_err(from_sweep)?;
        Ok(Self { inner, adjust })
    }
}

/// Loads a sweep file (a path) or parses sweep text, as `quad sweep` does.
fn load(sweep: &Bound<'_, PyAny>, adjust: &Adjustments) -> PyResult<qs::Sweep> {
    let py = sweep.py();
    if sweep.is_instance_of::<PyString>() {
        let s: String = sweep.extract()?;
        // As for scenarios: text has a newline or an `=`, a path neither.
        if s.contains('\n') || s.contains('=') {
            py.detach(|| qs::Sweep::parse(&s, "<string>", Path::new("."), adjust))
        } else {
            py.detach(|| qs::Sweep::load(Path::new(&s), adjust))
        }
    } else if sweep.hasattr("__fspath__")? {
        let path: PathBuf = py
            .import("os")?
            .call_method1("fspath", (sweep,))?
            .extract()?;
        py.detach(|| qs::Sweep::load(&path, adjust))
    } else {
        let ty = sweep.get_type().name()?;
        return Err(PyTypeError::new_err(format!(
            "sweep: expected the path of a sweep file, its TOML text or a quadsim.Sweep, got {ty}"
        )));
    }
    .map_err(from_sweep)
}

#[pymethods]
impl Sweep {
    #[new]
    #[pyo3(signature = (sweep, *, runs = None, seed = None, overrides = None))]
    fn new(
        sweep: &Bound<'_, PyAny>,
        runs: Option<usize>,
        seed: Option<u64>,
        overrides: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let adjust = Adjustments {
            runs,
            seed,
            overrides: convert::args(&convert::overrides(overrides, None)?),
            boundary: None,
        };
        if let Ok(given) = sweep.cast::<Sweep>() {
            return given.get().adjusted(sweep.py(), adjust);
        }
        let inner = load(sweep, &adjust)?;
        Ok(Self { inner, adjust })
    }

    /// A copy with `runs` or `seed` replaced, `overrides` added after the
    /// current ones (rebuilt from the texts: no file is read).
    #[pyo3(signature = (*, runs = None, seed = None, overrides = None))]
    fn replace(
        &self,
        py: Python<'_>,
        runs: Option<usize>,
        seed: Option<u64>,
        overrides: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let more = Adjustments {
            runs,
            seed,
            overrides: convert::args(&convert::overrides(overrides, None)?),
            boundary: None,
        };
        self.adjusted(py, more)
    }

    /// Number of Monte Carlo runs (grid points × samples).
    #[getter]
    fn runs(&self) -> usize {
        self.inner.runs()
    }

    /// The sweep's name (`sweep.name`).
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The master seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// The varied parameters' keys, in file (and column) order.
    #[getter]
    fn parameters(&self) -> Vec<String> {
        self.inner
            .parameters
            .iter()
            .map(|p| p.key.clone())
            .collect()
    }

    /// The base scenario's path (as in sweep.json and replay commands).
    #[getter]
    fn scenario(&self) -> String {
        self.inner.scenario_origin()
    }

    /// The base scenario's TOML text (what runs everywhere, also where the
    /// file is not).
    #[getter]
    fn scenario_text(&self) -> &str {
        self.inner.scenario_source()
    }

    /// The fixed overrides of every run (the file's, then `overrides`).
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.inner.overrides.clone()
    }

    /// Flies runs `start..stop` (every run by default) on `threads` worker
    /// threads (None: every core), without the GIL.
    #[pyo3(signature = (threads = None, start = 0, stop = None))]
    fn run(
        slf: &Bound<'_, Self>,
        threads: Option<usize>,
        start: usize,
        stop: Option<usize>,
    ) -> PyResult<SweepResult> {
        let threads = threads_arg(threads)?;
        let this = slf.get();
        let stop = stop.unwrap_or_else(|| this.inner.runs());
        let runs = slf
            .py()
            .detach(|| this.inner.run_range(start..stop, threads, &|| {}))
            .map_err(from_sweep)?;
        Ok(SweepResult {
            sweep: slf.clone().unbind(),
            runs,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Sweep(name={:?}, scenario={:?}, runs={}, seed={}, parameters={:?})",
            self.inner.name,
            self.inner.scenario_origin(),
            self.inner.runs(),
            self.inner.seed,
            self.parameters()
        )
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py.import("quadsim._quadsim")?.getattr("_restore_sweep")?;
        let s = &self.inner;
        let args = (
            s.text(),
            &s.origin,
            s.dir().display().to_string(),
            s.scenario_source(),
            (
                self.adjust.runs,
                self.adjust.seed,
                self.adjust.overrides.clone(),
            ),
        )
            .into_pyobject(py)?;
        Ok((restore, args))
    }
}

/// Rebuilds a pickled [`Sweep`] from its texts: reads no file.
#[pyfunction]
#[pyo3(name = "_restore_sweep")]
pub fn restore_sweep(
    py: Python<'_>,
    text: &str,
    origin: &str,
    dir: PathBuf,
    scenario: &str,
    adjust: (Option<usize>, Option<u64>, Vec<String>),
) -> PyResult<Sweep> {
    let (runs, seed, overrides) = adjust;
    let adjust = Adjustments {
        runs,
        seed,
        overrides,
        boundary: None,
    };
    py.detach(|| Sweep::rebuild(text, origin, &dir, scenario, adjust))
}

/// `_sweep_batch(sweep, start, stop, threads=1) -> SweepResult`: runs
/// `start..stop` of `sweep`, the unit of work `quadsim.sweep` submits to an
/// executor (a module-level function, picklable by name).
#[pyfunction]
#[pyo3(name = "_sweep_batch", signature = (sweep, start, stop, threads = Some(1)), text_signature = "(sweep, start, stop, threads=1)")]
pub fn sweep_batch(
    sweep: &Bound<'_, Sweep>,
    start: usize,
    stop: usize,
    threads: Option<usize>,
) -> PyResult<SweepResult> {
    Sweep::run(sweep, threads, start, Some(stop))
}

/// `_sweep_concat(sweep, parts) -> SweepResult`: batches of `sweep`, in
/// index order, covering every run once, as one result.
#[pyfunction]
#[pyo3(name = "_sweep_concat")]
pub fn sweep_concat(
    sweep: &Bound<'_, Sweep>,
    parts: Vec<PyRef<'_, SweepResult>>,
) -> PyResult<SweepResult> {
    let mut runs: Vec<RunResult> = Vec::with_capacity(sweep.get().inner.runs());
    for part in &parts {
        runs.extend(part.runs.iter().cloned());
    }
    let expected = sweep.get().inner.runs();
    if runs.len() != expected || runs.iter().enumerate().any(|(i, r)| r.index != i) {
        return Err(PyValueError::new_err(format!(
            "the batches do not hold runs 0..{expected} once each, in order (got {} runs)",
            runs.len()
        )));
    }
    Ok(SweepResult {
        sweep: sweep.clone().unbind(),
        runs,
    })
}

/// The rows of a sweep (all its runs, or a batch of them): the columns of
/// the CLI's runs.csv as numpy arrays, its sweep.json as `summary`.
#[pyclass(module = "quadsim", frozen)]
pub struct SweepResult {
    sweep: Py<Sweep>,
    runs: Vec<RunResult>,
}

impl SweepResult {
    fn inner(&self) -> &qs::Sweep {
        &self.sweep.get().inner
    }

    fn floats<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&RunResult) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.runs.iter().map(f))
    }
}

#[pymethods]
impl SweepResult {
    /// Number of runs.
    fn __len__(&self) -> usize {
        self.runs.len()
    }

    /// The runs.csv header: `index`, `seed`, the parameter keys,
    /// `termination`, `passed`, the metric names.
    #[getter]
    fn columns(&self) -> Vec<String> {
        output::columns(self.inner())
    }

    /// The varied parameters' keys, in column order.
    #[getter]
    fn parameters(&self) -> Vec<String> {
        self.inner()
            .parameters
            .iter()
            .map(|p| p.key.clone())
            .collect()
    }

    /// The metric names, in column order (`result[name]` is the column).
    #[getter]
    fn metrics(&self) -> Vec<&'static str> {
        RunMetrics::COLUMNS.to_vec()
    }

    /// The grid parameters and their values (`{key: [values]}`); random
    /// parameters are not in it.
    #[getter]
    fn grids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in &self.inner().parameters {
            if let Law::Grid(v) = &p.law {
                d.set_item(&p.key, v.clone())?;
            }
        }
        Ok(d)
    }

    /// Run indices, int64.
    #[getter]
    fn index<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_iter(py, self.runs.iter().map(|r| r.index as i64))
    }

    /// Each run's `sim.seed`, uint64.
    #[getter]
    fn seed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_iter(py, self.runs.iter().map(|r| r.seed))
    }

    /// Whether each run passed (did not diverge, was valid, met `[pass]`).
    #[getter]
    fn passed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_iter(py, self.runs.iter().map(|r| r.outcome.passed))
    }

    /// How each run ended: `completed`, `landed`, `diverged` or `invalid`.
    #[getter]
    fn termination(&self) -> Vec<&'static str> {
        self.runs.iter().map(|r| r.outcome.end.name()).collect()
    }

    /// What happened in each run, for people (empty when it passed).
    #[getter]
    fn messages(&self) -> Vec<String> {
        self.runs
            .iter()
            .map(|r| r.outcome.message.clone())
            .collect()
    }

    /// Each run's `KEY=VALUE` overrides on the base scenario: replay run
    /// `i` with `quad run BASE --set ...` or
    /// `quadsim.run(BASE, overrides=result.overrides[i])`.
    #[getter]
    fn overrides(&self) -> Vec<Vec<String>> {
        self.runs.iter().map(|r| r.overrides.clone()).collect()
    }

    /// Runs that passed / runs (0 without runs).
    #[getter]
    fn success_rate(&self) -> f64 {
        SweepSummary::new(self.inner(), &self.runs).success_rate
    }

    /// The sweep these are runs of.
    #[getter]
    fn sweep(&self, py: Python<'_>) -> Py<Sweep> {
        self.sweep.clone_ref(py)
    }

    /// The sweep's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner().name
    }

    /// sweep.json as a dict: success rate, percentiles of every metric, the
    /// worst runs with their replay overrides.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &SweepSummary::new(self.inner(), &self.runs))
    }

    /// One column by its runs.csv name: float64 for parameters and metrics
    /// (NaN where undefined), as the properties for `index`, `seed`,
    /// `passed` and `termination`.
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        if let Some(i) = self.inner().parameters.iter().position(|p| p.key == name) {
            return Ok(self.floats(py, |r| r.values[i]).into_any());
        }
        if let Some(j) = RunMetrics::COLUMNS.iter().position(|m| *m == name) {
            return Ok(self
                .floats(py, |r| r.outcome.metrics.values()[j])
                .into_any());
        }
        match name {
            "index" => Ok(self.index(py).into_any()),
            "seed" => Ok(self.seed(py).into_any()),
            "passed" => Ok(self.passed(py).into_any()),
            "termination" => self.termination().into_bound_py_any(py),
            _ => Err(PyKeyError::new_err(format!(
                "no column `{name}`; the columns are {}",
                self.columns().join(", ")
            ))),
        }
    }

    fn __contains__(&self, name: &str) -> bool {
        self.columns().iter().any(|c| c == name)
    }

    /// Writes the rows as the CLI's runs.csv (the same bytes), atomically.
    fn to_csv(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| output::write_runs_csv(&path, self.inner(), &self.runs))
            .map_err(|e| errors::from_output(&e))
    }

    /// Writes sweep.json, as the CLI does.
    fn to_summary(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let summary = SweepSummary::new(self.inner(), &self.runs);
        py.detach(|| output::write_json(&path, &summary))
            .map_err(|e| errors::from_output(&e))
    }

    /// The rows as a pandas DataFrame, columns in runs.csv order (needs
    /// pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|e| {
            PyImportError::new_err(format!(
                "SweepResult.to_pandas() needs pandas (pip install pandas): {e}"
            ))
        })?;
        let data = PyDict::new(py);
        for c in self.columns() {
            data.set_item(&c, self.__getitem__(py, &c)?)?;
        }
        let kwargs = PyDict::new(py);
        kwargs.set_item("columns", self.columns())?;
        pandas.getattr("DataFrame")?.call((data,), Some(&kwargs))
    }

    fn __repr__(&self) -> String {
        let passed = self.runs.iter().filter(|r| r.outcome.passed).count();
        format!(
            "SweepResult(name={:?}, runs={}, passed={passed})",
            self.inner().name,
            self.runs.len()
        )
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py
            .import("quadsim._quadsim")?
            .getattr("_restore_sweep_result")?;
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        let rows: Vec<serde_json::Value> = self
            .runs
            .iter()
            .map(|r| {
                serde_json::json!({
                    "index": r.index, "seed": r.seed, "values": bits(&r.values),
                    "termination": r.outcome.end, "message": r.outcome.message,
                    "passed": r.outcome.passed, "metrics": bits(&r.outcome.metrics.values()),
                    "overrides": r.overrides,
                })
            })
            .collect();
        let args = (
            self.sweep.clone_ref(py),
            serde_json::Value::from(rows).to_string(),
        )
            .into_pyobject(py)?;
        Ok((restore, args))
    }
}

/// Rebuilds a pickled [`SweepResult`] from its sweep and its rows (JSON,
/// every f64 as its bits).
#[pyfunction]
#[pyo3(name = "_restore_sweep_result")]
pub fn restore_sweep_result(sweep: &Bound<'_, Sweep>, rows: &str) -> PyResult<SweepResult> {
    let bad = |what: String| {
        PyValueError::new_err(format!("cannot unpickle a quadsim.SweepResult: {what}"))
    };
    let rows: Vec<serde_json::Value> =
        serde_json::from_str(rows).map_err(|e| bad(e.to_string()))?;
    let floats = |v: &serde_json::Value, k: &str| -> PyResult<Vec<f64>> {
        let bits: Vec<u64> =
            serde_json::from_value(v[k].clone()).map_err(|e| bad(format!("{k}: {e}")))?;
        Ok(bits.into_iter().map(f64::from_bits).collect())
    };
    let runs = rows
        .iter()
        .map(|r| -> PyResult<RunResult> {
            let name = r["termination"].as_str().unwrap_or("");
            Ok(RunResult {
                index: r["index"].as_u64().ok_or_else(|| bad("index".into()))? as usize,
                seed: r["seed"].as_u64().ok_or_else(|| bad("seed".into()))?,
                values: floats(r, "values")?,
                outcome: RunOutcome {
                    end: RunEnd::from_name(name)
                        .ok_or_else(|| bad(format!("termination {name:?}")))?,
                    message: r["message"].as_str().unwrap_or("").to_string(),
                    passed: r["passed"].as_bool().ok_or_else(|| bad("passed".into()))?,
                    metrics: RunMetrics::from_values(&floats(r, "metrics")?).map_err(bad)?,
                },
                overrides: serde_json::from_value(r["overrides"].clone())
                    .map_err(|e| bad(format!("overrides: {e}")))?,
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(SweepResult {
        sweep: sweep.clone().unbind(),
        runs,
    })
}

/// `boundary(sweep, key=None, *, from_=None, to=None, tolerance=None,
/// options=None, seed=None, overrides=None) -> list[dict]`: the failure
/// boundary search of `quad sweep --boundary`, by bisection, once per
/// option; without `key`, the sweep file's `[sweep.boundary]`. Returns
/// boundary.json as a list of dicts. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (sweep, key = None, *, from_ = None, to = None, tolerance = None, options = None, seed = None, overrides = None))]
#[allow(clippy::too_many_arguments)]
pub fn boundary<'py>(
    py: Python<'py>,
    sweep: &Bound<'py, PyAny>,
    key: Option<String>,
    from_: Option<f64>,
    to: Option<f64>,
    tolerance: Option<f64>,
    options: Option<Vec<String>>,
    seed: Option<u64>,
    overrides: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let spec = match (key, from_, to) {
        (Some(key), Some(from), Some(to)) => Some(BoundarySpec {
            key,
            from,
            to,
            tolerance,
            options: options.unwrap_or_default(),
        }),
        (None, None, None) if tolerance.is_none() && options.is_none() => None,
        _ => {
            return Err(PyTypeError::new_err(
                "boundary: give key, from_ and to together (and tolerance, options with them), \
                 or none of them to use the sweep file's [sweep.boundary]",
            ));
        }
    };
    let adjust = Adjustments {
        runs: None,
        seed,
        overrides: convert::args(&convert::overrides(overrides, None)?),
        boundary: spec,
    };
    let inner = match sweep.cast::<Sweep>() {
        Ok(given) => given.get().adjusted(py, adjust)?.inner,
        Err(_) => load(sweep, &adjust)?,
    };
    let b = inner.boundary.clone().ok_or_else(|| {
        errors::scenario(format!(
            "{}: no boundary to search: the sweep has no [sweep.boundary]; give key, from_ and to",
            inner.origin
        ))
    })?;
    let results = py.detach(|| inner.search(&b));
    Ok(json(py, &results)?.cast_into::<PyList>()?)
}

/// `value` as the Python object of its JSON document (what `json.load` of
/// the CLI's file gives, keys in the file's order).
fn json<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}
