//! Fixed-step classical Runge-Kutta (RK4) over the whole state, written once
//! over lanes ([`crate::lanes`]).

use nalgebra::{Quaternion, UnitQuaternion};
use quad_lanes::{Lane, Mask};

use crate::dynamics::{Held, LaneDerivative, Model};
use crate::lanes::{LaneEnvironment, LaneState, PlantLane, PlantScalar, Quat, map_quaternion};
use crate::motor;
use crate::{Environment, Params, State};

/// `state + h · rate`, component by component; the quaternion is not
/// renormalised (RK4 stages stay within O(h²) of unit norm).
#[inline(always)]
fn add_scaled<L: Lane>(state: &LaneState<L>, rate: &LaneDerivative<L>, h: L) -> LaneState<L> {
    let w = &state.rotor_speed;
    let dw = &rate.rotor_speed;
    LaneState {
        position: state.position + rate.position * h,
        velocity: state.velocity + rate.velocity * h,
        attitude: state.attitude.add_scaled(&rate.attitude, h),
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
/// square root and a division; a lane with a larger δ takes the exact path
/// (nalgebra's normalisation, lane by lane: a rare path).
#[inline(always)]
fn renormalise<L: PlantLane>(q: Quat<L>) -> Quat<L> {
    let n2 = q.norm_squared();
    let delta = n2 - L::one();
    let near = delta.gt(L::lit(-1e-6)) & delta.lt(L::lit(1e-6));
    let newton = q.scale(L::lit(0.5) * (L::lit(3.0) - n2));
    if near.all() {
        return newton;
    }
    let exact = map_quaternion(&q, !near, exact_normalise::<L::Scalar>);
    Quat::select(near, newton, exact)
}

/// `q / |q|`, as nalgebra's `UnitQuaternion::new_normalize`.
fn exact_normalise<T: PlantScalar>(q: Quaternion<T>) -> Quaternion<T> {
    UnitQuaternion::new_normalize(q).into_inner()
}

/// `k1 + 2 k2 + 2 k3 + k4`.
#[inline(always)]
fn weighted_sum<L: Lane>(
    k1: &LaneDerivative<L>,
    k2: &LaneDerivative<L>,
    k3: &LaneDerivative<L>,
    k4: &LaneDerivative<L>,
) -> LaneDerivative<L> {
    let two = L::lit(2.0);
    let r = |i: usize| {
        k1.rotor_speed[i] + two * (k2.rotor_speed[i] + k3.rotor_speed[i]) + k4.rotor_speed[i]
    };
    let (a1, a2, a3, a4) = (&k1.attitude, &k2.attitude, &k3.attitude, &k4.attitude);
    LaneDerivative {
        position: k1.position + (k2.position + k3.position) * two + k4.position,
        velocity: k1.velocity + (k2.velocity + k3.velocity) * two + k4.velocity,
        attitude: Quat::new(
            a1.w + (a2.w + a3.w) * two + a4.w,
            a1.i + (a2.i + a3.i) * two + a4.i,
            a1.j + (a2.j + a3.j) * two + a4.j,
            a1.k + (a2.k + a3.k) * two + a4.k,
        ),
        body_rate: k1.body_rate + (k2.body_rate + k3.body_rate) * two + k4.body_rate,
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
    let (state, env) = (LaneState::from(state), LaneEnvironment::from(env));
    let next = if model.aero {
        rk4_step_model::<f64, true>(&model, &state, &command, &env, dt)
    } else {
        rk4_step_model::<f64, false>(&model, &state, &command, &env, dt)
    };
    State::from(&next)
}

/// [`rk4_step`] over lanes, with precomputed coefficients and a clamped
/// command, of the model with (`AERO`) or without the rotor aerodynamics
/// ([`Model::derivative_of`]).
#[inline(always)]
pub(crate) fn rk4_step_model<L: PlantLane, const AERO: bool>(
    model: &Model<L>,
    state: &LaneState<L>,
    command: &[L; 4],
    env: &LaneEnvironment<L>,
    dt: L,
) -> LaneState<L> {
    let half = L::lit(0.5) * dt;
    let held: Held<L> = model.hold(command, env);
    let k1 = model.derivative_of::<AERO>(state, &held);
    let k2 = model.derivative_of::<AERO>(&add_scaled(state, &k1, half), &held);
    let k3 = model.derivative_of::<AERO>(&add_scaled(state, &k2, half), &held);
    let k4 = model.derivative_of::<AERO>(&add_scaled(state, &k3, dt), &held);
    let next = add_scaled(state, &weighted_sum(&k1, &k2, &k3, &k4), dt / L::lit(6.0));
    // NOTE: built as one value from its parts, never a local changed in
    // place: a local whose address reaches a call (the renormalisation's
    // rare path) lives in memory and is copied out (136 bytes in f64, a
    // `memcpy` call per step).
    // Four calls, not `array::map` (see motor::clamp_command_lanes).
    let (lo, hi) = (model.rotor_speed_min, model.rotor_speed_max);
    let w = |r: usize| motor::clamp_speed_lanes(lo, hi, next.rotor_speed[r]);
    LaneState {
        attitude: renormalise(next.attitude),
        rotor_speed: [w(0), w(1), w(2), w(3)],
        ..next
    }
}
