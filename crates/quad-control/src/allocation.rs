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
//!
//! Written over lanes ([`Lane`]): one vehicle (`f32`, `f64`, the flags
//! `bool`) or a block side by side (the flags masks). The saturated slow
//! path runs when some lane's demand does not fit, its branches as selects.

use crate::{Lane, Mask, ModelParams, Real, clip};

/// The rotor speeds and what the limits left of the demand (`M`: `bool` for
/// one vehicle, a mask for a block).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Allocation<T, M = bool> {
    /// Rotor speed commands ω1..ω4, rad/s, within the model's limits.
    pub rotor_speed: [T; 4],
    /// `[U1 N, τφ, τθ, τψ N·m]` that these rotor speeds produce (eq. (8)).
    pub u: [T; 4],
    /// U1 was not delivered: it was outside [4bω_min², 4bω_max²] and was
    /// clamped, or the collective level was moved to make room for roll and
    /// pitch.
    pub thrust_saturated: M,
    /// The unconstrained inversion asked for a rotor speed outside the limits.
    pub rotor_saturated: M,
    /// Roll and pitch torques were scaled down.
    pub roll_pitch_reduced: M,
    /// The yaw torque was scaled down.
    pub yaw_reduced: M,
}

/// Eq. (8) with ARCHITECTURE.md's conventions: `[U1, τφ, τθ, τψ]` of the
/// rotor speeds ω1..ω4 (rad/s).
pub fn wrench<L: Lane>(model: &ModelParams<L>, rotor_speed: [L; 4]) -> [L; 4] {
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
pub fn residual_rotor_speed<L: Lane>(rotor_speed: [L; 4]) -> L {
    -rotor_speed[0] + rotor_speed[1] - rotor_speed[2] + rotor_speed[3]
}

/// Largest k in [0, 1] with `base_i + k delta_i` in `[lo, hi]` for every
/// rotor, assuming `base` itself is feasible (then k = 0 always is).
fn feasible_fraction<L: Lane>(base: [L; 4], delta: [L; 4], lo: L, hi: L) -> L {
    let zero = L::zero();
    let mut k = L::one();
    for (b, d) in base.iter().zip(delta.iter()) {
        // Numerator and denominator have the same sign when `b` is feasible;
        // a tiny denominator gives +inf, which `min` discards. A zero (or
        // NaN) delta leaves k: behind `select_with`, so that a scalar skips
        // the division there, as it always did.
        let up = d.gt(zero);
        k = L::select_with(
            up | d.lt(zero),
            || k.fmin((L::select(up, hi, lo) - *b) / *d),
            || k,
        );
    }
    k.fmax(zero)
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
fn yaw_with_shift<L: Lane>(
    base: [L; 4],
    yw: [L; 4],
    (lo, hi): (L, L),
    (lower, raise): (L, L),
) -> (L, L) {
    let k_bounds = feasible_fraction(base, yw, lo - raise, hi + lower);
    // Rotors 2 and 4 (indices 1, 3) carry +y, rotors 1 and 3 carry −y.
    let gap = L::select_with(
        yw[1].gt(L::zero()),
        || base[1].fmax(base[3]) - base[0].fmin(base[2]),
        || base[0].fmax(base[2]) - base[1].fmin(base[3]),
    );
    let two_y = L::lit(2.0) * yw[1].abs();
    // span − gap ≥ 0 since `base` is feasible; y ≠ 0 here (its demand did
    // not fit), and a tiny y gives +inf, which `fmin` discards.
    let k_spread = ((hi - lo - gap) / two_y).fmax(L::zero());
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
    let delta = (lo - v_min).fmax((hi - v_max).fmin(L::zero()));
    (k, delta.fmax(-lower).fmin(raise))
}

fn finite_or_zero<L: Lane>(x: L) -> L {
    L::select(x.is_finite(), x, L::zero())
}

/// Every rotor's `f` in `[lo, hi]`, per lane. A scalar stops at the first
/// that is not ([`Mask::and_with`]: `&&`, branches), a block tests all.
fn feasible<L: Lane>(f: &[L; 4], lo: L, hi: L) -> L::Mask {
    let fits = |v: L| v.ge(lo).and_with(|| v.le(hi));
    fits(f[0])
        .and_with(|| fits(f[1]))
        .and_with(|| fits(f[2]))
        .and_with(|| fits(f[3]))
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
pub fn allocate_trading<L: Lane>(
    model: &ModelParams<L>,
    u: [L; 4],
    trade: ThrustTrade<L>,
) -> Allocation<L, L::Mask> {
    let zero = L::zero();
    let two = L::lit(2.0);
    let four = L::lit(4.0);
    let b = model.thrust_coefficient;
    let l = model.arm_length;
    let d = model.torque_coefficient;
    let lo = model.rotor_speed_min * model.rotor_speed_min;
    let hi = model.rotor_speed_max * model.rotor_speed_max;
    let span = hi - lo;

    let u1_in = finite_or_zero(u[0]);
    let u1 = u1_in.fmax(four * b * lo).fmin(four * b * hi);
    let mut thrust_saturated = u1.ne(u[0]);

    // Each torque alone can be at most this (one rotor pair from lo to hi).
    let rp_max = l * b * span;
    let y_max = two * d * span;
    let t_phi_in = finite_or_zero(u[1]);
    let t_theta_in = finite_or_zero(u[2]);
    let t_psi_in = finite_or_zero(u[3]);
    let t_phi = clip(t_phi_in, rp_max);
    let t_theta = clip(t_theta_in, rp_max);
    let t_psi = clip(t_psi_in, y_max);
    let mut roll_pitch_reduced = t_phi.ne(t_phi_in) | t_theta.ne(t_theta_in);
    let mut yaw_reduced = t_psi.ne(t_psi_in);

    let c = u1 / (four * b);
    let kr = L::one() / (two * l * b);
    let ky = L::one() / (four * d);
    let rp = [t_theta * kr, -t_phi * kr, -t_theta * kr, t_phi * kr];
    let yw = [-t_psi * ky, t_psi * ky, -t_psi * ky, t_psi * ky];

    let wanted = [
        c + rp[0] + yw[0],
        c + rp[1] + yw[1],
        c + rp[2] + yw[2],
        c + rp[3] + yw[3],
    ];
    let fits = feasible(&wanted, lo, hi);

    // NOTE: `rotor_saturated` per branch: where every lane fits, `!fits` is
    // false, and a scalar's nominal path keeps `fits` as a branch only.
    let (f, rotor_saturated) = if fits.all() {
        (wanted, roll_pitch_reduced | yaw_reduced)
    } else {
        let rotor_saturated = !fits | roll_pitch_reduced | yaw_reduced;
        // The slow path, for the lanes whose demand does not fit (`slow`).
        let slow = !fits;
        let with_rp = [c + rp[0], c + rp[1], c + rp[2], c + rp[3]];
        let rp_fits = feasible(&with_rp, lo, hi);
        let mut base = with_rp;
        if !rp_fits.all() {
            // Lower (never raise) the collective level until the roll and
            // pitch differentials fit under the top: c' = min(c, hi − max r).
            let rp_hi = rp[0].fmax(rp[1]).fmax(rp[2]).fmax(rp[3]);
            let lowered = c.fmin(hi - rp_hi).fmax(lo);
            let lowering = slow & !rp_fits;
            thrust_saturated = thrust_saturated | (lowering & lowered.lt(c));
            let with_rp = [
                lowered + rp[0],
                lowered + rp[1],
                lowered + rp[2],
                lowered + rp[3],
            ];
            let lowered_fits = feasible(&with_rp, lo, hi);
            let mut lowered_base = with_rp;
            if !(lowered_fits | rp_fits).all() {
                // Not enough room above ω_min²: scale roll and pitch.
                let k_rp = feasible_fraction([lowered; 4], rp, lo, hi);
                let scaling = !lowered_fits;
                roll_pitch_reduced = roll_pitch_reduced | (lowering & scaling);
                for (f, r) in lowered_base.iter_mut().zip(rp) {
                    *f = L::select(scaling, lowered + k_rp * r, *f);
                }
            }
            for (f, l) in base.iter_mut().zip(lowered_base) {
                *f = L::select(rp_fits, *f, l);
            }
        }
        let mut k_y = feasible_fraction(base, yw, lo, hi);
        let trading = k_y
            .lt(L::one())
            .and_with(|| trade.lower.gt(zero) | trade.raise.gt(zero));
        if trading.any() {
            let bounds = (trade.lower / (four * b), trade.raise / (four * b));
            let (k, delta) = yaw_with_shift(base, yw, (lo, hi), bounds);
            // Never less yaw than without the trade (rounding).
            let better = trading & k.gt(k_y);
            k_y = L::select(better, k, k_y);
            base = base.map(|f| L::select(better, f + delta, f));
            thrust_saturated = thrust_saturated | (slow & better & delta.ne(zero));
        }
        yaw_reduced = yaw_reduced | (slow & k_y.lt(L::one()));
        let slow_f = [
            base[0] + k_y * yw[0],
            base[1] + k_y * yw[1],
            base[2] + k_y * yw[2],
            base[3] + k_y * yw[3],
        ];
        (
            core::array::from_fn(|i| L::select(fits, wanted[i], slow_f[i])),
            rotor_saturated,
        )
    };

    let (w_lo, w_hi) = (model.rotor_speed_min, model.rotor_speed_max);
    let rotor_speed = f.map(|fi| {
        fi.fmax(lo)
            .fmin(hi)
            .fmax(zero)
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
