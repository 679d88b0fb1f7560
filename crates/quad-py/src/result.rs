//! `quadsim.run` and `quadsim.Result`: a scenario run from Python, its log as
//! numpy arrays, its metrics, verdict and output files.

use std::path::PathBuf;
use std::time::Instant;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyImportError, PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use quad_sim::channels::{self as ch, CHANNELS, COUNT};
use quad_sim::evaluation::Evaluation;
use quad_sim::metrics::{Metrics, wrap_angle};
use quad_sim::output::summary::{Summary, TerminationRecord};
use quad_sim::output::{csv, mcap, summary};
use quad_sim::{Log, Row, Simulation};

use crate::convert;
use crate::errors;
use crate::scenario::{self, Scenario};

/// A pass criterion that did not hold.
#[derive(Clone, Debug)]
struct Failure {
    criterion: String,
    bound: f64,
    worst: f64,
    time: f64,
    message: String,
}

/// The result of a run: the log of every channel, how the run ended, its
/// metrics and pass criteria. Arrays are float64 numpy arrays, one row per
/// logged step; `data` is read-only and shared, the other arrays are copies.
#[pyclass(name = "Result", module = "quadsim", frozen)]
pub struct RunResult {
    log: Log,
    scenario: Scenario,
    overrides: Vec<String>,
    termination: TerminationRecord,
    metrics: Option<Metrics>,
    metrics_note: Option<String>,
    failures: Vec<Failure>,
    passed: bool,
    sim_seconds: f64,
    rust_seconds: f64,
    data: PyOnceLock<Py<PyArray2<f64>>>,
}

/// `run(scenario, overrides=None, **overrides) -> Result`.
///
/// Runs a scenario (a path, TOML text, a dict or a `Scenario`) with the
/// CLI's `--set` overrides, given as a dict (`{"vehicle.mass": 0.8}`), a list
/// of `"KEY=VALUE"` strings, or keyword arguments (`**{"sim.duration": 5}`,
/// or `sim__duration=5` with `__` for `.`). The GIL is released while the
/// simulation runs. A diverged run is not an error: see
/// `Result.termination`.
#[pyfunction]
#[pyo3(signature = (scenario, overrides = None, **kwargs))]
pub fn run(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    overrides: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<RunResult> {
    let start = Instant::now();
    let overrides = convert::overrides(overrides, kwargs)?;
    let scenario = scenario::resolve(scenario, &overrides)?;
    let plan = scenario.plan()?;
    let (outcome, evaluation, sim_seconds) = py
        .detach(|| {
            let start = Instant::now();
            let outcome = Simulation::new(plan.setup.clone())?.run();
            let sim_seconds = start.elapsed().as_secs_f64();
            let evaluation = Evaluation::new(&plan, &outcome);
            Ok((outcome, evaluation, sim_seconds))
        })
        .map_err(|e| errors::from_setup(&scenario.origin, &e))?;
    let failures = evaluation
        .failures
        .iter()
        .map(|f| Failure {
            criterion: f.criterion.to_string(),
            bound: f.bound,
            worst: f.worst,
            time: f.time,
            message: f.to_string(),
        })
        .collect();
    let rust_seconds = start.elapsed().as_secs_f64();
    Ok(RunResult {
        log: outcome.log,
        scenario,
        overrides,
        termination: evaluation.termination,
        metrics: evaluation.metrics.ok(),
        metrics_note: evaluation.metrics_note,
        failures,
        passed: evaluation.passed,
        sim_seconds,
        rust_seconds,
        data: PyOnceLock::new(),
    })
}

/// A `rows x indices.len()` array of the columns `indices` of `log`, with
/// `f` applied to each row's values.
fn columns<'py>(
    py: Python<'py>,
    log: &Log,
    indices: &[usize],
    f: impl Fn(&Row, usize) -> f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut flat = Vec::with_capacity(log.len() * indices.len());
    for row in log.rows() {
        flat.extend(indices.iter().map(|&i| f(row, i)));
    }
    PyArray1::from_vec(py, flat).reshape([log.len(), indices.len()])
}

