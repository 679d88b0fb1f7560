//! Allocation of `(U1, τφ, τθ, τψ)` to rotor speeds: the inverse of eq. (8)
//! with the conventions of ARCHITECTURE.md, and saturation with priorities.
//!
//! With F_i = ω_i²:
//!
//! ```text
//! F1 = U1/4b + τθ/2lb − τψ/4d        F2 = U1/4b − τφ/2lb + τψ/4d
//! F3 = U1/4b − τθ/2lb − τψ/4d        F4 = U1/4b + τφ/2lb + τψ/4d
//! ```
//!
//! Priority when a rotor would leave [ω_min², ω_max²] ([`allocate`]): roll
//! and pitch, then thrust, then yaw, with the thrust only ever lowered for
//! them. U1 is clamped to [4bω_min², 4bω_max²]; if the roll and pitch torques
//! do not fit below ω_max² at that collective level, the level is lowered
//! just enough (full thrust must not cost the attitude). It is never raised
//! for them: an unbounded raise to make room above ω_min² would let
//! persistent torque demands (noise, a bad tuning) climb the vehicle away;
//! near zero thrust, roll and pitch are scaled together instead (keeping
//! their ratio), and the controller's in-flight thrust floor keeps that
//! rare. Yaw then gets the largest feasible fraction of its demand. A final
//! clamp absorbs rounding.
//!
//! [`allocate_trading`] adds one exception to "thrust before yaw": when the
//! yaw demand does not fit, the collective level may move by a bounded
//! amount ([`ThrustTrade`], at most `lower` N down and `raise` N up) toward
//! the middle of the range, where the rotor pairs have room for the yaw
//! differential (PX4's yaw margin, both ways). Roll and pitch keep their
//! place; the thrust error this adds is bounded by the trade, so for the
//! altitude loop it is a bounded matched disturbance, which a switching gain
//! above `max(lower, raise) / m` rejects: persistent yaw demands cannot
//! climb the vehicle (docs/control-law.md, section 7). With a zero trade it is
//! [`allocate`], bit for bit.

use crate::{ModelParams, Real, clip};

/// The rotor speeds and what the limits left of the demand.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Allocation<T> {
    /// Rotor speed commands ω1..ω4, rad/s, within the model's limits.
    pub rotor_speed: [T; 4],
    /// `[U1 N, τφ, τθ, τψ N·m]` that these rotor speeds produce (eq. (8)).
    pub u: [T; 4],
    /// U1 was not delivered: it was outside [4bω_min², 4bω_max²] and was
    /// clamped, or the collective level was moved to make room for roll and
    /// pitch.
    pub thrust_saturated: bool,
    /// The unconstrained inversion asked for a rotor speed outside the limits.
    pub rotor_saturated: bool,
    /// Roll and pitch torques were scaled down.
    pub roll_pitch_reduced: bool,
    /// The yaw torque was scaled down.
    pub yaw_reduced: bool,
}

/// Eq. (8) with ARCHITECTURE.md's conventions: `[U1, τφ, τθ, τψ]` of the
/// rotor speeds ω1..ω4 (rad/s).
pub fn wrench<T: Real>(model: &ModelParams<T>, rotor_speed: [T; 4]) -> [T; 4] {
    let [f1, f2, f3, f4] = rotor_speed.map(|w| w * w);
    let b = model.thrust_coefficient;
    let lb = model.arm_length * b;
    [
        b * (f1 + f2 + f3 + f4),
        lb * (f4 - f2),
        lb * (f1 - f3),
        model.torque_coefficient * (-f1 + f2 - f3 + f4),
    ]
}

/// Residual rotor speed Ω_r = −ω1 + ω2 − ω3 + ω4, rad/s.
pub fn residual_rotor_speed<T: Real>(rotor_speed: [T; 4]) -> T {
    -rotor_speed[0] + rotor_speed[1] - rotor_speed[2] + rotor_speed[3]
}

/// Largest k in [0, 1] with `base_i + k delta_i` in `[lo, hi]` for every
/// rotor, assuming `base` itself is feasible (then k = 0 always is).
fn feasible_fraction<T: Real>(base: [T; 4], delta: [T; 4], lo: T, hi: T) -> T {
    let mut k = T::one();
    for (b, d) in base.iter().zip(delta.iter()) {
        // Numerator and denominator have the same sign when `b` is feasible;
        // a tiny denominator gives +inf, which `min` discards.
        if *d > T::zero() {
            k = k.fmin((hi - *b) / *d);
        } else if *d < T::zero() {
            k = k.fmin((lo - *b) / *d);
        }
    }
    k.fmax(T::zero())
}

