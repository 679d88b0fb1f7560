//! `[estimator]` to quad-control's [`EstimatorConfig`], or none.

use quad_control::EstimatorConfig;

use super::check::Context;
use crate::error::ScenarioError;
use crate::schema::{EstimatorKind, EstimatorSpec};

/// Default crossover of the position filter, 1/s.
pub const DEFAULT_POSITION_GAIN: f64 = 2.0;
/// Default time constant of the velocity low-pass, s.
pub const DEFAULT_VELOCITY_TIME_CONSTANT: f64 = 0.005;

/// The estimator of `[estimator]`; `None` for `kind = "none"` (which
/// ignores the gains).
pub(super) fn estimator(
    cx: &Context,
    e: &EstimatorSpec,
) -> Result<Option<EstimatorConfig<f64>>, ScenarioError> {
    match e.kind {
        // NOTE: the gains may stay: `--set estimator.kind="none"` on a
        // scenario that sets them turns the estimator off.
        EstimatorKind::None => Ok(None),
        EstimatorKind::Complementary => Ok(Some(EstimatorConfig {
            position_gain: cx.positive(
                "estimator.position_gain",
                e.position_gain.unwrap_or(DEFAULT_POSITION_GAIN),
            )?,
            velocity_time_constant: cx.non_negative(
                "estimator.velocity_time_constant",
                e.velocity_time_constant
                    .unwrap_or(DEFAULT_VELOCITY_TIME_CONSTANT),
            )?,
        })),
    }
}

#[cfg(test)]
mod tests {
    //! The estimator's keys are refused by name.

    use super::super::testing::{accepted, plan, refused};

    #[test]
    fn kinds_defaults_and_bounds() {
        assert_eq!(plan(&[]).setup.estimator, None);
        let c = plan(&["estimator.kind=\"complementary\""])
            .setup
            .estimator
            .unwrap();
        assert_eq!((c.position_gain, c.velocity_time_constant), (2.0, 0.005));
        accepted(&[
            "estimator.kind=\"complementary\"",
            "estimator.position_gain=5.0",
            "estimator.velocity_time_constant=0.0",
        ]);
        refused(
            &[
                "estimator.kind=\"complementary\"",
                "estimator.position_gain=0.0",
            ],
            "estimator.position_gain",
            "positive",
        );
        refused(
            &[
                "estimator.kind=\"complementary\"",
                "estimator.velocity_time_constant=-1.0",
            ],
            "estimator.velocity_time_constant",
            "≥ 0",
        );
        assert_eq!(
            plan(&["estimator.position_gain=3.0", "estimator.kind=\"none\""])
                .setup
                .estimator,
            None
        );
        refused(&["estimator.kind=\"kalman\""], "estimator.kind", "");
    }
}
