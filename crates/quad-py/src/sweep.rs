//! `quadsim.Sweep` and the native half of `quadsim.boundary`: quad-sim's
//! Monte Carlo sweeps (`quad sweep`) from Python. The runs, their seeds,
//! the CSV and the summary are quad-sim's; this module converts arguments
//! (the rows are `sweep_result.rs`).
//!
//! A `Sweep` pickles as its texts (the sweep file's and the base
//! scenario's), never as paths, so a batch of runs (`_sweep_batch`) can be
//! flown by a process or machine that has neither file.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString, PyTuple};
use quad_sweep::schema::BoundarySpec;
use quad_sweep::{self as qs, Adjustments, SweepError};

use crate::sweep_result::SweepResult;
use crate::{convert, errors, interrupt};

/// A sweep error as the CLI words it: bad files and keys are
/// `ScenarioError`s, a refused base scenario a `SimulationError`.
pub(crate) fn from_sweep(e: SweepError) -> PyErr {
    match &e {
        SweepError::Setup { .. } | SweepError::Threads { .. } => errors::simulation(e.to_string()),
        SweepError::Output(o) => errors::from_output(o),
        SweepError::Range { .. } => errors::argument(e.to_string()),
        _ => errors::scenario(e.to_string()),
    }
}

/// `threads`: `None` (every core) or 1 to `quad_sweep::MAX_THREADS`.
pub(crate) fn threads_arg(threads: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let max = quad_sweep::MAX_THREADS;
    let Some(n) = crate::args::optional_count(threads, "threads", 0, usize::MAX)? else {
        return Ok(None);
    };
    if !(1..=max).contains(&n) {
        return Err(errors::argument(format!(
            "threads must be 1 to {max}, got {n} (None: every core)"
        )));
    }
    Ok(Some(n))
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
    pub(crate) inner: qs::Sweep,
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
        return Err(crate::errors::argument(format!(
            "sweep: expected the path of a sweep file, its TOML text or a quadsim.Sweep, got {ty}"
        )));
    }
    .map_err(from_sweep)
}

/// Runs per parallel batch of [`Sweep::run`].
const BATCH: usize = 4096;