/// How far [`allocate_trading`] may move the collective thrust U1 away from
/// its (clamped) demand to fit a yaw torque that does not fit as it is.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ThrustTrade<T> {
    /// Largest decrease of U1, N (≥ 0): room for yaw below ω_max².
    pub lower: T,
    /// Largest increase of U1, N (≥ 0): room for yaw above ω_min².
    pub raise: T,
}

impl<T: Real> ThrustTrade<T> {
    /// No trade: thrust strictly before yaw ([`allocate`]).
    pub fn none() -> Self {
        Self {
            lower: T::zero(),
            raise: T::zero(),
        }
    }

    /// Whether some trade is allowed.
    pub fn is_some(&self) -> bool {
        self.lower > T::zero() || self.raise > T::zero()
    }
}

/// The largest yaw fraction k in [0, 1] and the collective shift δ (in
/// F = ω² units, within [−lower, raise]) with `base + δ + k yw` feasible.
///
/// Feasible for some allowed δ ⇔ every rotor lies in
/// [lo − raise, hi + lower] (the shift's bounds) and the spread
/// max − min fits in hi − lo. The yaw part is ±y on the two rotor pairs, so
/// the spread grows as the gap between the pair that yaw raises and the pair
/// it lowers, by 2 k |y|. δ is the smallest shift that then fits.
fn yaw_with_shift<T: Real>(
    base: [T; 4],
    yw: [T; 4],
    (lo, hi): (T, T),
    (lower, raise): (T, T),
) -> (T, T) {
    let k_bounds = feasible_fraction(base, yw, lo - raise, hi + lower);
    // Rotors 2 and 4 (indices 1, 3) carry +y, rotors 1 and 3 carry −y.
    let (up, down) = if yw[1] > T::zero() {
        ((1, 3), (0, 2))
    } else {
        ((0, 2), (1, 3))
    };
    let gap = base[up.0].fmax(base[up.1]) - base[down.0].fmin(base[down.1]);
    let two_y = T::lit(2.0) * yw[1].abs();
    // span − gap ≥ 0 since `base` is feasible; y ≠ 0 here (its demand did
    // not fit), and a tiny y gives +inf, which `fmin` discards.
    let k_spread = ((hi - lo - gap) / two_y).fmax(T::zero());
    let k = k_bounds.fmin(k_spread);
    let v = [
        base[0] + k * yw[0],
        base[1] + k * yw[1],
        base[2] + k * yw[2],
        base[3] + k * yw[3],
    ];
    let v_min = v[0].fmin(v[1]).fmin(v[2]).fmin(v[3]);
    let v_max = v[0].fmax(v[1]).fmax(v[2]).fmax(v[3]);
    // Smallest |δ| in [lo − v_min, hi − v_max], within the trade's bounds.
    let delta = (lo - v_min).fmax((hi - v_max).fmin(T::zero()));
    (k, delta.fmax(-lower).fmin(raise))
}

fn finite_or_zero<T: Real>(x: T) -> T {
    if x.is_finite() { x } else { T::zero() }
}

fn feasible<T: Real>(f: &[T; 4], lo: T, hi: T) -> bool {
    f.iter().all(|v| *v >= lo && *v <= hi)
}

/// Allocates `u = [U1 N, τφ, τθ, τψ N·m]` to rotor speeds with the priorities
/// of the module doc. Never NaN; non-finite components are taken as zero
/// (flagged as thrust saturated for U1).
pub fn allocate<T: Real>(model: &ModelParams<T>, u: [T; 4]) -> Allocation<T> {
    allocate_trading(model, u, ThrustTrade::none())
}

