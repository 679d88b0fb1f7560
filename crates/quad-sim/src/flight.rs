//! The one way to fly a plan: build its simulation, run it with an
//! [`Evaluator`] watching the rows (and a [`Log`] keeping them when the
//! caller wants files or arrays), and evaluate it. `quad run`,
//! `quadsim.run` and every sweep run call this.

use crate::evaluation::{Evaluation, Evaluator};
use crate::log::Log;
use crate::scenario::Plan;
use crate::simulation::{SetupError, Simulation};

/// A plan flown: its log and its evaluation.
#[derive(Clone, Debug)]
pub struct Flight {
    /// Every logged row.
    pub log: Log,
    /// Metrics, pass criteria, verdict, termination.
    pub evaluation: Evaluation,
}

/// Flies `plan`, keeping its log, calling `progress` with the fraction done
/// about a hundred times.
///
/// # Errors
///
/// [`SetupError`] when the simulation cannot be built (a validated plan's
/// can).
pub fn fly(plan: &Plan, progress: impl FnMut(f64)) -> Result<Flight, SetupError> {
    let mut simulation = Simulation::new(plan.setup.clone())?;
    let rows = simulation.max_rows();
    let mut recorder = (
        Log::with_capacity(simulation.layout(), rows),
        Evaluator::with_capacity(&plan.evaluation(), rows),
    );
    let termination = simulation.run(&mut recorder, progress);
    let (log, evaluator) = recorder;
    Ok(Flight {
        log,
        evaluation: evaluator.finish(termination),
    })
}

/// Flies `plan` and evaluates it without keeping the log (what a sweep
/// run needs).
///
/// # Errors
///
/// See [`fly`].
pub fn evaluate(plan: &Plan) -> Result<Evaluation, SetupError> {
    let mut simulation = Simulation::new(plan.setup.clone())?;
    let mut evaluator = Evaluator::with_capacity(&plan.evaluation(), simulation.max_rows());
    let termination = simulation.run(&mut evaluator, |_| {});
    Ok(evaluator.finish(termination))
}
