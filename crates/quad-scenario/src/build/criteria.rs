//! `[pass]` to the [`PassCriteria`] and `[limits]` to the
//! [`DivergenceLimits`].

use super::check::Context;
use crate::error::ScenarioError;
use crate::schema::{LimitsSpec, PassSpec};
use quad_sim::metrics::Scope;
use quad_sim::pass::{Criterion, PassCriteria};
use quad_sim::termination::DivergenceLimits;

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

/// Refuses a bound that no entry of the mission can apply to (an altitude
/// bound on a mission of `idle` entries, a position bound on attitude
/// steps): it would never be checked.
pub(super) fn check_applicable(
    cx: &Context,
    pass: &PassCriteria,
    scope: &Scope,
) -> Result<(), ScenarioError> {
    for criterion in Criterion::BOUNDS {
        if let Some(bound) = pass.bound(criterion)
            && !scope.any_entry(|e| criterion.can_apply(e))
        {
            return Err(cx.invalid(
                criterion.key(),
                bound.to_string(),
                format!(
                    "never applies to this mission: it covers the rows with the vehicle {}, and no [[mission]] entry gives such rows; remove it or add such a segment",
                    criterion.rows()
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    //! Limits and criteria are positive.

    use super::super::testing::{accepted, refused, refused_mission};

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

    /// A position bound on a mission of attitude steps would never be
    /// checked: refused at load time, naming the key; the altitude and
    /// attitude bounds apply there.
    #[test]
    fn a_bound_that_never_applies_is_refused() {
        let step = "type = \"attitude_step\"\nattitude = [0.1, 0.0, 0.0]\nz = 1.0\nduration = 1.0";
        let e = refused_mission(
            &format!("{step}\n[pass]\nmax_position_error = 0.3"),
            "pass.max_position_error",
            "never applies to this mission",
        );
        assert!(e.to_string().contains("position segment"), "{e}");
        for ok in ["max_altitude_error", "max_attitude_error", "max_tilt"] {
            let text = format!("name = \"m\"\n[[mission]]\n{step}\n[pass]\n{ok} = 0.3\n");
            crate::parse(&text, "m.toml", &[])
                .and_then(|s| s.plan("m.toml"))
                .unwrap_or_else(|e| panic!("{ok}: {e}"));
        }
    }

    /// A bound that applied to no row (the vehicle never left the ground)
    /// fails the run, saying so.
    #[test]
    fn a_bound_that_applied_to_no_row_fails() {
        let plan = super::super::testing::plan(&["pass.max_tilt=0.5"]);
        let mut evaluator = quad_sim::evaluation::Evaluator::new(&plan.evaluation());
        let mut row = [0.0; quad_sim::channels::CORE_COUNT];
        for k in 0..10 {
            row[quad_sim::channels::T] = k as f64 * 0.01;
            row[quad_sim::channels::PHASE] = 1.0;
            evaluator.push(&row);
        }
        let e = evaluator.finish(quad_sim::Termination::Completed, || unreachable!());
        let f = e
            .failures
            .iter()
            .find(|f| f.criterion == quad_sim::pass::Criterion::MaxTilt)
            .unwrap();
        assert!(!f.applied && !e.passed);
        assert!(
            f.to_string()
                .starts_with("pass.max_tilt: never applied: no row with the vehicle airborne"),
            "{f}"
        );
    }
}