fn range(first: usize, last: usize) -> Vec<usize> {
    (first..=last).collect()
}

impl RunResult {
    fn summary_record(&self) -> PyResult<Summary> {
        let metrics = self.metrics.clone().ok_or_else(|| {
            PyValueError::new_err(
                "the run logged fewer than two rows: it has no metrics and no summary",
            )
        })?;
        let s = &self.scenario.inner;
        Ok(Summary::new(
            s.name.clone(),
            s.sim.seed,
            self.termination.clone(),
            metrics,
        ))
    }

    fn summary_json(&self) -> PyResult<serde_json::Value> {
        serde_json::to_value(self.summary_record()?)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }
}

#[pymethods]
impl RunResult {
    /// Number of logged rows.
    fn __len__(&self) -> usize {
        self.log.len()
    }

    /// Every channel, `(rows, len(columns))`, in the CSV's column order;
    /// read-only (copy it to modify).
    #[getter]
    fn data<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let array = self.data.get_or_try_init(py, || -> PyResult<_> {
            let array =
                PyArray1::from_slice(py, self.log.as_flat()).reshape([self.log.len(), COUNT])?;
            let kwargs = PyDict::new(py);
            kwargs.set_item("write", false)?;
            array.call_method("setflags", (), Some(&kwargs))?;
            Ok(array.unbind())
        })?;
        Ok(array.bind(py).clone())
    }

    /// The channel names, in column order (the CSV header).
    #[getter]
    fn columns(&self) -> Vec<&'static str> {
        CHANNELS.iter().map(|c| c.name).collect()
    }

    /// Time, s, `(rows,)`.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.log.column(ch::T))
    }

    /// The true state `x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r`
    /// (m, m/s, rad, rad/s), `(rows, 12)`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, &self.log, &ch::STATE, |r, i| r[i])
    }

    /// The references `x_ref, y_ref, z_ref, roll_ref, pitch_ref, yaw_ref`
    /// (m, rad), `(rows, 6)`.
    #[getter]
    fn references<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, &self.log, &range(ch::X_REF, ch::YAW_REF), |r, i| r[i])
    }

    /// Tracking errors reference − actual for x, y, z, roll, pitch, yaw (m,
    /// rad), `(rows, 6)`; the angle errors wrapped to (−π, π] as in the
    /// metrics.
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let actual = [ch::X, ch::Y, ch::Z, ch::ROLL, ch::PITCH, ch::YAW];
        columns(py, &self.log, &range(0, 5), |r, k| {
            let e = r[ch::X_REF + k] - r[actual[k]];
            if k >= 3 { wrap_angle(e) } else { e }
        })
    }

    /// Inputs `u1` (N), `u2, u3, u4` (N·m), `(rows, 4)`.
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, &self.log, &range(ch::U1, ch::U4), |r, i| r[i])
    }

    /// Rotor speeds `w1..w4` of the plant, rad/s, `(rows, 4)`.
    #[getter]
    fn rotor_speeds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, &self.log, &range(ch::W1, ch::W4), |r, i| r[i])
    }

    /// Rotor speed commands `w1_cmd..w4_cmd`, rad/s, `(rows, 4)`.
    #[getter]
    fn rotor_commands<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, &self.log, &range(ch::W1_CMD, ch::W4_CMD), |r, i| r[i])
    }

    /// Wind velocity, world frame, m/s, `(rows, 3)`.
    #[getter]
    fn wind<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, &self.log, &range(ch::WIND_X, ch::WIND_Z), |r, i| r[i])
    }

    /// Sliding variables `s_roll, s_pitch, s_yaw, s_z, s_x, s_y` (rad/s,
    /// m/s), `(rows, 6)`.
    #[getter]
    fn sliding<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, &self.log, &range(ch::S_ROLL, ch::S_Y), |r, i| r[i])
    }

    /// What the controller measured: `x, y, z` (m), `roll, pitch, yaw`
    /// (rad), `(rows, 6)`.
    #[getter]
    fn measured<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, &self.log, &range(ch::X_MEAS, ch::YAW_MEAS), |r, i| r[i])
    }

    /// One channel by name, `(rows,)`.
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let index = ch::index_of(name).ok_or_else(|| {
            let names: Vec<&str> = CHANNELS.iter().map(|c| c.name).collect();
            PyKeyError::new_err(format!(
                "no channel `{name}`; the channels are {}",
                names.join(", ")
            ))
        })?;
        Ok(PyArray1::from_iter(py, self.log.column(index)))
    }

    fn __contains__(&self, name: &str) -> bool {
        ch::index_of(name).is_some()
    }

    /// The `metrics` object of summary.json (per-axis tracking and step
    /// metrics, tilt, control effort, chattering, saturation), or None when
    /// the run logged fewer than two rows.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.metrics {
            None => Ok(py.None().into_bound(py)),
            Some(m) => {
                let value =
                    serde_json::to_value(m).map_err(|e| PyValueError::new_err(e.to_string()))?;
                convert::from_json(py, &value)
            }
        }
    }

    /// The whole summary.json as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::from_json(py, &self.summary_json()?)
    }

    /// Set when the metrics cover the whole run because the log ends before
    /// `output.metrics_from`.
    #[getter]
    fn metrics_note(&self) -> Option<&str> {
        self.metrics_note.as_deref()
    }

    /// Why the run stopped: `"completed"`, `"landed"` or `"diverged"`.
    #[getter]
    fn termination(&self) -> &str {
        &self.termination.reason
    }

    /// How the run stopped, in words (`diverged at t = 1.234 s: ...`).
    #[getter]
    fn termination_message(&self) -> &str {
        &self.termination.message
    }

    /// Sim time at which the run stopped, s.
    #[getter]
    fn termination_time(&self) -> f64 {
        self.termination.time
    }

    /// True when the run did not diverge and met every pass criterion (the
    /// CLI's exit code 0).
    #[getter]
    fn passed(&self) -> bool {
        self.passed
    }

    /// The pass criteria that did not hold: dicts with `criterion`, `bound`,
    /// `worst`, `time` (s) and `message`.
    #[getter]
    fn failures<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.failures
            .iter()
            .map(|f| {
                let d = PyDict::new(py);
                d.set_item("criterion", &f.criterion)?;
                d.set_item("bound", f.bound)?;
                d.set_item("worst", f.worst)?;
                d.set_item("time", f.time)?;
                d.set_item("message", &f.message)?;
                Ok(d)
            })
            .collect()
    }

    /// The scenario that ran (overrides applied).
    #[getter]
    fn scenario(&self) -> Scenario {
        self.scenario.clone()
    }

    /// The overrides given to `run`, as `KEY=VALUE` strings.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.inner.name
    }

    /// Wall time of the simulation itself (building and running it, in
    /// Rust, without the GIL), s.
    #[getter]
    fn sim_seconds(&self) -> f64 {
        self.sim_seconds
    }

    /// Wall time of everything `run` did in Rust: parsing and validating the
    /// scenario, the simulation, metrics and pass criteria, s.
    #[getter]
    fn rust_seconds(&self) -> f64 {
        self.rust_seconds
    }

    /// Writes `run.csv`-style CSV (header = channel names) to `path`, as
    /// the CLI does.
    fn to_csv(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| csv::write(&path, &self.log))
            .map_err(|e| errors::from_output(&e))
    }

    /// Writes the MCAP recording (for Foxglove) to `path`, as the CLI does.
    fn to_mcap(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| mcap::write(&path, &self.log))
            .map_err(|e| errors::from_output(&e))
    }

    /// Writes summary.json to `path`, as the CLI does.
    fn to_summary(&self, path: PathBuf) -> PyResult<()> {
        summary::write(&path, &self.summary_record()?).map_err(|e| errors::from_output(&e))
    }

    /// The log as a pandas DataFrame, one column per channel (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|e| {
            PyImportError::new_err(format!(
                "Result.to_pandas() needs pandas (pip install pandas): {e}"
            ))
        })?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("columns", self.columns())?;
        let data = self.data(py)?.call_method0("copy")?;
        pandas.getattr("DataFrame")?.call((data,), Some(&kwargs))
    }

    fn __repr__(&self) -> String {
        format!(
            "Result(name={:?}, rows={}, termination={:?}, passed={})",
            self.scenario.inner.name,
            self.log.len(),
            self.termination.reason,
            if self.passed { "True" } else { "False" }
        )
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py.import("quadsim._quadsim")?.getattr("_restore_result")?;
        let bytes: Vec<u8> = self
            .log
            .as_flat()
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let failures: Vec<serde_json::Value> = self
            .failures
            .iter()
            .map(|f| {
                serde_json::json!({
                    "criterion": f.criterion, "bound": f.bound.to_bits(), "worst": f.worst.to_bits(),
                    "time": f.time.to_bits(), "message": f.message,
                })
            })
            .collect();
        let meta = serde_json::json!({
            "scenario": self.scenario.toml_text()?,
            "origin": self.scenario.origin,
            "overrides": self.overrides,
            "termination": self.termination,
            "metrics": self.metrics,
            "metrics_note": self.metrics_note,
            "failures": failures,
            "passed": self.passed,
            "sim_seconds": self.sim_seconds,
            "rust_seconds": self.rust_seconds,
        });
        let args = (PyBytes::new(py, &bytes), meta.to_string()).into_pyobject(py)?;
        Ok((restore, args))
    }
}

