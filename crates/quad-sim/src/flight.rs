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
    let simulation = Simulation::new(setup.clone())?;
    fly_simulation(evaluation, simulation, progress, stop)
}

/// [`fly_until`] with `controller` instead of the setup's own: the one
/// way a processor-in-the-loop run (quad-pil-host) flies.
///
/// # Errors
///
/// See [`fly`].
pub fn fly_with(
    setup: &Setup,
    evaluation: &EvaluationPlan,
    controller: DynController,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    let simulation = Simulation::with_controller(setup.clone(), controller)?;
    fly_simulation(evaluation, simulation, progress, stop)
}

fn fly_simulation(
    plan: &EvaluationPlan,
    mut simulation: Simulation,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    let rows = simulation.max_rows();
    let mut recorder = (
        Log::with_capacity(simulation.layout(), rows),
        Evaluator::with_capacity(plan, rows),
    );
    let Some(termination) = simulation.run_until(&mut recorder, progress, stop) else {
        return Ok(None);
    };
    let (log, evaluator) = recorder;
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
    let mut evaluator = Evaluator::with_capacity(plan, simulation.max_rows());
    let termination = simulation.run(&mut evaluator, |_| {});
    // A run is a function of its plan (the seed included): a run that
    // ended before the window is flown again, as short, for the metrics of
    // all its rows, rather than have every run pay for them.
    Ok(evaluator.finish(termination, || {
        let mut whole = Window::new(plan.whole_run_config());
        if let Ok(mut again) = Simulation::new(setup.clone()) {
            again.run(&mut whole, |_| {});
        }
        whole.finish()
    }))
}

fn whole_log(plan: &EvaluationPlan, log: &Log) -> Result<Metrics, MetricsError> {
    metrics::compute(log, &plan.whole_run_config())
}
