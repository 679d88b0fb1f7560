//! What a front end does with a finished run before it reports or writes it:
//! the metrics over the scenario's window, the pass criteria, the verdict and
//! the summary. The `quad` CLI and the Python module give the same answers
//! because they call this.

use crate::channels;
use crate::metrics::{self, Metrics, MetricsConfig, MetricsError};
use crate::output::summary::{Summary, TerminationRecord};
use crate::pass::Failure;
use crate::runner::Outcome;
use crate::scenario::Plan;
use crate::termination::Termination;

/// Bits of the `status` channel that count as saturation in the metrics:
/// `thrust_saturated` (bit 0) and `rotor_saturated` (bit 1), in the order of
/// `quad_smc::Status::bits`.
pub const SATURATED_MASK: u32 = 0b11;

/// A finished run, evaluated.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Metrics from `output.metrics_from` on (or over the whole run, see
    /// `metrics_note`); the error when the log has fewer than two rows.
    pub metrics: Result<Metrics, MetricsError>,
    /// Set when the metrics window had to fall back to the whole run (the log
    /// ends before `output.metrics_from`).
    pub metrics_note: Option<String>,
    /// The pass criteria that did not hold.
    pub failures: Vec<Failure>,
    /// How the run ended, as the summary records it.
    pub termination: TerminationRecord,
    /// True when the run did not diverge and met every pass criterion.
    pub passed: bool,
}

impl Evaluation {
    /// Metrics, pass criteria and termination record of `outcome`, a run of
    /// `plan`.
    pub fn new(plan: &Plan, outcome: &Outcome) -> Self {
        let (metrics, metrics_note) = match compute_metrics(&outcome.log, plan.output.metrics_from)
        {
            Ok((m, note)) => (Ok(m), note),
            Err(e) => (Err(e), None),
        };
        let failures = plan.pass.evaluate(&outcome.log, &outcome.termination);
        let passed = !outcome.termination.is_diverged() && failures.is_empty();
        Self {
            metrics,
            metrics_note,
            failures,
            termination: termination_record(outcome),
            passed,
        }
    }

    /// The summary of the run (`summary.json`), when it has metrics.
    pub fn summary(&self, plan: &Plan) -> Option<Summary> {
        let metrics = self.metrics.as_ref().ok()?.clone();
        Some(
            Summary::new(
                plan.setup.name.clone(),
                plan.setup.seed,
                self.termination.clone(),
                metrics,
            )
            .with_failures(&self.failures),
        )
    }
}

/// Metrics from `from` s on, saturation counted with [`SATURATED_MASK`];
/// when that window holds fewer than two rows (a run that diverged early),
/// over the whole log, with a note saying so.
///
/// # Errors
///
/// [`MetricsError`] when even the whole log has fewer than two rows.
pub fn compute_metrics(
    log: &crate::Log,
    from: f64,
) -> Result<(Metrics, Option<String>), MetricsError> {
    let config = MetricsConfig {
        t_from: Some(from),
        saturated_mask: SATURATED_MASK,
        ..MetricsConfig::default()
    };
    match metrics::compute(log, &config) {
        Ok(m) => Ok((m, None)),
        Err(e) if from > 0.0 => {
            let whole = MetricsConfig {
                t_from: None,
                ..config
            };
            let m = metrics::compute(log, &whole).map_err(|_| e)?;
            let note = format!(
                "the log ends at t = {:.3} s, before output.metrics_from = {from} s; metrics cover the whole run",
                m.t_end
            );
            Ok((m, Some(note)))
        }
        Err(e) => Err(e),
    }
}

/// The termination as `summary.json` records it, with the time the run
/// ended (the divergence time, or the last row's time).
pub fn termination_record(outcome: &Outcome) -> TerminationRecord {
    let time = match outcome.termination {
        Termination::Diverged { time, .. } => time,
        Termination::Completed | Termination::Landed => {
            outcome.log.rows().last().map_or(0.0, |r| r[channels::T])
        }
    };
    TerminationRecord::new(&outcome.termination, time)
}