#[pymethods]
impl Sweep {
    #[new]
    #[pyo3(signature = (sweep, *, runs = None, seed = None, overrides = None))]
    fn new(
        sweep: &Bound<'_, PyAny>,
        runs: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let adjust = Adjustments {
            runs: crate::args::optional_count(runs, "runs", 1, usize::MAX)?,
            seed: convert::seed(seed, "seed")?,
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
        runs: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let more = Adjustments {
            runs: crate::args::optional_count(runs, "runs", 1, usize::MAX)?,
            seed: convert::seed(seed, "seed")?,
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
    /// threads (None: every core), without the GIL. `progress`, if given, is
    /// called as `progress(done, total)` every 10 ms or so and at the end.
    /// Ctrl-C stops the sweep (runs in flight finish, the others are
    /// skipped) and raises KeyboardInterrupt.
    ///
    /// `controller` (a callable, a class for one, that returns a controller
    /// object; docs/your-controller.md) flies each run with a Python
    /// controller it builds for that run, in quadsim's interface, one run
    /// after another in this thread (`threads` must then be None or 1; an
    /// executor gives parallel runs: `quadsim.sweep(..., executor=)`),
    /// with `timeout` (s) on each update. A controller that fails raises
    /// `ControllerError`.
    #[pyo3(signature = (threads = None, start = None, stop = None, progress = None, *, controller = None, timeout = None), text_signature = "($self, threads=None, start=0, stop=None, progress=None, *, controller=None, timeout=None)")]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run(
        slf: &Bound<'_, Self>,
        threads: Option<&Bound<'_, PyAny>>,
        start: Option<&Bound<'_, PyAny>>,
        stop: Option<&Bound<'_, PyAny>>,
        progress: Option<Py<PyAny>>,
        controller: Option<&Bound<'_, PyAny>>,
        timeout: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<SweepResult> {
        match crate::pycontroller::Request::from_args(controller, None, None, timeout)? {
            Some(request) => Self::run_python(slf, threads, start, stop, progress, None, &request),
            None => match slf.get().inner.python_controller() {
                Some(named) => {
                    let request = crate::pycontroller::Request::named(slf.py(), &named, true)?;
                    Self::run_python(slf, threads, start, stop, progress, None, &request)
                }
                None => Self::run_until(slf, threads, start, stop, progress, None),
            },
        }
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

impl Sweep {
    /// [`Sweep::run`], stopped also when `cancel()` (called with the GIL
    /// every [`interrupt::POLL`]) returns true: how a batch on an
    /// executor's worker, where no signal arrives, learns that the sweep
    /// was interrupted (`quadsim._sweep`; issue 28, item 11). Raises
    /// `SimulationError` then; runs in flight finish.
    pub(crate) fn run_until(
        slf: &Bound<'_, Self>,
        threads: Option<&Bound<'_, PyAny>>,
        start: Option<&Bound<'_, PyAny>>,
        stop: Option<&Bound<'_, PyAny>>,
        progress: Option<Py<PyAny>>,
        cancel: Option<Py<PyAny>>,
    ) -> PyResult<SweepResult> {
        let threads = threads_arg(threads)?;

        let this = slf.get();
        let runs = this.inner.runs();
        let start = crate::args::optional_count(start, "start", 0, usize::MAX)?.unwrap_or(0);
        let stop = crate::args::optional_count(stop, "stop", 0, usize::MAX)?.unwrap_or(runs);
        let total = stop.saturating_sub(start);
        let done = AtomicUsize::new(0);
        let mut reported = None;
        let runs = interrupt::interruptible(
            slf.py(),
            |halt| {
                let count = || {
                    done.fetch_add(1, Ordering::Relaxed);
                };
                // NOTE: in batches, so that a huge run count starts at once
                // and grows its memory run by run (a single parallel collect
                // allocates every result up front and aborts).
                let mut all = Vec::new();
                let finished =
                    this.inner
                        .run_batches(start..stop, BATCH, threads, &count, halt, |b| {
                            all.extend(b);
                            Ok::<_, SweepError>(())
                        })?;
                Ok(finished.then_some(all))
            },
            |py| {
                if let Some(cancelled) = &cancel
                    && cancelled.call0(py)?.is_truthy(py)?
                {
                    // NOTE: an `Exception`, not `KeyboardInterrupt`: a Dask
                    // worker's thread does not survive a `BaseException`.
                    return Err(errors::simulation(format!(
                        "the sweep was interrupted: runs {start}..{stop} of this batch stopped"
                    )));
                }
                let now = done.load(Ordering::Relaxed);
                match &progress {
                    Some(f) if reported != Some(now) => {
                        reported = Some(now);
                        f.call1(py, (now, total)).map(|_| ())
                    }
                    _ => Ok(()),
                }
            },
        )?
        .map_err(from_sweep)?
        .expect("an uninterrupted sweep ends");
        Ok(SweepResult::new(slf.clone().unbind(), runs))
    }
}

impl Sweep {
    /// [`Sweep::run_until`] with a Python controller built by the
    /// request's factory for each run: the runs in index order in this
    /// thread (the GIL released between the controller's calls), signals
    /// and `cancel` checked between runs and within them.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run_python(
        slf: &Bound<'_, Self>,
        threads: Option<&Bound<'_, PyAny>>,
        start: Option<&Bound<'_, PyAny>>,
        stop: Option<&Bound<'_, PyAny>>,
        progress: Option<Py<PyAny>>,
        cancel: Option<Py<PyAny>>,
        request: &crate::pycontroller::Request,
    ) -> PyResult<SweepResult> {
        let py = slf.py();
        if threads_arg(threads)?.is_some_and(|n| n != 1) {
            return Err(errors::argument(
                "threads: a sweep with a Python controller flies its runs one after another \
                 (the controller holds the GIL); run it on an executor for parallel runs",
            ));
        }
        let this = slf.get();
        let runs = this.inner.runs();
        let start = crate::args::optional_count(start, "start", 0, usize::MAX)?.unwrap_or(0);
        let stop = crate::args::optional_count(stop, "stop", 0, usize::MAX)?.unwrap_or(runs);
        if start > stop || stop > runs {
            return Err(from_sweep(SweepError::Range {
                start,
                end: stop,
                runs,
            }));
        }
        let factory = request.object.bind(py);
        if !factory.is_callable() {
            return Err(errors::argument(format!(
                "controller: a sweep builds a controller for each run: give a class or a function \
                 that returns one, not {}",
                crate::args::shown(factory)
            )));
        }
        let mut rows = Vec::with_capacity(stop - start);
        for index in start..stop {
            py.check_signals()?;
            if let Some(cancelled) = &cancel
                && cancelled.call0(py)?.is_truthy(py)?
            {
                return Err(errors::simulation(format!(
                    "the sweep was interrupted: runs {start}..{stop} of this batch stopped"
                )));
            }
            let row = this.inner.run_one_with(index, |plan| -> PyResult<_> {
                let object = factory.call0()?;
                let name = crate::run::controller_name(&object);
                if name.starts_with("rotorpy") {
                    return Err(errors::argument(format!(
                        "controller: {name} speaks RotorPy's interface; in a sweep, whose runs may \
                         change the vehicle, return quadsim.rotorpy.adapt(controller, scenario) \
                         from the factory for the run's vehicle, or quadsim's interface"
                    )));
                }
                let (controller, slot) = request.build_for_sweep(&object, plan)?;
                let flight = crate::pycontroller::fly(
                    py,
                    plan,
                    &this.inner.scenario_origin(),
                    controller,
                    &slot,
                    None,
                )?;
                Ok(flight.evaluation)
            })?;
            rows.push(row);
            if let Some(f) = &progress {
                f.call1(py, (rows.len(), stop - start))?;
            }
        }
        Ok(SweepResult::new(slf.clone().unbind(), rows))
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
    key: Option<&Bound<'py, PyAny>>,
    from_: Option<&Bound<'py, PyAny>>,
    to: Option<&Bound<'py, PyAny>>,
    tolerance: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let key = crate::args::optional_string(key, "key")?;
    let from_ = crate::args::optional_float(from_, "from_")?;
    let to = crate::args::optional_float(to, "to")?;
    let tolerance = crate::args::optional_float(tolerance, "tolerance")?;
    let options = options
        .filter(|o| !o.is_none())
        .map(|o| {
            o.extract::<Vec<String>>().map_err(|_| {
                errors::argument(format!(
                    "options = {}: expected a list of str",
                    crate::args::shown(o)
                ))
            })
        })
        .transpose()?;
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
            return Err(crate::errors::argument(
                "boundary: give key, from_ and to together (and tolerance, options with them), \
                 or none of them to use the sweep file's [sweep.boundary]",
            ));
        }
    };
    let adjust = Adjustments {
        runs: None,
        seed: convert::seed(seed, "seed")?,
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
pub(crate) fn json<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}
