//! The one way to fly a run: build its simulation from its [`Setup`], run
//! it with an [`Evaluator`] of its [`EvaluationPlan`] watching the rows (and
//! a [`Log`] keeping them when the caller wants files or arrays), and
//! evaluate it. `quad run`, `quadsim.run` and every sweep run call this
//! (through quad-scenario's `Plan`, which holds both).

use std::sync::atomic::AtomicBool;

use crate::controller::DynController;
use crate::evaluation::pil::PilReport;
use crate::evaluation::{Evaluation, EvaluationPlan, Evaluator};
use crate::log::Log;
use crate::metrics::{self, Metrics, MetricsError, Window};
use crate::record::Recorder;
use crate::setup::Setup;
use crate::simulation::{SetupError, Simulation};
use crate::termination::Termination;

/// A run flown: its log and its evaluation.
#[derive(Clone, Debug)]
pub struct Flight {
    /// Every logged row.
    pub log: Log,
    /// Metrics, pass criteria, verdict, termination.
    pub evaluation: Evaluation,
    /// A processor-in-the-loop run's report (link, timing), written under
    /// `pil` in summary.json; `None` for every other run.
    pub pil: Option<PilReport>,
}

/// Flies `setup`, keeping its log and evaluating it by `evaluation`,
/// calling `progress` with the fraction done about a hundred times.
///
/// # Errors
///
/// [`SetupError`] when the simulation cannot be built (a validated
/// scenario's can).
pub fn fly(
    setup: &Setup,
    evaluation: &EvaluationPlan,
    progress: impl FnMut(f64),
) -> Result<Flight, SetupError> {
    let never = AtomicBool::new(false);
    Ok(fly_until(setup, evaluation, progress, &never)?.expect("`never` is never set"))
}

/// [`fly`], but `None` when `stop` was set before the run ended (see
/// [`Simulation::run_until`]): what an interrupted `quadsim.run` does.
///
/// # Errors
///
/// See [`fly`].
pub fn fly_until(
    setup: &Setup,
    evaluation: &EvaluationPlan,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    fly_keeping(setup, evaluation, true, progress, stop)
}

/// [`fly_until`], keeping the log only when `keep_log` (a run that writes
/// no CSV or MCAP needs none: its flight's log is empty, and its memory
/// does not grow with its length).
///
/// # Errors
///
/// See [`fly`].
pub fn fly_keeping(
    setup: &Setup,
    evaluation: &EvaluationPlan,
    keep_log: bool,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    let simulation = Simulation::new(setup.clone())?;
    if keep_log {
        return fly_simulation(evaluation, simulation, &mut (), progress, stop);
    }
    let layout = simulation.layout();
    let mut simulation = simulation;
    let mut evaluator = Evaluator::with_capacity(evaluation, evaluator_room(&simulation));
    let Some(termination) = simulation.run_until(&mut evaluator, progress, stop) else {
        return Ok(None);
    };
    Ok(Some(Flight {
        log: Log::new(layout),
        evaluation: evaluator.finish(termination, || whole_run_again(setup, evaluation)),
        pil: None,
    }))
}

/// [`fly_keeping`] with `watcher` shown every row too, after the log and
/// the evaluator (the live view: quad-live's recorder). The run is the
/// same, row for row, with or without a watcher; a run without one never
/// comes here, so its loop is [`fly_keeping`]'s.
///
/// # Errors
///
/// See [`fly`].
pub fn fly_watched(
    setup: &Setup,
    evaluation: &EvaluationPlan,
    keep_log: bool,
    watcher: &mut impl Recorder,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    let mut simulation = Simulation::new(setup.clone())?;
    let layout = simulation.layout();
    let evaluator = Evaluator::with_capacity(evaluation, evaluator_room(&simulation));
    if keep_log {
        let mut recorder = ((Log::new(layout), evaluator), watcher);
        let Some(termination) = simulation.run_until(&mut recorder, progress, stop) else {
            return Ok(None);
        };
        let ((log, evaluator), _) = recorder;
        let evaluation = evaluator.finish(termination, || whole_log(evaluation, &log));
        return Ok(Some(Flight {
            log,
            evaluation,
            pil: None,
        }));
    }
    let mut recorder = (evaluator, watcher);
    let Some(termination) = simulation.run_until(&mut recorder, progress, stop) else {
        return Ok(None);
    };
    Ok(Some(Flight {
        log: Log::new(layout),
        evaluation: recorder
            .0
            .finish(termination, || whole_run_again(setup, evaluation)),
        pil: None,
    }))
}

