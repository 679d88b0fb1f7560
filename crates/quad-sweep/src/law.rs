//! How a sweep parameter's values are chosen (`[[sweep.parameter]]`): a
//! uniform, normal or log-uniform law sampled per run, or a grid of values.

pub use quad_sim::sampling::Law;

use crate::schema::{DistributionKind, ParameterSpec};
use quad_scenario::{Context, KeyPath, ScenarioError};

/// One varied parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Dotted scenario key, as written.
    pub key: String,
    /// The key, parsed.
    pub path: KeyPath,
    /// Its law.
    pub law: Law,
}

/// A value as a TOML literal that parses back to the same `f64` (for the
/// replay commands and `sweep.json`).
pub fn literal(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        // Debug prints the shortest text that round-trips, with a `.0` or
        // an exponent, always a TOML float.
        format!("{x:?}")
    }
}

fn name_of(d: DistributionKind) -> &'static str {
    match d {
        DistributionKind::Uniform => "uniform",
        DistributionKind::Normal => "normal",
        DistributionKind::LogUniform => "log_uniform",
        DistributionKind::Grid => "grid",
    }
}

/// Most values a grid parameter may list.
pub const MAX_GRID_VALUES: usize = 1_000_000;

/// The law of `[[sweep.parameter]]` `p`, at `at` (`sweep.parameter[i]`):
/// only the keys its distribution uses, each finite and ordered.
pub(crate) fn law(cx: &Context, p: &ParameterSpec, at: &str) -> Result<Law, ScenarioError> {
    let need = |v: Option<f64>, name: &str| -> Result<f64, ScenarioError> {
        match v {
            Some(x) if x.is_finite() => Ok(x),
            Some(x) => Err(cx.invalid(
                format!("{at}.{name}"),
                literal(x),
                "must be a finite number",
            )),
            None => Err(cx.missing(
                format!("{at}.{name}"),
                format!(
                    "is required by distribution = {:?}",
                    name_of(p.distribution)
                ),
            )),
        }
    };
    let refuse = |present: bool, name: &str| -> Result<(), ScenarioError> {
        if present {
            Err(cx.invalid(
                format!("{at}.{name}"),
                "",
                format!(
                    "is not used by distribution = {:?}",
                    name_of(p.distribution)
                ),
            ))
        } else {
            Ok(())
        }
    };
    let ordered = |low: f64, high: f64| -> Result<(), ScenarioError> {
        if low <= high {
            Ok(())
        } else {
            Err(cx.invalid(
                format!("{at}.high"),
                literal(high),
                format!("must be at least low = {}", literal(low)),
            ))
        }
    };
    Ok(match p.distribution {
        DistributionKind::Uniform | DistributionKind::LogUniform => {
            refuse(p.mean.is_some(), "mean")?;
            refuse(p.std.is_some(), "std")?;
            refuse(p.values.is_some(), "values")?;
            refuse(p.count.is_some(), "count")?;
            let (low, high) = (need(p.low, "low")?, need(p.high, "high")?);
            ordered(low, high)?;
            if p.distribution == DistributionKind::Uniform {
                Law::Uniform { low, high }
            } else {
                if low <= 0.0 {
                    return Err(cx.invalid(
                        format!("{at}.low"),
                        literal(low),
                        "must be positive for log_uniform",
                    ));
                }
                Law::LogUniform { low, high }
            }
        }
        DistributionKind::Normal => {
            refuse(p.low.is_some(), "low")?;
            refuse(p.high.is_some(), "high")?;
            refuse(p.values.is_some(), "values")?;
            refuse(p.count.is_some(), "count")?;
            let (mean, std) = (need(p.mean, "mean")?, need(p.std, "std")?);
            if std < 0.0 {
                return Err(cx.invalid(format!("{at}.std"), literal(std), "must not be negative"));
            }
            Law::Normal { mean, std }
        }
        DistributionKind::Grid => {
            refuse(p.mean.is_some(), "mean")?;
            refuse(p.std.is_some(), "std")?;
            match (&p.values, p.count) {
                (Some(values), None) if p.low.is_none() && p.high.is_none() => {
                    if values.is_empty() {
                        return Err(cx.invalid(
                            format!("{at}.values"),
                            "[]",
                            "must list at least one finite value",
                        ));
                    }
                    // The value itself, not `values = []`.
                    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                        return Err(cx.invalid(
                            format!("{at}.values[{i}]"),
                            literal(*v),
                            "must be a finite number (every value of a grid is)",
                        ));
                    }
                    if values.len() > MAX_GRID_VALUES {
                        return Err(cx.invalid(
                            format!("{at}.values"),
                            format!("{} values", values.len()),
                            format!("must list at most {MAX_GRID_VALUES} values"),
                        ));
                    }
                    Law::Grid(values.clone())
                }
                (None, Some(count)) => {
                    let (low, high) = (need(p.low, "low")?, need(p.high, "high")?);
                    ordered(low, high)?;
                    if count == 0 || count > MAX_GRID_VALUES {
                        return Err(cx.invalid(
                            format!("{at}.count"),
                            count,
                            format!("must be from 1 to {MAX_GRID_VALUES}"),
                        ));
                    }
                    Law::Grid(
                        (0..count)
                            .map(|i| {
                                if count == 1 {
                                    low
                                } else {
                                    low + (high - low) * i as f64 / (count - 1) as f64
                                }
                            })
                            .collect(),
                    )
                }
                _ => {
                    return Err(cx.invalid(
                        format!("{at}.values"),
                        "",
                        "a grid needs either `values = [...]` or `low`, `high` and `count`",
                    ));
                }
            }
        }
    })
}
