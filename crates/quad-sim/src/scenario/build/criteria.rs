//! `[pass]` to the [`PassCriteria`] and `[limits]` to the
//! [`DivergenceLimits`].

use super::check::Context;
use crate::pass::PassCriteria;
use crate::scenario::error::ScenarioError;
use crate::scenario::schema::{LimitsSpec, PassSpec};
use crate::termination::DivergenceLimits;

/// When a run is stopped as diverged: positive limits, defaults for the
/// others.
pub(super) fn limits(cx: &Context, l: &LimitsSpec) -> Result<DivergenceLimits, ScenarioError> {
    let mut limits = DivergenceLimits::default();
    if let Some(v) = l.max_tilt {
        limits.max_tilt = cx.positive("limits.max_tilt", v)?;
    }
    if let Some(v) = l.max_position_error {
        limits.max_position_error = cx.positive("limits.max_position_error", v)?;
    }
    if let Some(v) = l.max_speed {
        limits.max_speed = cx.positive("limits.max_speed", v)?;
    }
    if let Some(v) = l.max_body_rate {
        limits.max_body_rate = cx.positive("limits.max_body_rate", v)?;
    }
    Ok(limits)
}

/// What a run must meet to pass: positive bounds, a start time ≥ 0.
pub(super) fn pass(cx: &Context, p: &PassSpec) -> Result<PassCriteria, ScenarioError> {
    Ok(PassCriteria {
        after: cx.non_negative("pass.after", p.after)?,
        max_position_error: cx.positive_opt("pass.max_position_error", p.max_position_error)?,
        max_altitude_error: cx.positive_opt("pass.max_altitude_error", p.max_altitude_error)?,
        max_attitude_error: cx.positive_opt("pass.max_attitude_error", p.max_attitude_error)?,
        max_tilt: cx.positive_opt("pass.max_tilt", p.max_tilt)?,
        landed: p.landed.unwrap_or(false),
    })
}

#[cfg(test)]
mod tests {
    //! Limits and criteria are positive.

    use super::super::testing::{accepted, refused};

    #[test]
    fn limits_and_bounds_are_positive() {
        for key in [
            "limits.max_tilt",
            "limits.max_position_error",
            "limits.max_speed",
            "limits.max_body_rate",
            "pass.max_position_error",
            "pass.max_altitude_error",
            "pass.max_attitude_error",
            "pass.max_tilt",
        ] {
            refused(&[&format!("{key}=0")], key, "positive");
            refused(&[&format!("{key}=nan")], key, "positive");
            accepted(&[&format!("{key}=0.5")]);
        }
        refused(&["pass.after=-1"], "pass.after", "≥ 0");
        accepted(&["pass.after=2.0", "pass.landed=true"]);
    }
}
