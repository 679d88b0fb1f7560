//! The summary that `quad run` prints on stdout: per-axis metrics, how the
//! run ended, pass or fail with each failed criterion, and where the files
//! went. Human-facing: angles in degrees (the files keep radians).

use std::fmt::Write as _;
use std::path::PathBuf;

use quad_sim::metrics::{AxisMetrics, Metrics};
use quad_sim::{Evaluation, PassCriteria};

/// What a finished run reports.
pub struct Report<'a> {
    /// The line of `quad check`: name, duration, rates, segments.
    pub headline: String,
    /// Metrics of the run.
    pub metrics: &'a Metrics,
    /// How it ended, its failed criteria, its verdict.
    pub evaluation: &'a Evaluation,
    /// The pass criteria of the scenario.
    pub criteria: &'a PassCriteria,
    /// The files written.
    pub files: &'a [PathBuf],
}

impl Report<'_> {
    /// The one-line verdict: `PASS (...)` or `FAIL (...)`.
    pub fn verdict(&self) -> String {
        let set = self.criteria.count();
        let e = self.evaluation;
        if e.termination.is_diverged() {
            format!("FAIL: the run {}", e.termination)
        } else if !e.failures.is_empty() {
            let n = e.failures.len();
            format!(
                "FAIL: {n} of {set} pass criteri{} failed",
                if set == 1 { "on" } else { "a" }
            )
        } else if set == 0 {
            "PASS (the scenario sets no pass criteria)".to_string()
        } else {
            format!(
                "PASS: {set} pass criteri{} met",
                if set == 1 { "on" } else { "a" }
            )
        }
    }

    /// The failed criteria, one per line, indented.
    pub fn failure_lines(&self) -> String {
        self.evaluation
            .failures
            .iter()
            .map(|f| format!("  - {f}\n"))
            .collect()
    }

    /// The whole text.
    pub fn render(&self) -> String {
        let m = self.metrics;
        let mut s = String::new();
        let _ = writeln!(s, "{}", self.headline);
        let _ = writeln!(
            s,
            "metrics from t = {:.3} s to {:.3} s ({} rows, {} airborne)",
            m.t_from, m.t_end, m.samples, m.airborne_samples
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<6} {:<4} {:>10} {:>10} {:>13} {:>11} {:>11}",
            "axis", "unit", "settling/s", "overshoot%", "steady-state", "RMSE", "max |err|"
        );
        for (name, axis) in m.axes.iter() {
            let angle = matches!(name, "roll" | "pitch" | "yaw");
            let _ = writeln!(s, "{}", axis_line(name, axis, angle));
        }
        let _ = writeln!(
            s,
            "(- : does not apply: no reference, no step, not held; docs/metrics.md)"
        );
        let _ = writeln!(
            s,
            "max tilt {} deg",
            or_dash(m.max_tilt, |v| format!("{:.2}", v.to_degrees()))
        );
        let _ = writeln!(s);
        let _ = writeln!(s, "termination: {}", self.evaluation.termination);
        let _ = writeln!(s, "result: {}", self.verdict());
        s.push_str(&self.failure_lines());
        if self.files.is_empty() {
            let _ = writeln!(s, "files: none written");
        } else {
            let _ = writeln!(s, "files:");
            for f in self.files {
                let _ = writeln!(s, "  {}", f.display());
            }
        }
        s
    }
}

fn axis_line(name: &str, a: &AxisMetrics, angle: bool) -> String {
    let (unit, scale) = if angle {
        ("deg", 180.0 / std::f64::consts::PI)
    } else {
        ("m", 1.0)
    };
    let step = a.step.as_ref();
    let settling = or_dash(step.and_then(|s| s.settling_time), |t| format!("{t:.3}"));
    let overshoot = or_dash(step.map(|s| s.overshoot_percent), |o| format!("{o:.1}"));
    let steady = or_dash(a.steady_state_error, |e| format!("{:+.4}", e * scale));
    let rmse = or_dash(a.rmse, |e| format!("{:.4}", e * scale));
    let max = or_dash(a.max_abs_error, |e| format!("{:.4}", e * scale));
    format!("{name:<6} {unit:<4} {settling:>10} {overshoot:>10} {steady:>13} {rmse:>11} {max:>11}")
}

/// `-` for a metric that does not apply (or is not finite), else `f(v)`.
fn or_dash(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    match v {
        Some(v) if v.is_finite() => f(v),
        _ => "-".to_string(),
    }
}
