//! `quadsim.run`: a scenario flown with its own controller or a Python
//! one, with or without the live view, into a [`RunResult`].

use std::time::Instant;

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;
use quad_control::FlightController;
use quad_scenario::Plan;
use quad_sim::channels as ch;

use crate::convert;
use crate::errors;
use crate::interrupt;
use crate::live;
use crate::pycontroller;
use crate::result::RunResult;
use crate::scenario::{self, Scenario};

/// `run(scenario, overrides=None, *, controller=None, interface=None,
/// abstraction=None, timeout=None, **overrides) -> Result`.
///
/// Runs a scenario (a path, TOML text, a dict or a `Scenario`) with the
/// CLI's `--set` overrides, given as a dict (`{"vehicle.mass": 0.8}`), a list
/// of `"KEY=VALUE"` strings, or keyword arguments (`**{"sim.duration": 5}`,
/// or `sim__duration=5` with `__` for `.`). The GIL is released while the
/// simulation runs. A diverged run is not an error: see
/// `Result.termination`.
///
/// `controller` flies a Python object instead of the scenario's
/// `[controller]` (docs/your-controller.md), through the same loop,
/// guidance, evaluation and writers: quadsim's interface, or RotorPy's
/// (`interface="rotorpy"`, automatic for a class of a `rotorpy` module)
/// in its control `abstraction` (`"cmd_motor_speeds"` by default).
/// `timeout` (s) bounds one update's wall time. A controller that fails
/// raises `ControllerError`; the GIL is held only for its calls.
///
/// `live=True` serves the run to Foxglove while it flies, as `quad run
/// --live` does (docs/live-view.md): on 127.0.0.1:`port` (8765; 0 picks a
/// free one, printed on stderr), paced at `speed` (sim seconds per wall
/// second, 1 by default, or `"max"`); after the run its last state is
/// served for `live_linger` seconds, or until Ctrl-C when `None` (the
/// default), and then the result is returned. Ctrl-C while it flies
/// raises `KeyboardInterrupt`, as without the view. The result is that of
/// a run without the view.
#[pyfunction]
#[pyo3(signature = (scenario, overrides = None, *, controller = None, interface = None, abstraction = None, timeout = None, live = None, port = None, speed = None, live_linger = None, **kwargs))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    overrides: Option<&Bound<'_, PyAny>>,
    controller: Option<&Bound<'_, PyAny>>,
    interface: Option<&Bound<'_, PyAny>>,
    abstraction: Option<&Bound<'_, PyAny>>,
    timeout: Option<&Bound<'_, PyAny>>,
    live: Option<&Bound<'_, PyAny>>,
    port: Option<&Bound<'_, PyAny>>,
    speed: Option<&Bound<'_, PyAny>>,
    live_linger: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<RunResult> {
    let start = Instant::now();
    let live = match live {
        None => None,
        Some(v) => match v.extract::<bool>() {
            Ok(false) => None,
            Ok(true) => Some(live::LiveOptions::from_args(port, speed, live_linger)?),
            Err(_) => {
                return Err(errors::argument(format!(
                    "live = {}: True or False",
                    crate::args::shown(v)
                )));
            }
        },
    };
    if live.is_none() && (port.is_some() || speed.is_some() || live_linger.is_some()) {
        return Err(errors::argument(
            "port, speed and live_linger are options of the live view: pass live=True too",
        ));
    }
    let request = pycontroller::Request::from_args(controller, interface, abstraction, timeout)?;
    let overrides = convert::overrides(overrides, kwargs)?;
    let scenario = scenario::resolve(scenario, &overrides)?;
    let overrides = convert::args(&overrides);
    let plan = scenario.plan()?;
    let request = match (request, &plan.python_controller) {
        (Some(r), _) => Some(r),
        (None, Some(named)) => Some(pycontroller::Request::named(py, named, false)?),
        (None, None) => None,
    };
    if let Some(request) = request {
        return run_python(
            py,
            start,
            &request,
            scenario,
            overrides,
            plan,
            live.as_ref(),
        );
    }
    let view = match &live {
        Some(options) => {
            let layout = quad_sim::Simulation::new(plan.setup.clone())
                .map_err(|e| errors::from_setup(&scenario.origin, &e))?
                .layout();
            Some(live::start_for(py, &plan, &layout, options)?)
        }
        None => None,
    };
    let mut recorder = view.as_ref().map(quad_live::Live::recorder);
    // NOTE: off the GIL and interruptible: Ctrl-C stops the run within a
    // few milliseconds (`interrupt`), raising KeyboardInterrupt.
    let (flight, sim_seconds) = interrupt::interruptible(
        py,
        |stop| {
            let start = Instant::now();
            match recorder.as_mut() {
                Some(watcher) => plan.fly_watched_until(true, watcher, |_| {}, stop),
                None => plan.fly_until(|_| {}, stop),
            }
            .map(|f| (f, start.elapsed().as_secs_f64()))
        },
        |_| Ok(()),
    )?
    .map_err(|e| errors::from_setup(&scenario.origin, &e))?;
    // The recorder's last rows go to the view.
    drop(recorder);
    // `None` only when stopped, and a stop raised above.
    let flight = flight.expect("an uninterrupted run ends");
    if let Some(oom) = flight.log.out_of_memory() {
        return Err(errors::simulation(format!(
            "out of memory: the log kept {} of the run's {} rows, then {} bytes more could not be allocated; \
             raise output.decimation or shorten sim.duration",
            oom.kept,
            oom.kept + oom.dropped,
            oom.chunk_bytes
        )));
    }
    let rust_seconds = start.elapsed().as_secs_f64();
    if let (Some(view), Some(options)) = (view, &live) {
        live::finish(py, view, options.linger)?;
    }
    Ok(RunResult {
        flight,
        plan,
        scenario,
        overrides,
        sim_seconds,
        rust_seconds,
        python_controller: None,
        data: PyOnceLock::new(),
    })
}

