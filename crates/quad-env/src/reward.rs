//! The reward: an alive bonus minus weighted costs, from the true state.

use super::config::EnvError;

/// Weights of the reward terms (per env step):
///
/// `r = alive − position·|e_p| − velocity·|e_v| − tilt·(1 − cos tilt)
///      − body_rate·|ω| − action_change·|a − a_prev|² − crash·[crashed]`
///
/// with `e_p`, `e_v` the position (m) and velocity (m/s) errors to the
/// reference, `tilt` the angle between the body's z axis and the vertical,
/// `ω` the body rates (rad/s), `a` the clipped action, and `crashed` true on
/// the step that terminates the episode (ground contact, beyond
/// `max_distance`, a diverged state).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardWeights {
    /// Per-step bonus for staying in the air. Default 3: a step stays
    /// worth something out to 3 m from the target, beyond the randomized
    /// starts (up to 1.7 m), so ending an episode never pays.
    pub alive: f64,
    /// Per metre of position error. Default 1.
    pub position: f64,
    /// Per m/s of velocity error. Default 0.1.
    pub velocity: f64,
    /// Times (1 − cos tilt). Default 0.2.
    pub tilt: f64,
    /// Per rad/s of body rate. Default 0.05.
    pub body_rate: f64,
    /// Times the squared change of the action. Default 0.01.
    pub action_change: f64,
    /// Penalty on the terminating step. Default 100.
    pub crash: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        Self {
            alive: 3.0,
            position: 1.0,
            velocity: 0.1,
            tilt: 0.2,
            body_rate: 0.05,
            action_change: 0.01,
            crash: 100.0,
        }
    }
}

/// What the reward is computed from.
pub(crate) struct Terms {
    pub position_error: f64,
    pub velocity_error: f64,
    pub cos_tilt: f64,
    pub body_rate: f64,
    pub action_change_sq: f64,
    pub crashed: bool,
}

impl RewardWeights {
    /// Every weight finite (any sign: a weight may reward what the default
    /// penalises).
    pub fn validate(&self) -> Result<(), EnvError> {
        for (key, v) in [
            ("reward.alive", self.alive),
            ("reward.position", self.position),
            ("reward.velocity", self.velocity),
            ("reward.tilt", self.tilt),
            ("reward.body_rate", self.body_rate),
            ("reward.action_change", self.action_change),
            ("reward.crash", self.crash),
        ] {
            if !v.is_finite() {
                return Err(EnvError::new(key, v, "must be finite"));
            }
        }
        Ok(())
    }

    #[inline]
    pub(crate) fn reward(&self, t: &Terms) -> f64 {
        let crash = if t.crashed { self.crash } else { 0.0 };
        self.alive
            - self.position * t.position_error
            - self.velocity * t.velocity_error
            - self.tilt * (1.0 - t.cos_tilt)
            - self.body_rate * t.body_rate
            - self.action_change * t.action_change_sq
            - crash
    }
}
