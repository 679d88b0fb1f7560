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
            "metrics from t = {:.3} s to {:.3} s ({} rows)",
            m.t_from, m.t_end, m.samples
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
        let _ = writeln!(s, "max tilt {:.2} deg", m.max_tilt.to_degrees());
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
    let settling = step
        .and_then(|s| s.settling_time)
        .map_or("-".to_string(), |t| format!("{t:.3}"));
    let overshoot = step.map_or("-".to_string(), |s| format!("{:.1}", s.overshoot_percent));
    format!(
        "{name:<6} {unit:<4} {settling:>10} {overshoot:>10} {:>+13.4} {:>11.4} {:>11.4}",
        a.steady_state_error * scale,
        a.rmse * scale,
        a.max_abs_error * scale
    )
}
