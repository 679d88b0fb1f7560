//! One row of a sweep (`runs.csv`): a projection of the run's
//! [`Evaluation`], the same one `quad run` and `quadsim.run` report.

use std::fmt;

use serde::{Deserialize, Serialize};

use quad_sim::evaluation::Evaluation;
use quad_sim::metrics::{AxisMetrics, Inputs, Metrics};
use quad_sim::termination::TerminationKind;

/// How a sweep run ended: a [`TerminationKind`], or `invalid` when the
/// base scenario refused the run's values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunEnd {
    /// The scenario's duration elapsed.
    Completed,
    /// The mission ended landed and the run stopped then.
    Landed,
    /// The run diverged.
    Diverged,
    /// The scenario rejected the sampled values (e.g. a negative mass).
    Invalid,
}

impl RunEnd {
    /// Every value, in declaration order.
    pub const ALL: [RunEnd; 4] = [
        RunEnd::Completed,
        RunEnd::Landed,
        RunEnd::Diverged,
        RunEnd::Invalid,
    ];

    /// The `termination` column of `runs.csv`.
    pub fn name(self) -> &'static str {
        match self {
            RunEnd::Completed => "completed",
            RunEnd::Landed => "landed",
            RunEnd::Diverged => "diverged",
            RunEnd::Invalid => "invalid",
        }
    }

    /// The value named `name`, if any (to read a row back).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name)
    }
}

impl From<TerminationKind> for RunEnd {
    fn from(kind: TerminationKind) -> Self {
        match kind {
            TerminationKind::Completed => RunEnd::Completed,
            TerminationKind::Landed => RunEnd::Landed,
            TerminationKind::Diverged => RunEnd::Diverged,
        }
    }
}

impl fmt::Display for RunEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A metric that may not apply, NaN (an empty field) when it does not.
fn or_nan(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::NAN)
}

/// One input of an inputs metric that may not apply.
fn input(v: Option<Inputs>, f: impl Fn(&Inputs) -> f64) -> f64 {
    v.as_ref().map_or(f64::NAN, f)
}

fn settling(a: &AxisMetrics) -> f64 {
    a.step
        .as_ref()
        .and_then(|s| s.settling_time)
        .unwrap_or(f64::NAN)
}

/// Declares [`RunMetrics`], its column names and its projection from
/// [`Metrics`] from one list.
macro_rules! run_metrics {
    ($($(#[doc = $doc:literal])* $name:ident = |$m:ident| $value:expr;)*) => {
        /// The metric columns of `runs.csv`, a projection of the run's
        /// [`Metrics`] (NaN where a metric does not apply, an empty field in
        /// `runs.csv`: an axis without a reference, a settling time without
        /// a step, an invalid run). Units: m, rad, s, N/s and N·m/s.
        #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
        pub struct RunMetrics {
            $($(#[doc = $doc])* pub $name: f64,)*
        }

        impl RunMetrics {
            /// The column names, in order.
            pub const COLUMNS: &'static [&'static str] = &[$(stringify!($name)),*];

            /// The projection of `metrics`.
            pub fn of(metrics: &Metrics) -> Self {
                Self { $($name: { let $m = metrics; $value },)* }
            }

            /// Every value NaN (a run without metrics).
            pub fn undefined() -> Self {
                Self { $($name: f64::NAN,)* }
            }

            /// The values, in the order of [`RunMetrics::COLUMNS`].
            pub fn values(&self) -> Vec<f64> {
                vec![$(self.$name),*]
            }

            /// The values of [`RunMetrics::values`] back as a row.
            ///
            /// # Errors
            ///
            /// When `values` does not have one value per column.
            pub fn from_values(values: &[f64]) -> Result<Self, String> {
                let mut it = values.iter().copied();
                let row = Self { $($name: it.next().ok_or_else(|| format!("no value for `{}`", stringify!($name)))?,)* };
                match it.next() {
                    None => Ok(row),
                    Some(_) => Err(format!("{} values for {} metric columns", values.len(), Self::COLUMNS.len())),
                }
            }
        }
    };
}

run_metrics! {
    /// RMSE of x, m.
    x_rmse = |m| or_nan(m.axes.x.rmse);
    /// RMSE of y, m.
    y_rmse = |m| or_nan(m.axes.y.rmse);
    /// RMSE of z, m.
    z_rmse = |m| or_nan(m.axes.z.rmse);
    /// Largest |x_ref − x|, m.
    x_max_error = |m| or_nan(m.axes.x.max_abs_error);
    /// Largest |y_ref − y|, m.
    y_max_error = |m| or_nan(m.axes.y.max_abs_error);
    /// Largest |z_ref − z|, m.
    z_max_error = |m| or_nan(m.axes.z.max_abs_error);
    /// Largest distance to the position reference, m (the "worst run"
    /// measure of `sweep.json`).
    position_max_error = |m| m.position_max_error;
    /// Largest tilt, rad.
    max_tilt = |m| or_nan(m.max_tilt);
    /// 2 % settling time of x after its last step, s.
    x_settling_time = |m| settling(&m.axes.x);
    /// 2 % settling time of y, s.
    y_settling_time = |m| settling(&m.axes.y);
    /// 2 % settling time of z, s.
    z_settling_time = |m| settling(&m.axes.z);
    /// Total variation of u1 per second, N/s.
    chattering_u1 = |m| input(m.chattering, |c| c.u1);
    /// Total variation of u2 per second, N·m/s.
    chattering_u2 = |m| input(m.chattering, |c| c.u2);
    /// Total variation of u3 per second, N·m/s.
    chattering_u3 = |m| input(m.chattering, |c| c.u3);
    /// Total variation of u4 per second, N·m/s.
    chattering_u4 = |m| input(m.chattering, |c| c.u4);
    /// Sum of the four.
    chattering_sum = |m| input(m.chattering, |c| c.u1 + c.u2 + c.u3 + c.u4);
    /// Fraction of the rows with the thrust or a rotor saturated.
    saturated_fraction = |m| or_nan(m.saturated_fraction);
    /// RMS of the collective thrust U1 over the window, N (control effort).
    effort_u1 = |m| input(m.control_effort_rms, |e| e.u1);
    /// RMS of the roll torque τφ, N·m.
    effort_u2 = |m| input(m.control_effort_rms, |e| e.u2);
    /// RMS of the pitch torque τθ, N·m.
    effort_u3 = |m| input(m.control_effort_rms, |e| e.u3);
    /// RMS of the yaw torque τψ, N·m.
    effort_u4 = |m| input(m.control_effort_rms, |e| e.u4);
}

/// What a sweep row takes from one flight: how it ended, what happened,
/// the verdict and the metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// How the run ended.
    pub end: RunEnd,
    /// What happened, for people (divergence, failed criteria, rejection).
    pub message: String,
    /// Valid, not diverged, and the pass criteria held.
    pub passed: bool,
    /// The metric columns.
    pub metrics: RunMetrics,
}

impl RunOutcome {
    /// The projection of a flown run's evaluation.
    pub fn of(evaluation: &Evaluation) -> Self {
        Self {
            end: evaluation.termination.kind().into(),
            message: evaluation.message(),
            passed: evaluation.passed,
            metrics: evaluation
                .metrics
                .as_ref()
                .map_or_else(|_| RunMetrics::undefined(), RunMetrics::of),
        }
    }

    /// A run the scenario refused, with the reason.
    pub fn invalid(message: String) -> Self {
        Self {
            end: RunEnd::Invalid,
            message,
            passed: false,
            metrics: RunMetrics::undefined(),
        }
    }
}
