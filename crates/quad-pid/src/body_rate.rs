//! The body-rate loop on its own: PX4's rate PIDs and the allocation behind
//! a collective-thrust and body-rate set-point, for hosts that command rates
//! directly (a learned policy's "thrust + body rates" action, an acro pilot).
//! The same [`crate::rate`] loop as the full cascade's inner loop.

use quad_control::allocation::{self, Allocation};
use quad_control::{ModelParams, Real, clip};

use crate::config::{Config, ConfigError, Gains};
use crate::filter::Step;
use crate::rate::{self, RateLoop};

/// Rate set-points and measured rates beyond this magnitude (rad/s) are
/// clipped, as in the cascade.
pub const BODY_RATE_LIMIT: f64 = crate::controller::BODY_RATE_LIMIT;

/// Collective thrust plus body rates to rotor speeds: the roll-, pitch- and
/// yaw-rate PIDs of [`Gains`] (`roll_rate`, `pitch_rate`, `yaw_rate`), the
/// rigid-body torques of [`rate::torques`] and the shared
/// [`allocation::allocate`], with the cascade's anti-windup (no integration
/// into a side the allocation reduced). No heap; never fails.
#[derive(Clone, Debug)]
pub struct BodyRateController<T> {
    model: ModelParams<T>,
    gains: Gains<T>,
    derivative_time_constant: T,
    rate: RateLoop<T>,
}

impl<T: Real> BodyRateController<T> {
    /// The rate loop of a validated cascade configuration (its `model`,
    /// `gains` and `derivative_time_constant`).
    pub fn new(config: &Config<T>) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            model: config.model,
            gains: config.gains,
            derivative_time_constant: config.derivative_time_constant,
            rate: RateLoop::default(),
        })
    }

    /// The controller's model of the vehicle.
    pub fn model(&self) -> &ModelParams<T> {
        &self.model
    }

    /// Clears the integrals and the derivative filters.
    pub fn reset(&mut self) {
        self.rate.reset();
    }

    /// One update of period `dt` (s): `thrust` is the collective thrust
    /// demand (N), `rate_setpoint` and `body_rate` the demanded and measured
    /// body rates `[p, q, r]` (rad/s). Returns the allocation (rotor speeds
    /// within the model's limits, the wrench they give, saturation flags).
    /// Non-finite inputs command the model's hover thrust without torque.
    pub fn update(
        &mut self,
        thrust: T,
        rate_setpoint: [T; 3],
        body_rate: [T; 3],
        dt: T,
    ) -> Allocation<T> {
        let lim = T::lit(BODY_RATE_LIMIT);
        let finite = thrust.is_finite()
            && rate_setpoint.iter().all(|v| v.is_finite())
            && body_rate.iter().all(|v| v.is_finite());
        let u = if finite {
            let step = Step::new(dt, self.derivative_time_constant);
            let sp = rate_setpoint.map(|w| clip(w, lim));
            let measured = body_rate.map(|w| clip(w, lim));
            let g = &self.gains;
            let acc = self.rate.update(
                [&g.roll_rate, &g.pitch_rate, &g.yaw_rate],
                sp,
                measured,
                step,
            );
            let tau = rate::torques(&self.model, measured, acc);
            [thrust, tau[0], tau[1], tau[2]]
        } else {
            [self.model.hover_thrust(), T::zero(), T::zero(), T::zero()]
        };
        let a = allocation::allocate(&self.model, u);
        self.rate.set_saturation(&a, [u[1], u[2], u[3]]);
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller() -> BodyRateController<f64> {
        BodyRateController::new(&Config::tuned()).unwrap()
    }

    #[test]
    fn zero_rate_error_gives_the_thrust_without_torque() {
        let mut c = controller();
        let a = c.update(6.0, [0.0; 3], [0.0; 3], 0.002);
        assert!((a.u[0] - 6.0).abs() < 1e-9, "{:?}", a.u);
        assert!(a.u[1..].iter().all(|t| t.abs() < 1e-12), "{:?}", a.u);
    }

    #[test]
    fn a_rate_error_gives_a_torque_of_its_sign_with_the_p_gain() {
        let mut c = controller();
        let m = ModelParams::<f64>::paper();
        let a = c.update(6.0, [1.0, -0.5, 0.2], [0.0; 3], 0.002);
        // First update: the acceleration is P e (the integral starts at 0).
        let g = Gains::<f64>::tuned();
        let want = [
            m.ixx * g.roll_rate.p,
            -0.5 * m.iyy * g.pitch_rate.p,
            0.2 * m.izz * g.yaw_rate.p,
        ];
        for i in 0..3 {
            assert!((a.u[i + 1] - want[i]).abs() < 1e-9, "{:?} vs {want:?}", a.u);
        }
    }

    #[test]
    fn non_finite_input_commands_hover_within_limits() {
        let mut c = controller();
        let m = ModelParams::<f64>::paper();
        let a = c.update(f64::NAN, [0.0; 3], [f64::INFINITY, 0.0, 0.0], 0.002);
        assert!((a.u[0] - m.hover_thrust()).abs() < 1e-9);
        assert!(a.rotor_speed.iter().all(|w| w.is_finite()));
    }
}
