//! `quadsim.run` and `quadsim.Result`: a scenario flown from Python through
//! quad-sim's `flight::fly` (the CLI's path), its log as numpy arrays, its
//! evaluation, and its files written by quad-sim's one writer.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyImportError, PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use quad_output::Format;
use quad_output::summary::{Summary, TerminationRecord};
use quad_scenario::Plan;
use quad_sim::channels as ch;
use quad_sim::metrics::wrap_angle;
use quad_sim::{Flight, Log, Termination};

use crate::convert;
use crate::errors;
use crate::pycontroller;
use crate::scenario::{self, Scenario};

/// The result of a run: the log of every channel, how the run ended, its
/// metrics and pass criteria. Arrays are float64 numpy arrays, one row per
/// logged step; `data` is read-only and shared, the other arrays are copies.
#[pyclass(name = "Result", module = "quadsim", frozen)]
pub struct RunResult {
    pub(crate) flight: Flight,
    pub(crate) plan: Plan,
    pub(crate) scenario: Scenario,
    pub(crate) overrides: Vec<String>,
    pub(crate) sim_seconds: f64,
    pub(crate) rust_seconds: f64,
    /// The Python controller that flew (`module:Class`), if one did.
    pub(crate) python_controller: Option<String>,
    pub(crate) data: PyOnceLock<Py<PyArray2<f64>>>,
}

/// A `rows x indices.len()` array of the row indices `indices` of `log`,
/// with `f` applied to each row's values.
fn columns<'py>(
    py: Python<'py>,
    log: &Log,
    indices: &[usize],
    f: impl Fn(&[f64], usize) -> f64,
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
    fn log(&self) -> &Log {
        &self.flight.log
    }

    fn record(&self) -> TerminationRecord {
        self.flight.evaluation.termination_record()
    }

    fn summary_record(&self) -> PyResult<Summary> {
        self.flight
            .evaluation
            .summary(&self.plan.setup)
            .ok_or_else(|| {
                errors::simulation(
                    "the run logged fewer than two rows: it has no metrics and no summary",
                )
            })
    }

    /// Writes one of the run's files, as `quad run` does.
    fn write(&self, py: Python<'_>, format: Format, path: PathBuf) -> PyResult<()> {
        py.detach(|| quad_output::write(format, &path, &self.plan, &self.flight))
            .map_err(|e| errors::from_output(&e))
    }

    /// The row indices of the channels called `names`, or a ValueError
    /// naming what the controller logs instead.
    fn indices_of(&self, names: &[&str], what: &str) -> PyResult<Vec<usize>> {
        let layout = self.log().layout();
        names
            .iter()
            .map(|n| {
                layout.index_of(n).ok_or_else(|| {
                    let own: Vec<&str> = layout.controller().iter().map(|c| c.name).collect();
                    errors::argument(format!(
                        "{what}: the `{}` controller logs no `{n}`; its telemetry is {own:?} (Result.telemetry)",
                        self.plan.setup.controller.kind()
                    ))
                })
            })
            .collect()
    }
}

#[pymethods]
impl RunResult {
    /// Number of logged rows.
    fn __len__(&self) -> usize {
        self.log().len()
    }

