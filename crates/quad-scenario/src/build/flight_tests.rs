//! A plan flown through quad-sim's `flight` functions: a run ending before
//! the metrics window is evaluated over all its rows either way.

use quad_sim::Evaluator;
use quad_sim::metrics::{self, Metrics, MetricsError};

use super::testing::plan;

fn bits(m: &Metrics) -> String {
    format!("{m:?}")
}

/// A run that diverges before `metrics_from` is evaluated over all its
/// rows, from the kept log (`fly`) or flown again (`evaluate`) alike.
#[test]
fn a_run_ending_before_the_window_gets_the_whole_runs_metrics_either_way() {
    let plan = plan(&["output.metrics_from=5.0", "limits.max_speed=0.1"]);
    let flown = plan.fly(|_| {}).unwrap();
    let evaluated = plan.evaluate().unwrap();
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
        plan.replay(flown.log.clone(), e.termination)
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
    let flown = plan.fly(|_| {}).unwrap();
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

/// A state that overflows in one step (a wind of 1e308, which validation
/// now refuses, set on the plan past it) stops the run as diverged before
/// the non-finite row: no kept row and no metric holds a NaN.
#[test]
fn a_state_that_overflows_past_validation_never_records_a_non_finite_row() {
    let mut plan = plan(&[]);
    plan.setup.world.wind.mean = nalgebra::Vector3::new(1e308, 1e308, 1e308);
    let flown = plan.fly(|_| {}).unwrap();
    assert!(
        flown.evaluation.termination.is_diverged(),
        "{:?}",
        flown.evaluation.termination
    );
    assert!(flown.log.rows().flatten().all(|v| v.is_finite()));
}
