//! Failure-boundary search: bisection on one parameter between a value at
//! which the base scenario passes and one at which it fails, down to a
//! bracket narrower than the tolerance. Every probe flies the base scenario
//! with the sweep's fixed overrides, the option (if any), `KEY=value` and
//! the `sim.seed` of run 0, so the search is deterministic. It assumes that
//! pass/fail changes once between `from` and `to` (monotone); otherwise it
//! finds one change.

use serde::Serialize;

use super::{RunEnd, Sweep, literal, sample};
use quad_scenario::{KeyPath, Override};

/// Upper bound on bisection steps (a tolerance below the f64 resolution
/// stops here).
const MAX_STEPS: usize = 200;

/// The failure-boundary search of a sweep (`[sweep.boundary]` or `quad
/// sweep --boundary`).
#[derive(Clone, Debug, PartialEq)]
pub struct Boundary {
    /// Dotted scenario key.
    pub key: String,
    /// The key, parsed.
    pub path: KeyPath,
    /// Value expected to pass.
    pub from: f64,
    /// Value expected to fail.
    pub to: f64,
    /// Width of the final bracket (> 0).
    pub tolerance: f64,
    /// Alternative overrides, one search each (empty: one search), as
    /// written.
    pub options: Vec<String>,
    /// The options, parsed.
    pub option_sets: Vec<Override>,
}

/// A bad bracket of a boundary search: which field (`from`, `to`,
/// `tolerance`), its value and what is allowed. The sweep file names it as
/// `sweep.boundary.FIELD`, the command line as `--FIELD`.
#[derive(Clone, Debug, PartialEq)]
pub struct BadBracket {
    /// `"from"`, `"to"` or `"tolerance"`.
    pub field: &'static str,
    /// The value given (for `tolerance`, the default when none was).
    pub value: f64,
    /// What was wrong and what is allowed.
    pub message: String,
}

/// Checks a bracket and gives its tolerance (`|to - from| / 1000` when
/// none is given); `from_name` is how a message names `from` (`` `from` ``
/// in a sweep file, `` `--from` `` on the command line).
///
/// # Errors
///
/// The first bad field: `from` or `to` not finite, `to == from`, a range
/// whose width overflows, a tolerance not positive and finite.
pub fn check_bracket(
    from: f64,
    to: f64,
    tolerance: Option<f64>,
    from_name: &str,
) -> Result<f64, BadBracket> {
    let bad = |field, value, message: String| {
        Err(BadBracket {
            field,
            value,
            message,
        })
    };
    if !from.is_finite() {
        return bad("from", from, "must be a finite number".into());
    }
    if !to.is_finite() || from == to {
        return bad(
            "to",
            to,
            format!("must be finite and differ from {from_name}"),
        );
    }
    let width = (to - from).abs();
    if !width.is_finite() {
        return bad(
            "to",
            to,
            format!(
                "is too far from {from_name} ({}): the width of the range overflows",
                literal(from)
            ),
        );
    }
    let tolerance = tolerance.unwrap_or(width / 1000.0);
    if !(tolerance > 0.0 && tolerance.is_finite()) {
        return bad(
            "tolerance",
            tolerance,
            "must be a positive, finite number".into(),
        );
    }
    Ok(tolerance)
}

/// One flight of the search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Probe {
    /// The parameter value.
    pub value: f64,
    /// Whether it passed.
    pub passed: bool,
    /// `completed`, `landed`, `diverged` or `invalid`.
    pub termination: RunEnd,
}

/// How a search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A bracket narrower than the tolerance was found.
    Found,
    /// `from` fails already: no boundary between the two.
    FailsAtFrom,
    /// `to` still passes: no boundary between the two.
    PassesAtTo,
}

/// The result of one search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundaryResult {
    /// The parameter key.
    pub key: String,
    /// The option override of this search, if any.
    pub option: Option<String>,
    /// How it ended.
    pub status: Status,
    /// The passing end of the final bracket.
    pub passing: Option<f64>,
    /// The failing end of the final bracket: the boundary estimate.
    pub failing: Option<f64>,
    /// The tolerance.
    pub tolerance: f64,
    /// Every probe, in order.
    pub probes: Vec<Probe>,
    /// The overrides that replay the failing end (empty when not found).
    pub failing_overrides: Vec<String>,
}

impl Sweep {
    /// The overrides of a boundary probe.
    pub fn probe_overrides(&self, key: &str, option: Option<&str>, value: f64) -> Vec<String> {
        let mut set = self.overrides.clone();
        set.extend(option.map(str::to_string));
        set.push(format!("{key}={}", literal(value)));
        set.push(format!("sim.seed={}", sample::run_seed(self.seed, 0)));
        set
    }

    /// Runs `boundary`'s search once per option (once without options).
    /// The options' searches run in parallel.
    pub fn search(&self, boundary: &Boundary) -> Vec<BoundaryResult> {
        use rayon::prelude::*;
        let options: Vec<Option<(&str, &Override)>> = if boundary.options.is_empty() {
            vec![None]
        } else {
            boundary
                .options
                .iter()
                .zip(&boundary.option_sets)
                .map(|(text, set)| Some((text.as_str(), set)))
                .collect()
        };
        options
            .par_iter()
            .map(|o| self.search_one(boundary, *o))
            .collect()
    }

    /// Flies one probe: the option, `key = value`, the seed of run 0.
    fn probe(&self, b: &Boundary, option: Option<&Override>, value: f64) -> super::RunOutcome {
        let seed = sample::run_seed(self.seed, 0);
        self.fly(|doc| {
            if let Some(set) = option {
                doc.set(set)?;
            }
            doc.set_value(&b.path, toml::Value::Float(value))?;
            doc.set_value(&super::seed_key(), toml::Value::Integer(seed as i64))
        })
    }

    fn search_one(&self, b: &Boundary, option: Option<(&str, &Override)>) -> BoundaryResult {
        let (option, set) = match option {
            Some((text, set)) => (Some(text), Some(set)),
            None => (None, None),
        };
        let mut probes = Vec::new();
        let mut probe = |value: f64| {
            let e = self.probe(b, set, value);
            probes.push(Probe {
                value,
                passed: e.passed,
                termination: e.end,
            });
            e.passed
        };
        let result = |status, passing, failing, probes| BoundaryResult {
            key: b.key.clone(),
            option: option.map(str::to_string),
            status,
            passing,
            failing,
            tolerance: b.tolerance,
            failing_overrides: failing
                .filter(|_| status == Status::Found)
                .map(|v| self.probe_overrides(&b.key, option, v))
                .unwrap_or_default(),
            probes,
        };
        if !probe(b.from) {
            return result(Status::FailsAtFrom, None, Some(b.from), probes);
        }
        if probe(b.to) {
            return result(Status::PassesAtTo, Some(b.to), None, probes);
        }
        let (mut pass, mut fail) = (b.from, b.to);
        for _ in 0..MAX_STEPS {
            if (fail - pass).abs() <= b.tolerance {
                break;
            }
            let mid = 0.5 * (pass + fail);
            if mid == pass || mid == fail {
                break;
            }
            if probe(mid) {
                pass = mid;
            } else {
                fail = mid;
            }
        }
        result(Status::Found, Some(pass), Some(fail), probes)
    }
}
