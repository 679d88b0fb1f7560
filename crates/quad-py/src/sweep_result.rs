//! `quadsim.SweepResult` and the native halves of `quadsim.sweep` on an
//! executor: the rows of a sweep (or of a batch of its runs) as numpy
//! columns, sweep.json as a dict, batches run and put back together.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::{PyImportError, PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quad_sweep::output::{self, SweepSummary};
use quad_sweep::{self as qs, Law, RunMetrics, RunResult, journal};

use crate::errors;
use crate::sweep::{Sweep, json};

/// `_sweep_batch(sweep, start, stop, threads=1, cancelled=None) ->
/// SweepResult`: runs `start..stop` of `sweep`, the unit of work
/// `quadsim.sweep` submits to an executor (a module-level function,
/// picklable by name). `cancelled()`, if given, is asked every 10 ms;
/// true stops the batch with `SimulationError` (after a Ctrl-C of the
/// process that submitted it, which no worker receives).
#[pyfunction]
#[pyo3(name = "_sweep_batch", signature = (sweep, start, stop, threads = None, cancelled = None, controller = None, timeout = None), text_signature = "(sweep, start, stop, threads=1, cancelled=None, controller=None, timeout=None)")]
#[allow(clippy::too_many_arguments)]
pub fn sweep_batch<'py>(
    sweep: &Bound<'py, Sweep>,
    start: &Bound<'py, PyAny>,
    stop: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
    cancelled: Option<Py<PyAny>>,
    controller: Option<&Bound<'py, PyAny>>,
    timeout: Option<&Bound<'py, PyAny>>,
) -> PyResult<SweepResult> {
    let one = 1u32.into_pyobject(sweep.py())?.into_any();
    let threads = Some(threads.unwrap_or(&one));
    let cancelled = cancelled.filter(|c| !c.is_none(sweep.py()));
    match crate::pycontroller::Request::from_args(controller, None, None, timeout)? {
        Some(request) => Sweep::run_python(
            sweep,
            threads,
            Some(start),
            Some(stop),
            None,
            cancelled,
            &request,
        ),
        None => match sweep.get().inner.python_controller() {
            Some(named) => Sweep::run_python(
                sweep,
                threads,
                Some(start),
                Some(stop),
                None,
                cancelled,
                &crate::pycontroller::Request::named(sweep.py(), &named, true)?,
            ),
            None => Sweep::run_until(sweep, threads, Some(start), Some(stop), None, cancelled),
        },
    }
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
        return Err(crate::errors::argument(format!(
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
    /// The rows `runs` of `sweep`.
    pub(crate) fn new(sweep: Py<Sweep>, runs: Vec<RunResult>) -> Self {
        Self { sweep, runs }
    }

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
        py.detach(|| output::write_runs_csv(&path, self.inner(), self.runs.as_slice()))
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
        let rows: Vec<serde_json::Value> = self.runs.iter().map(journal::encode).collect();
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
    let runs = rows
        .iter()
        .map(|r| journal::decode(r).map_err(bad))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(SweepResult {
        sweep: sweep.clone().unbind(),
        runs,
    })
}
