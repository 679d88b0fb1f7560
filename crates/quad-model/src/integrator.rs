//! Fixed-step classical Runge-Kutta (RK4) over the whole state.

use nalgebra::{Quaternion, UnitQuaternion};

use crate::dynamics::{Model, StateDerivative};
use crate::motor;
use crate::{Environment, Params, State};

/// `state + h · rate`, component by component; the quaternion is not
/// renormalised (RK4 stages stay within O(h²) of unit norm).
#[inline]
fn add_scaled(state: &State, rate: &StateDerivative, h: f64) -> State {
    let q = state.attitude.quaternion();
    let w = &state.rotor_speed;
    let dw = &rate.rotor_speed;
    State {
        position: state.position + rate.position * h,
        velocity: state.velocity + rate.velocity * h,
        attitude: UnitQuaternion::new_unchecked(Quaternion::from(
            q.coords + rate.attitude.coords * h,
        )),
        body_rate: state.body_rate + rate.body_rate * h,
        rotor_speed: [
            w[0] + dw[0] * h,
            w[1] + dw[1] * h,
            w[2] + dw[2] * h,
            w[3] + dw[3] * h,
        ],
    }
}

/// The unit quaternion nearest to `q`. After an RK4 step `|q|² = 1 + δ`
/// with δ of the order of the local error, so one Newton step of `1/√x`,
/// `q (3 − |q|²) / 2`, is exact to rounding (residual `3δ²/8`) and saves a
/// square root and a division; a larger δ takes the exact path.
#[inline]
fn renormalise(q: &Quaternion<f64>) -> UnitQuaternion<f64> {
    let n2 = q.norm_squared();
    let delta = n2 - 1.0;
    if delta > -1e-6 && delta < 1e-6 {
        UnitQuaternion::new_unchecked(q * (0.5 * (3.0 - n2)))
    } else {
        UnitQuaternion::new_normalize(*q)
    }
}

/// `k1 + 2 k2 + 2 k3 + k4`.
#[inline]
fn weighted_sum(
    k1: &StateDerivative,
    k2: &StateDerivative,
    k3: &StateDerivative,
    k4: &StateDerivative,
) -> StateDerivative {
    let r = |i: usize| {
        k1.rotor_speed[i] + 2.0 * (k2.rotor_speed[i] + k3.rotor_speed[i]) + k4.rotor_speed[i]
    };
    StateDerivative {
        position: k1.position + (k2.position + k3.position) * 2.0 + k4.position,
        velocity: k1.velocity + (k2.velocity + k3.velocity) * 2.0 + k4.velocity,
        attitude: Quaternion::from(
            k1.attitude.coords
                + (k2.attitude.coords + k3.attitude.coords) * 2.0
                + k4.attitude.coords,
        ),
        body_rate: k1.body_rate + (k2.body_rate + k3.body_rate) * 2.0 + k4.body_rate,
        rotor_speed: [r(0), r(1), r(2), r(3)],
    }
}

/// One classical RK4 step of length `dt` (s) of [`derivative`](crate::dynamics::derivative), with the
/// rotor command (rad/s, clamped to the limits) and the environment held
/// over the step (zero-order hold). Afterwards the quaternion is
/// renormalised and the rotor speeds are saturated to the limits. No ground
/// contact: that is [`Plant::step`](crate::Plant::step)'s job. For ideal
/// motors (`motor_time_constant = 0`) the rotor speeds of `state` are used
/// as they are; set them to the clamped command first.
pub fn rk4_step(
    params: &Params,
    state: &State,
    rotor_command: &[f64; 4],
    env: &Environment,
    dt: f64,
) -> State {
    let command = motor::clamp_command(params, rotor_command);
    let model = Model::new(params);
    if model.aero {
        rk4_step_model::<true>(&model, params, state, &command, env, dt)
    } else {
        rk4_step_model::<false>(&model, params, state, &command, env, dt)
    }
}

/// [`rk4_step`] with precomputed coefficients and a clamped command, of
/// the model with (`AERO`) or without the rotor aerodynamics
/// ([`Model::derivative_of`]).
#[inline]
pub(crate) fn rk4_step_model<const AERO: bool>(
    model: &Model,
    params: &Params,
    state: &State,
    command: &[f64; 4],
    env: &Environment,
    dt: f64,
) -> State {
    let half = 0.5 * dt;
    let held = model.hold(command, env);
    let k1 = model.derivative_of::<AERO>(state, &held);
    let k2 = model.derivative_of::<AERO>(&add_scaled(state, &k1, half), &held);
    let k3 = model.derivative_of::<AERO>(&add_scaled(state, &k2, half), &held);
    let k4 = model.derivative_of::<AERO>(&add_scaled(state, &k3, dt), &held);
    let mut next = add_scaled(state, &weighted_sum(&k1, &k2, &k3, &k4), dt / 6.0);
    next.attitude = renormalise(next.attitude.quaternion());
    for w in &mut next.rotor_speed {
        *w = motor::clamp_speed(params, *w);
    }
    next
}