/// [`allocate`], except that a yaw demand that does not fit may move the
/// collective thrust by at most `trade` (module doc). The thrust moved is
/// flagged as `thrust_saturated`. `trade`'s fields must be finite and ≥ 0.
pub fn allocate_trading<T: Real>(
    model: &ModelParams<T>,
    u: [T; 4],
    trade: ThrustTrade<T>,
) -> Allocation<T> {
    let two = T::lit(2.0);
    let four = T::lit(4.0);
    let b = model.thrust_coefficient;
    let l = model.arm_length;
    let d = model.torque_coefficient;
    let lo = model.rotor_speed_min * model.rotor_speed_min;
    let hi = model.rotor_speed_max * model.rotor_speed_max;
    let span = hi - lo;

    let u1_in = finite_or_zero(u[0]);
    let u1 = u1_in.fmax(four * b * lo).fmin(four * b * hi);
    let mut thrust_saturated = u1 != u[0];

    // Each torque alone can be at most this (one rotor pair from lo to hi).
    let rp_max = l * b * span;
    let y_max = two * d * span;
    let t_phi_in = finite_or_zero(u[1]);
    let t_theta_in = finite_or_zero(u[2]);
    let t_psi_in = finite_or_zero(u[3]);
    let t_phi = clip(t_phi_in, rp_max);
    let t_theta = clip(t_theta_in, rp_max);
    let t_psi = clip(t_psi_in, y_max);
    let mut roll_pitch_reduced = t_phi != t_phi_in || t_theta != t_theta_in;
    let mut yaw_reduced = t_psi != t_psi_in;

    let c = u1 / (four * b);
    let kr = T::one() / (two * l * b);
    let ky = T::one() / (four * d);
    let rp = [t_theta * kr, -t_phi * kr, -t_theta * kr, t_phi * kr];
    let yw = [-t_psi * ky, t_psi * ky, -t_psi * ky, t_psi * ky];

    let wanted = [
        c + rp[0] + yw[0],
        c + rp[1] + yw[1],
        c + rp[2] + yw[2],
        c + rp[3] + yw[3],
    ];
    let rotor_saturated = !feasible(&wanted, lo, hi) || roll_pitch_reduced || yaw_reduced;

    let f = if feasible(&wanted, lo, hi) {
        wanted
    } else {
        let with_rp = [c + rp[0], c + rp[1], c + rp[2], c + rp[3]];
        let base = if feasible(&with_rp, lo, hi) {
            with_rp
        } else {
            // Lower (never raise) the collective level until the roll and
            // pitch differentials fit under the top: c' = min(c, hi − max r).
            let rp_hi = rp[0].fmax(rp[1]).fmax(rp[2]).fmax(rp[3]);
            let lowered = c.fmin(hi - rp_hi).fmax(lo);
            if lowered < c {
                thrust_saturated = true;
            }
            let with_rp = [
                lowered + rp[0],
                lowered + rp[1],
                lowered + rp[2],
                lowered + rp[3],
            ];
            if feasible(&with_rp, lo, hi) {
                with_rp
            } else {
                // Not enough room above ω_min²: scale roll and pitch.
                let k_rp = feasible_fraction([lowered; 4], rp, lo, hi);
                roll_pitch_reduced = true;
                [
                    lowered + k_rp * rp[0],
                    lowered + k_rp * rp[1],
                    lowered + k_rp * rp[2],
                    lowered + k_rp * rp[3],
                ]
            }
        };
        let mut base = base;
        let mut k_y = feasible_fraction(base, yw, lo, hi);
        if k_y < T::one() && trade.is_some() {
            let bounds = (trade.lower / (four * b), trade.raise / (four * b));
            let (k, delta) = yaw_with_shift(base, yw, (lo, hi), bounds);
            // Never less yaw than without the trade (rounding).
            if k > k_y {
                k_y = k;
                base = base.map(|f| f + delta);
                thrust_saturated |= delta != T::zero();
            }
        }
        if k_y < T::one() {
            yaw_reduced = true;
        }
        [
            base[0] + k_y * yw[0],
            base[1] + k_y * yw[1],
            base[2] + k_y * yw[2],
            base[3] + k_y * yw[3],
        ]
    };

    let (w_lo, w_hi) = (model.rotor_speed_min, model.rotor_speed_max);
    let rotor_speed = f.map(|fi| {
        fi.fmax(lo)
            .fmin(hi)
            .fmax(T::zero())
            .fsqrt()
            .fmax(w_lo)
            .fmin(w_hi)
    });
    Allocation {
        rotor_speed,
        u: wrench(model, rotor_speed),
        thrust_saturated,
        rotor_saturated,
        roll_pitch_reduced,
        yaw_reduced,
    }
}