    /// Every channel, `(rows, len(columns))`, in the CSV's column order;
    /// read-only (copy it to modify).
    #[getter]
    fn data<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let array = self.data.get_or_try_init(py, || -> PyResult<_> {
            let log = self.log();
            let order: Vec<usize> = log.layout().file_order().collect();
            let array = columns(py, log, &order, |r, i| r[i])?;
            let kwargs = PyDict::new(py);
            kwargs.set_item("write", false)?;
            array.call_method("setflags", (), Some(&kwargs))?;
            Ok(array.unbind())
        })?;
        Ok(array.bind(py).clone())
    }

    /// The channel names, in column order (the CSV header): quad-sim's
    /// channels with the controller's telemetry after `wind_z`.
    #[getter]
    fn columns(&self) -> Vec<&'static str> {
        self.log().layout().names()
    }

    /// Time, s, `(rows,)`.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.log().column(ch::T))
    }

    /// The true state `x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r`
    /// (m, m/s, rad, rad/s), `(rows, 12)`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, self.log(), &ch::STATE, |r, i| r[i])
    }

    /// The references `x_ref, y_ref, z_ref, roll_ref, pitch_ref, yaw_ref`
    /// (m, rad), `(rows, 6)`.
    #[getter]
    fn references<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, self.log(), &range(ch::X_REF, ch::YAW_REF), |r, i| r[i])
    }

    /// Tracking errors reference − actual for x, y, z, roll, pitch, yaw (m,
    /// rad), `(rows, 6)`; the angle errors wrapped to (−π, π] as in the
    /// metrics.
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let actual = [ch::X, ch::Y, ch::Z, ch::ROLL, ch::PITCH, ch::YAW];
        columns(py, self.log(), &range(0, 5), |r, k| {
            let e = r[ch::X_REF + k] - r[actual[k]];
            if k >= 3 { wrap_angle(e) } else { e }
        })
    }

    /// Inputs `u1` (N), `u2, u3, u4` (N·m), `(rows, 4)`.
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, self.log(), &range(ch::U1, ch::U4), |r, i| r[i])
    }

    /// Rotor speeds `w1..w4` of the plant, rad/s, `(rows, 4)`.
    #[getter]
    fn rotor_speeds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, self.log(), &range(ch::W1, ch::W4), |r, i| r[i])
    }

    /// Rotor speed commands `w1_cmd..w4_cmd`, rad/s, `(rows, 4)`.
    #[getter]
    fn rotor_commands<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, self.log(), &range(ch::W1_CMD, ch::W4_CMD), |r, i| r[i])
    }

    /// Wind velocity, world frame, m/s, `(rows, 3)`.
    #[getter]
    fn wind<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, self.log(), &range(ch::WIND_X, ch::WIND_Z), |r, i| r[i])
    }

    /// The controller's own telemetry (`telemetry_columns`), `(rows, n)`.
    #[getter]
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.log().layout().controller().len();
        let indices: Vec<usize> = (ch::CORE_COUNT..ch::CORE_COUNT + n).collect();
        columns(py, self.log(), &indices, |r, i| r[i])
    }

    /// The names of the controller's telemetry channels (the sliding-mode
    /// controller's `s_roll` .. `s_y`).
    #[getter]
    fn telemetry_columns(&self) -> Vec<&'static str> {
        self.log()
            .layout()
            .controller()
            .iter()
            .map(|c| c.name)
            .collect()
    }

    /// The sliding-mode controller's sliding variables `s_roll, s_pitch,
    /// s_yaw, s_z, s_x, s_y` (rad/s, m/s), `(rows, 6)`; ValueError for
    /// another controller.
    #[getter]
    fn sliding<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let names: Vec<&str> = quad_smc::TELEMETRY.iter().map(|c| c.name).collect();
        let indices = self.indices_of(&names, "Result.sliding")?;
        columns(py, self.log(), &indices, |r, i| r[i])
    }

    /// What the controller measured: `x, y, z` (m), `roll, pitch, yaw`
    /// (rad), `(rows, 6)`.
    #[getter]
    fn measured<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        columns(py, self.log(), &range(ch::X_MEAS, ch::YAW_MEAS), |r, i| {
            r[i]
        })
    }

    /// One channel by name, `(rows,)`.
    fn __getitem__<'py>(
        &self,
        py: Python<'py>,
        name: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let name = &crate::args::string(name, "name")?;
        let layout = self.log().layout();
        let index = layout.index_of(name).ok_or_else(|| {
            PyKeyError::new_err(format!(
                "no channel `{name}`; the channels are {}",
                layout.names().join(", ")
            ))
        })?;
        Ok(PyArray1::from_iter(py, self.log().column(index)))
    }

    fn __contains__(&self, name: &Bound<'_, PyAny>) -> bool {
        name.extract::<String>()
            .is_ok_and(|n| self.log().layout().index_of(&n).is_some())
    }

    /// The `metrics` object of summary.json (per-axis tracking and step
    /// metrics, tilt, control effort, chattering, saturation), or None when
    /// the run logged fewer than two rows.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.flight.evaluation.metrics {
            Err(_) => Ok(py.None().into_bound(py)),
            Ok(m) => {
                let value =
                    serde_json::to_value(m).map_err(|e| PyValueError::new_err(e.to_string()))?;
                convert::from_json(py, &value)
            }
        }
    }

    /// The whole summary.json as a dict (what `quad run` writes).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value = serde_json::to_value(self.summary_record()?)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        convert::from_json(py, &value)
    }

    /// Set when the metrics cover the whole run because the log ends before
    /// `output.metrics_from`.
    #[getter]
    fn metrics_note(&self) -> Option<&str> {
        self.flight.evaluation.metrics_note.as_deref()
    }

    /// Why the run stopped: `"completed"`, `"landed"` or `"diverged"`.
    #[getter]
    fn termination(&self) -> &'static str {
        self.flight.evaluation.termination.kind().name()
    }

    /// How the run stopped, in words (`diverged at t = 1.234 s: ...`).
    #[getter]
    fn termination_message(&self) -> String {
        self.record().message
    }

    /// Sim time at which the run stopped, s.
    #[getter]
    fn termination_time(&self) -> f64 {
        self.flight.evaluation.end_time
    }

    /// True when the run did not diverge and met every pass criterion (the
    /// CLI's exit code 0).
    #[getter]
    fn passed(&self) -> bool {
        self.flight.evaluation.passed
    }

    /// The pass criteria that did not hold: dicts with `criterion`, `bound`,
    /// `worst`, `time` (s) and `message`.
    #[getter]
    fn failures<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.flight
            .evaluation
            .failures
            .iter()
            .map(|f| {
                let d = PyDict::new(py);
                d.set_item("criterion", f.criterion.key())?;
                d.set_item("bound", f.bound)?;
                // None where the bound applied to no row of the run.
                d.set_item("worst", f.applied.then_some(f.worst))?;
                d.set_item("time", f.applied.then_some(f.time))?;
                d.set_item("applied", f.applied)?;
                d.set_item("message", f.to_string())?;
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
        &self.plan.setup.name
    }

    /// The flight controller that flew: its `controller.kind` (`"smc"`),
    /// or `module:Class` of a Python controller.
    #[getter]
    fn controller(&self) -> String {
        self.python_controller
            .clone()
            .unwrap_or_else(|| self.plan.setup.controller.kind().name().to_owned())
    }

    /// Wall time of the flight itself (building and running the simulation
    /// with its online evaluation, in Rust, without the GIL), s.
    #[getter]
    fn sim_seconds(&self) -> f64 {
        self.sim_seconds
    }

    /// Wall time of everything `run` did in Rust: parsing and validating the
    /// scenario, the flight, its metrics and pass criteria, s.
    #[getter]
    fn rust_seconds(&self) -> f64 {
        self.rust_seconds
    }

    /// Writes run.csv to `path`, as `quad run` does (the same bytes: the
    /// channels of `output.channels`).
    fn to_csv(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        self.write(py, Format::Csv, crate::args::path(path, "path")?)
    }

    /// Writes run.mcap (for Foxglove) to `path`, as `quad run` does (the
    /// same bytes: per-row topics at `output.mcap_rate`).
    fn to_mcap(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        self.write(py, Format::Mcap, crate::args::path(path, "path")?)
    }

    /// Writes summary.json to `path`, as `quad run` does (the same bytes).
    fn to_summary(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        self.write(py, Format::Summary, crate::args::path(path, "path")?)
    }

    /// Writes the run's files into the folder `dir` (made if need be) as one set, as `quad
    /// run --out DIR` does (run.csv, run.mcap, summary.json: the
    /// scenario's `[output]` formats, or `formats`, a list of `"csv"`,
    /// `"mcap"`, `"summary"`): staged, then moved in, so that no file of an
    /// unfinished set appears. Returns the paths written.
    #[pyo3(signature = (dir, formats = None))]
    fn write_files(
        &self,
        py: Python<'_>,
        dir: &Bound<'_, PyAny>,
        formats: Option<Vec<String>>,
    ) -> PyResult<Vec<String>> {
        let dir = crate::args::path(dir, "dir")?;
        let formats = match formats {
            None => self.plan.output.formats,
            Some(names) => names
                .iter()
                .map(|n| {
                    Format::ALL.into_iter().find(|f| f.name() == n).ok_or_else(|| {
                        errors::argument(format!(
                            "formats: {n:?} is not a format; the formats are \"csv\", \"mcap\", \"summary\""
                        ))
                    })
                })
                .collect::<PyResult<_>>()?,
        };
        std::fs::create_dir_all(&dir).map_err(|e| {
            errors::output(format!("cannot create the folder `{}`: {e}", dir.display()))
        })?;
        let written = py
            .detach(|| quad_output::write_all(&dir, formats, &self.plan, &self.flight))
            .map_err(|e| errors::from_output(&e))?;
        Ok(written
            .iter()
            .map(|w| w.path.display().to_string())
            .collect())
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
            self.plan.setup.name,
            self.log().len(),
            self.termination(),
            if self.passed() { "True" } else { "False" }
        )
    }

    /// Pickles as the scenario's TOML text, the overrides, the log's bits
    /// and how the run ended; unpickling replays the log through quad-sim's
    /// evaluator, which gives the same evaluation bit for bit.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py.import("quadsim._quadsim")?.getattr("_restore_result")?;
        let bytes: Vec<u8> = self
            .log()
            .chunks()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let meta = serde_json::json!({
            "scenario": self.scenario.toml_text()?,
            "origin": self.scenario.origin,
            "overrides": self.overrides,
            "termination": self.flight.evaluation.termination,
            "sim_seconds": self.sim_seconds,
            "rust_seconds": self.rust_seconds,
            "python_controller": self.python_controller,
            "channels": self.python_controller.as_ref().map(|_| {
                self.log()
                    .layout()
                    .controller()
                    .iter()
                    .map(|c| [c.name, c.unit, c.doc])
                    .collect::<Vec<_>>()
            }),
        });
        let args = (PyBytes::new(py, &bytes), meta.to_string()).into_pyobject(py)?;
        Ok((restore, args))
    }
}