/// [`run`] with a Python controller.
///
/// With `live`, the view shows the Python controller's own telemetry
/// channels, as its files do.
fn run_python(
    py: Python<'_>,
    start: Instant,
    request: &pycontroller::Request,
    scenario: Scenario,
    overrides: Vec<String>,
    mut plan: Plan,
    live: Option<&live::LiveOptions>,
) -> PyResult<RunResult> {
    let object = request.object.bind(py);
    let (controller, slot) = request.build(object, &scenario, &plan)?;
    let name = controller_name(object);
    let from = ch::Layout::new(plan.setup.controller.telemetry_channels());
    let to = ch::Layout::new(controller.telemetry_channels());
    plan.output.columns = pycontroller::remap_columns(from, to, &plan.output.columns)?;
    let view = match live {
        Some(options) => Some(live::start_for(py, &plan, &to, options)?),
        None => None,
    };
    let mut recorder = view.as_ref().map(quad_live::Live::recorder);
    let flown = Instant::now();
    let flight = pycontroller::fly(
        py,
        &plan,
        &scenario.origin,
        controller,
        &slot,
        recorder.as_mut(),
    )?;
    let sim_seconds = flown.elapsed().as_secs_f64();
    // The recorder's last rows go to the view.
    drop(recorder);
    if let (Some(view), Some(options)) = (view, live) {
        live::finish(py, view, options.linger)?;
    }
    Ok(RunResult {
        flight,
        plan,
        scenario,
        overrides,
        sim_seconds,
        rust_seconds: start.elapsed().as_secs_f64(),
        python_controller: Some(name),
        data: PyOnceLock::new(),
    })
}

/// `module:Class` of a controller object.
pub(crate) fn controller_name(object: &Bound<'_, PyAny>) -> String {
    let ty = object.get_type();
    let module: String = ty
        .getattr("__module__")
        .and_then(|m| m.extract())
        .unwrap_or_default();
    let qualname: String = ty
        .getattr("__qualname__")
        .and_then(|m| m.extract())
        .unwrap_or_else(|_| "?".into());
    if module.is_empty() || module == "builtins" {
        qualname
    } else {
        format!("{module}:{qualname}")
    }
}