/// Rebuilds a pickled [`RunResult`] from its flat little-endian f64 log and
/// its JSON metadata.
#[pyfunction]
#[pyo3(name = "_restore_result")]
pub fn restore_result(data: &[u8], meta: &str) -> PyResult<RunResult> {
    let bad =
        |what: &str| PyValueError::new_err(format!("cannot unpickle a quadsim.Result: {what}"));
    let meta: serde_json::Value = serde_json::from_str(meta).map_err(|e| bad(&e.to_string()))?;
    if data.len() % (8 * COUNT) != 0 {
        return Err(bad("the log's size is not a whole number of rows"));
    }
    let mut log = Log::with_capacity(data.len() / (8 * COUNT));
    for chunk in data.chunks_exact(8 * COUNT) {
        let mut row: Row = [0.0; COUNT];
        for (v, b) in row.iter_mut().zip(chunk.chunks_exact(8)) {
            *v = f64::from_le_bytes(b.try_into().expect("chunks of 8 bytes"));
        }
        log.push(row);
    }
    let text = meta["scenario"]
        .as_str()
        .ok_or_else(|| bad("no scenario"))?;
    let origin = meta["origin"].as_str().unwrap_or("<string>");
    let scenario = scenario::restore_scenario(text, origin)?;
    fn field<T: serde::de::DeserializeOwned>(meta: &serde_json::Value, k: &str) -> PyResult<T> {
        serde_json::from_value(meta[k].clone()).map_err(|e| {
            PyValueError::new_err(format!("cannot unpickle a quadsim.Result: {k}: {e}"))
        })
    }
    let bits = |v: &serde_json::Value| f64::from_bits(v.as_u64().unwrap_or(0));
    let failures = meta["failures"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|f| Failure {
                    criterion: f["criterion"].as_str().unwrap_or("").to_string(),
                    bound: bits(&f["bound"]),
                    worst: bits(&f["worst"]),
                    time: bits(&f["time"]),
                    message: f["message"].as_str().unwrap_or("").to_string(),
                })
                .collect()
        })
        .unwrap_or_default();
    Ok(RunResult {
        log,
        scenario,
        overrides: field(&meta, "overrides")?,
        termination: field(&meta, "termination")?,
        metrics: field(&meta, "metrics")?,
        metrics_note: field(&meta, "metrics_note")?,
        failures,
        passed: meta["passed"].as_bool().unwrap_or(false),
        sim_seconds: meta["sim_seconds"].as_f64().unwrap_or(f64::NAN),
        rust_seconds: meta["rust_seconds"].as_f64().unwrap_or(f64::NAN),
        data: PyOnceLock::new(),
    })
}