/// Rebuilds a pickled [`RunResult`] from its flat little-endian f64 log and
/// its JSON metadata.
#[pyfunction]
#[pyo3(name = "_restore_result")]
pub fn restore_result(py: Python<'_>, data: &[u8], meta: &str) -> PyResult<RunResult> {
    let bad =
        |what: &str| PyValueError::new_err(format!("cannot unpickle a quadsim.Result: {what}"));
    let meta: serde_json::Value = serde_json::from_str(meta).map_err(|e| bad(&e.to_string()))?;
    let text = meta["scenario"]
        .as_str()
        .ok_or_else(|| bad("no scenario"))?;
    let origin = meta["origin"].as_str().unwrap_or("<string>");
    let scenario = scenario::restore_scenario(py, text, origin)?;
    let mut plan = scenario.plan()?;
    let python_controller = meta["python_controller"].as_str().map(str::to_owned);
    let scenario_layout = ch::Layout::new(plan.setup.controller.telemetry_channels());
    let layout = match meta["channels"].as_array() {
        Some(channels) => {
            let channels = channels
                .iter()
                .map(|c| {
                    let s = |i: usize| c[i].as_str().unwrap_or_default().to_owned();
                    (s(0), s(1), s(2))
                })
                .collect();
            let layout = ch::Layout::new(pycontroller::intern(channels));
            plan.output.columns =
                pycontroller::remap_columns(scenario_layout, layout, &plan.output.columns)?;
            layout
        }
        None => scenario_layout,
    };
    let width = 8 * layout.width();
    if data.len() % width != 0 {
        return Err(bad("the log's size is not a whole number of rows"));
    }
    let mut log = Log::new(layout);
    let mut row = vec![0.0; layout.width()];
    for chunk in data.chunks_exact(width) {
        for (v, b) in row.iter_mut().zip(chunk.chunks_exact(8)) {
            *v = f64::from_le_bytes(b.try_into().expect("chunks of 8 bytes"));
        }
        log.push(&row);
    }
    let termination: Termination = serde_json::from_value(meta["termination"].clone())
        .map_err(|e| bad(&format!("termination: {e}")))?;
    let overrides: Vec<String> = serde_json::from_value(meta["overrides"].clone())
        .map_err(|e| bad(&format!("overrides: {e}")))?;
    Ok(RunResult {
        flight: plan.replay(log, termination),
        plan,
        scenario,
        overrides,
        sim_seconds: meta["sim_seconds"].as_f64().unwrap_or(f64::NAN),
        rust_seconds: meta["rust_seconds"].as_f64().unwrap_or(f64::NAN),
        python_controller,
        data: PyOnceLock::new(),
    })
}
