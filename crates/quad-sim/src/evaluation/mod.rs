//! What a finished run is worth: its metrics over the scenario's window,
//! its pass criteria, its verdict and the record of how it ended. The
//! `quad` CLI, the Python module and the sweeps all get these from an
//! [`Evaluator`] that watched the run's rows go by, so they give the same
//! answers; a sweep row is a projection of an [`Evaluation`].

pub mod pil;
mod summary;

pub use summary::{Summary, TerminationRecord};

use crate::metrics::{Metrics, MetricsConfig, MetricsError, Scope, Window};
use crate::pass::{Failure, PassCheck, PassCriteria};
use crate::record::Recorder;
use crate::setup::Setup;
use crate::termination::Termination;

/// What the [`Evaluator`] of a run needs from its plan.
#[derive(Clone, Debug, PartialEq)]
pub struct EvaluationPlan {
    /// Start of the metrics window, s (`output.metrics_from`).
    pub metrics_from: f64,
    /// The pass criteria (`[pass]`).
    pub pass: PassCriteria,
    /// Which rows and axes the metrics and criteria cover (the mission's).
    pub scope: Scope,
}

impl EvaluationPlan {
    /// The metrics settings of the window `[metrics_from, end]`.
    pub fn metrics_config(&self) -> MetricsConfig {
        MetricsConfig {
            t_from: Some(self.metrics_from),
            ..self.whole_run_config()
        }
    }

    /// The metrics settings of every row of the run (the fallback of a run
    /// that ends before the window).
    pub fn whole_run_config(&self) -> MetricsConfig {
        MetricsConfig {
            scope: self.scope.clone(),
            ..MetricsConfig::default()
        }
    }
}

/// Watches a run's rows (a [`Recorder`]) and evaluates the run when it ends:
/// metrics over `[metrics_from, end]`, computed online, and the pass
/// criteria.
///
/// A run that ends before `metrics_from` (with fewer than two rows in the
/// window) gets the metrics of the whole run instead; [`Evaluator::finish`]
/// asks its caller for them then, and only then, so that the rows before
/// the window cost nothing the rest of the time.
#[derive(Clone, Debug)]
pub struct Evaluator {
    metrics_from: f64,
    window: Window,
    pass: PassCheck,
    last_time: Option<f64>,
}

impl Evaluator {
    /// An evaluator before the first row.
    pub fn new(plan: &EvaluationPlan) -> Self {
        Self::with_capacity(plan, 0)
    }

    /// An evaluator with room for `rows` rows: watching up to that many
    /// allocates nothing (what the per-step loop needs).
    pub fn with_capacity(plan: &EvaluationPlan, rows: usize) -> Self {
        Self {
            metrics_from: plan.metrics_from,
            window: Window::with_capacity(plan.metrics_config(), rows),
            pass: PassCheck::new(plan.pass.clone(), plan.scope.clone()),
            last_time: None,
        }
    }

    /// Adds one row (row indices of [`crate::channels`]).
    #[inline]
    pub fn push(&mut self, row: &[f64]) {
        self.last_time = Some(row[crate::channels::T]);
        self.window.push(row);
        self.pass.push(row);
    }

    /// The evaluation of the run, which ended with `termination`.
    ///
    /// `whole` gives the metrics of every row of the run
    /// ([`EvaluationPlan::whole_run_config`], e.g.
    /// [`crate::metrics::compute`] over its log); it is
    /// called only when the window holds fewer than two rows.
    pub fn finish(
        &self,
        termination: Termination,
        whole: impl FnOnce() -> Result<Metrics, MetricsError>,
    ) -> Evaluation {
        let (metrics, metrics_note) = match self.window.finish() {
            Ok(m) => (Ok(m), None),
            // With the window starting at the first row, the whole run is
            // no longer than the window.
            Err(e) if self.metrics_from <= 0.0 => (Err(e), None),
            Err(e) => match whole() {
                Ok(m) => {
                    let note = format!(
                        "the log ends at t = {:.3} s, before output.metrics_from = {} s; metrics cover the whole run",
                        m.t_end, self.metrics_from
                    );
                    (Ok(m), Some(note))
                }
                Err(_) => (Err(e), None),
            },
        };
        let failures = self.pass.finish(&termination);
        let end_time = match termination {
            Termination::Diverged { time, .. } => time,
            Termination::Completed | Termination::Landed => self.last_time.unwrap_or(0.0),
        };
        Evaluation {
            passed: !termination.is_diverged() && failures.is_empty(),
            termination,
            end_time,
            metrics,
            metrics_note,
            failures,
        }
    }
}

impl Recorder for Evaluator {
    #[inline]
    fn record(&mut self, row: &[f64]) {
        self.push(row);
    }
}

/// A finished run, evaluated.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Why the run stopped.
    pub termination: Termination,
    /// When it stopped: the divergence time, or the last row's time, s.
    pub end_time: f64,
    /// Metrics from `output.metrics_from` on (or over the whole run, see
    /// `metrics_note`); the error when the log has fewer than two rows.
    pub metrics: Result<Metrics, MetricsError>,
    /// Set when the metrics window had to fall back to the whole run (the
    /// run ended before `output.metrics_from`).
    pub metrics_note: Option<String>,
    /// The pass criteria that did not hold.
    pub failures: Vec<Failure>,
    /// True when the run did not diverge and met every pass criterion.
    pub passed: bool,
}

impl Evaluation {
    /// How the run ended, as `summary.json` records it.
    pub fn termination_record(&self) -> TerminationRecord {
        TerminationRecord::new(&self.termination, self.end_time)
    }

    /// What happened, for people: the divergence, or the failed criteria
    /// joined by `; ` (empty for a run that passed).
    pub fn message(&self) -> String {
        if self.termination.is_diverged() {
            self.termination.to_string()
        } else {
            self.failures
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; ")
        }
    }

    /// The summary of the run of `setup` (`summary.json`), when it has
    /// metrics.
    pub fn summary(&self, setup: &Setup) -> Option<Summary> {
        let metrics = self.metrics.as_ref().ok()?.clone();
        Some(
            Summary::new(
                setup.name.clone(),
                setup.seed,
                self.termination_record(),
                metrics,
            )
            .with_failures(&self.failures),
        )
    }
}