/// The samples an evaluator has room for at first: the run's rows, at most
/// [`EVALUATOR_ROOM`] (it keeps only those the end of the run decides,
/// and grows past that if it must).
fn evaluator_room(simulation: &Simulation) -> usize {
    simulation.max_rows().min(EVALUATOR_ROOM)
}

/// The samples an evaluator of a flight has room for at first (16384,
/// about 2 MB); it grows past them only if it must.
pub const EVALUATOR_ROOM: usize = 16 * 1024;

/// [`fly_until`] with `controller` instead of the setup's own: the one
/// way a processor-in-the-loop run (quad-pil-host) and a Python
/// controller (quad-py) fly, through the same loop and evaluation.
///
/// # Errors
///
/// See [`fly`]; [`SetupError::Fault`] when the controller faulted
/// ([`FlightController::fault`](quad_control::FlightController::fault)):
/// nothing of the run is returned.
pub fn fly_with(
    setup: &Setup,
    evaluation: &EvaluationPlan,
    controller: DynController,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    fly_with_watched(setup, evaluation, controller, &mut (), progress, stop)
}

/// [`fly_with`] with `watcher` shown every row too, after the log and the
/// evaluator (a Python controller's run in the live view). The run is the
/// same, row for row, with or without a watcher.
///
/// # Errors
///
/// See [`fly_with`].
pub fn fly_with_watched(
    setup: &Setup,
    evaluation: &EvaluationPlan,
    controller: DynController,
    watcher: &mut impl Recorder,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    let simulation = Simulation::with_controller(setup.clone(), controller)?;
    fly_simulation(evaluation, simulation, watcher, progress, stop)
}

fn fly_simulation(
    plan: &EvaluationPlan,
    mut simulation: Simulation,
    watcher: &mut impl Recorder,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    // NOTE: nothing the length of the run is reserved up front: the log
    // grows a chunk at a time, the evaluator as it needs.
    let mut recorder = (
        (
            Log::new(simulation.layout()),
            Evaluator::with_capacity(plan, evaluator_room(&simulation)),
        ),
        watcher,
    );
    let Some(termination) = simulation.run_until(&mut recorder, progress, stop) else {
        return match simulation.fault() {
            Some(fault) => Err(SetupError::Fault(fault)),
            None => Ok(None),
        };
    };
    let ((log, evaluator), _) = recorder;
    let evaluation = evaluator.finish(termination, || whole_log(plan, &log));
    Ok(Some(Flight {
        log,
        evaluation,
        pil: None,
    }))
}

/// The flight that recorded `log` and ended with `termination`, evaluated
/// again by `plan` from its rows (an unpickled `quadsim.Result`).
pub fn replay(plan: &EvaluationPlan, log: Log, termination: Termination) -> Flight {
    let mut evaluator = Evaluator::new(plan);
    for row in log.rows() {
        evaluator.push(row);
    }
    let evaluation = evaluator.finish(termination, || whole_log(plan, &log));
    Flight {
        log,
        evaluation,
        pil: None,
    }
}

/// Flies `setup` and evaluates it by `plan` without keeping the log (what a
/// sweep run needs).
///
/// # Errors
///
/// See [`fly`].
pub fn evaluate(setup: &Setup, plan: &EvaluationPlan) -> Result<Evaluation, SetupError> {
    let mut simulation = Simulation::new(setup.clone())?;
    let mut evaluator = Evaluator::with_capacity(plan, evaluator_room(&simulation));
    let termination = simulation.run(&mut evaluator, |_| {});
    Ok(evaluator.finish(termination, || whole_run_again(setup, plan)))
}

/// The metrics of all the rows of `setup`'s run, flown again: a run is a
/// function of its plan (the seed included), so a run without a log that
/// ended before the window is flown again, as short, for them, rather than
/// have every run pay for them.
fn whole_run_again(setup: &Setup, plan: &EvaluationPlan) -> Result<Metrics, MetricsError> {
    let mut whole = Window::new(plan.whole_run_config());
    if let Ok(mut again) = Simulation::new(setup.clone()) {
        again.run(&mut whole, |_| {});
    }
    whole.finish()
}

fn whole_log(plan: &EvaluationPlan, log: &Log) -> Result<Metrics, MetricsError> {
    metrics::compute(log, &plan.whole_run_config())
}
