//! The one way to fly a plan: build its simulation, run it with an
//! [`Evaluator`] watching the rows (and a [`Log`] keeping them when the
//! caller wants files or arrays), and evaluate it. `quad run`,
//! `quadsim.run` and every sweep run call this.

use std::sync::atomic::AtomicBool;

use crate::evaluation::{Evaluation, Evaluator};
use crate::log::Log;
use crate::metrics::{self, Metrics, MetricsError, Window};
use crate::scenario::Plan;
use crate::simulation::{SetupError, Simulation};
use crate::termination::Termination;

/// A plan flown: its log and its evaluation.
#[derive(Clone, Debug)]
pub struct Flight {
    /// Every logged row.
    pub log: Log,
    /// Metrics, pass criteria, verdict, termination.
    pub evaluation: Evaluation,
    /// A processor-in-the-loop run's report (link, timing), written under
    /// `pil` in summary.json; `None` for every other run.
    pub pil: Option<serde_json::Value>,
}

/// Flies `plan`, keeping its log, calling `progress` with the fraction done
/// about a hundred times.
///
/// # Errors
///
/// [`SetupError`] when the simulation cannot be built (a validated plan's
/// can).
pub fn fly(plan: &Plan, progress: impl FnMut(f64)) -> Result<Flight, SetupError> {
    let never = AtomicBool::new(false);
    Ok(fly_until(plan, progress, &never)?.expect("`never` is never set"))
}

/// [`fly`], but `None` when `stop` was set before the run ended (see
/// [`Simulation::run_until`]): what an interrupted `quadsim.run` does.
///
/// # Errors
///
/// See [`fly`].
pub fn fly_until(
    plan: &Plan,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    fly_simulation(plan, Simulation::new(plan.setup.clone())?, progress, stop)
}

/// [`fly_until`] with `controller` instead of the plan's own: the one way
/// a processor-in-the-loop run ([`crate::pil`]) flies.
///
/// # Errors
///
/// See [`fly`].
pub fn fly_with(
    plan: &Plan,
    controller: crate::controller::DynController,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    let simulation = Simulation::with_controller(plan.setup.clone(), controller)?;
    fly_simulation(plan, simulation, progress, stop)
}

fn fly_simulation(
    plan: &Plan,
    mut simulation: Simulation,
    progress: impl FnMut(f64),
    stop: &AtomicBool,
) -> Result<Option<Flight>, SetupError> {
    let rows = simulation.max_rows();
    let mut recorder = (
        Log::with_capacity(simulation.layout(), rows),
        Evaluator::with_capacity(&plan.evaluation(), rows),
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

/// The flight of `plan` that recorded `log` and ended with `termination`,
/// evaluated again from its rows (an unpickled `quadsim.Result`).
pub fn replay(plan: &Plan, log: Log, termination: Termination) -> Flight {
    let mut evaluator = Evaluator::new(&plan.evaluation());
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
    // A run is a function of its plan (the seed included): a run that
    // ended before the window is flown again, as short, for the metrics of
    // all its rows, rather than have every run pay for them.
    Ok(evaluator.finish(termination, || {
        let mut whole = Window::new(plan.evaluation().whole_run_config());
        if let Ok(mut again) = Simulation::new(plan.setup.clone()) {
            again.run(&mut whole, |_| {});
        }
        whole.finish()
    }))
}

fn whole_log(plan: &Plan, log: &Log) -> Result<Metrics, MetricsError> {
    metrics::compute(log, &plan.evaluation().whole_run_config())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::testing::plan;

    fn bits(m: &Metrics) -> String {
        format!("{m:?}")
    }

    /// A run that diverges before `metrics_from` is evaluated over all its
    /// rows, from the kept log (`fly`) or flown again (`evaluate`) alike.
    #[test]
    fn a_run_ending_before_the_window_gets_the_whole_runs_metrics_either_way() {
        let plan = plan(&["output.metrics_from=5.0", "limits.max_speed=0.1"]);
        let flown = fly(&plan, |_| {}).unwrap();
        let evaluated = evaluate(&plan).unwrap();
        let e = &flown.evaluation;
        assert!(e.termination.is_diverged(), "{:?}", e.termination);
        assert!(flown.log.len() >= 2 && e.end_time < 5.0);
        let whole = metrics::compute(&flown.log, &plan.evaluation().whole_run_config()).unwrap();
        assert_eq!(bits(e.metrics.as_ref().unwrap()), bits(&whole));
        assert_eq!(
            bits(evaluated.metrics.as_ref().unwrap()),
            bits(&whole),
            "flown again, the run gives the same rows"
        );
        assert!(
            e.metrics_note
                .as_deref()
                .unwrap()
                .contains("before output.metrics_from = 5 s")
        );
        assert_eq!(e.metrics_note, evaluated.metrics_note);
        assert_eq!(
            replay(&plan, flown.log.clone(), e.termination)
                .evaluation
                .metrics_note,
            e.metrics_note
        );
    }

    /// Without a window start, a run too short for metrics has none; the
    /// whole run is not asked for.
    #[test]
    fn no_fallback_without_a_window_start() {
        let plan = plan(&["output.metrics_from=0.0"]);
        let flown = fly(&plan, |_| {}).unwrap();
        let mut evaluator = Evaluator::new(&plan.evaluation());
        evaluator.push(flown.log.rows().next().unwrap());
        let e = evaluator.finish(flown.evaluation.termination, || {
            panic!("asked for the whole run")
        });
        assert!(matches!(
            e.metrics,
            Err(MetricsError::WindowTooShort { rows: 1, .. })
        ));
        assert_eq!(e.metrics_note, None);
    }
}
