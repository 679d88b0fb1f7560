//! Motors: rotor-speed command limits and the first-order lag
//! `ω̇ = (ω_cmd − ω) / τ_m`, with `τ_m` the rising time constant where the
//! command is above the rotor speed and the falling one where it is below
//! (equal unless `motor_time_constant_falling` is set).

use quad_lanes::Lane;

use crate::Params;
use crate::dynamics::Model;

/// Clamps a rotor-speed command (rad/s) to `[rotor_speed_min,
/// rotor_speed_max]`. A NaN command counts as `rotor_speed_min` (the motor
/// stops rather than poisoning the state).
#[inline]
pub fn clamp_command(params: &Params, rotor_command: &[f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (o, &c) in out.iter_mut().zip(rotor_command) {
        *o = clamp_speed(params, c);
    }
    out
}

/// Clamps one rotor speed (rad/s) to the limits; NaN becomes the minimum.
#[inline]
pub fn clamp_speed(params: &Params, speed: f64) -> f64 {
    clamp_speed_lanes(params.rotor_speed_min, params.rotor_speed_max, speed)
}

/// [`clamp_speed`] over lanes, with the limits `lo ≤ hi` (rad/s).
#[inline(always)]
pub(crate) fn clamp_speed_lanes<L: Lane>(lo: L, hi: L, speed: L) -> L {
    // NOTE: written as a min then a max that maps NaN to `lo` (each a
    // single instruction, no branch) rather than three tests; the same
    // value for every input, as `lo ≤ hi`.
    let below_hi = L::select(speed.gt(hi), hi, speed);
    L::select(below_hi.ge(lo), below_hi, lo)
}

/// [`clamp_command`] over lanes, with the model's limits.
#[inline(always)]
pub(crate) fn clamp_command_lanes<L: Lane>(model: &Model<L>, rotor_command: &[L; 4]) -> [L; 4] {
    let (lo, hi) = (model.rotor_speed_min, model.rotor_speed_max);
    let c = |r: usize| clamp_speed_lanes(lo, hi, rotor_command[r]);
    // NOTE: four calls, not `rotor_command.map(..)`: `array::map` is not
    // inlined into a SIMD kernel's `#[target_feature]` function, and out of
    // it every vector operation becomes a call (batch::avx2).
    [c(0), c(1), c(2), c(3)]
}

/// Rotor accelerations of the lag, rad/s²: `(clamp(ω_cmd) − ω) / τ_m`
/// (`τ_m` rising or falling by the sign of `ω_cmd − ω`), or zero for ideal
/// motors (`motor_time_constant = 0`).
#[inline]
pub fn lag_rate(params: &Params, rotor_speed: &[f64; 4], rotor_command: &[f64; 4]) -> [f64; 4] {
    let tau = params.motor_time_constant;
    if tau <= 0.0 {
        return [0.0; 4];
    }
    let (up, down) = (1.0 / tau, 1.0 / params.falling_time_constant());
    let mut out = [0.0; 4];
    for ((o, &w), &c) in out.iter_mut().zip(rotor_speed).zip(rotor_command) {
        let e = clamp_speed(params, c) - w;
        *o = e * if e > 0.0 { up } else { down };
    }
    out
}

/// One RK4 step of the lag alone, for steps where the vehicle rests on the
/// ground and only the motors evolve. For the linear ODE RK4 is exactly
/// `ω + (ω_cmd − ω)(1 − P(−dt/τ_m))` with `P` the degree-4 Taylor polynomial
/// of `exp`, so a resting step and a free-flight step integrate the motors
/// identically. `rotor_command` must be clamped already; ideal motors take
/// the command at once (their lanes' polynomial, of `−dt/0`, is selected
/// away). Result saturated to the limits, rad/s.
#[inline]
pub(crate) fn lag_step<L: Lane>(
    model: &Model<L>,
    rotor_speed: &mut [L; 4],
    rotor_command: &[L; 4],
    dt: L,
) {
    let factor = |tau: L| {
        let z = -dt / tau;
        L::one()
            + z * (L::one() + z * (L::lit(0.5) + z * (L::lit(1.0 / 6.0) + z * L::lit(1.0 / 24.0))))
    };
    // NOTE: the direction of a linear lag does not change within a step, so
    // the time constant of the step's start applies to the whole step.
    let (up, down) = (factor(model.tau), factor(model.tau_falling));
    let ideal = model.tau.le(L::zero());
    let (lo, hi) = (model.rotor_speed_min, model.rotor_speed_max);
    for (w, &c) in rotor_speed.iter_mut().zip(rotor_command) {
        let p = L::select(c.gt(*w), up, down);
        *w = L::select(ideal, c, clamp_speed_lanes(lo, hi, c + (*w - c) * p));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The limits by their definition: NaN and anything below the minimum
    /// give the minimum, anything above the maximum the maximum, the rest
    /// itself, bit for bit (−0.0 included).
    #[test]
    fn clamp_speed_is_the_limits_with_nan_at_the_minimum() {
        let p = Params::paper();
        let (lo, hi) = (p.rotor_speed_min, p.rotor_speed_max);
        let want = |x: f64| {
            if x.is_nan() || x < lo {
                lo
            } else if x > hi {
                hi
            } else {
                x
            }
        };
        let mid = 0.5 * (lo + hi);
        for x in [
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
            -0.0,
            0.0,
            lo,
            hi,
            lo.next_down(),
            lo.next_up(),
            hi.next_down(),
            hi.next_up(),
            mid,
            -mid,
        ] {
            assert_eq!(clamp_speed(&p, x).to_bits(), want(x).to_bits(), "{x}");
        }
    }
}
