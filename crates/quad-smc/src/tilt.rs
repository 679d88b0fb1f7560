//! The virtual inputs of the position loop, eq. (15), and their inversion to
//! desired roll and pitch (missing from the paper, see ERRATA.md).
//!
//! `(u_x, u_y)` are the horizontal components of the unit thrust direction
//! R_WB z_b (Z-Y-X Euler angles, z up); its vertical component is cφ cθ, so
//! |(u_x, u_y)| is the sine of the total tilt.
//!
//! Written over lanes ([`Lane`]): one vehicle (`f32`, `f64`) or a block
//! side by side; the tilt limit is a `select`, non-finite inputs a rare
//! path.

use quad_control::{Lane, Mask, clip};

/// Eq. (15): the horizontal thrust direction `[u_x, u_y]` of the attitude
/// `(roll φ, pitch θ, yaw ψ)` (rad).
pub fn virtual_inputs<L: Lane>(roll: L, pitch: L, yaw: L) -> [L; 2] {
    let (s_phi, c_phi) = roll.sincos();
    let s_theta = pitch.sincos().0;
    let (s_psi, c_psi) = yaw.sincos();
    [
        c_phi * s_theta * c_psi + s_phi * s_psi,
        c_phi * s_theta * s_psi - s_phi * c_psi,
    ]
}

/// Desired roll and pitch for a horizontal thrust direction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TiltDemand<T, M = bool> {
    /// Desired roll φ_d, rad.
    pub roll: T,
    /// Desired pitch θ_d, rad.
    pub pitch: T,
    /// The norm of `(u_x, u_y)` was reduced to sin(tilt_max) (or the input
    /// was not finite and a level attitude was returned), per lane.
    pub limited: M,
}

/// Inverts eq. (15) at yaw ψ: φ_d = asin(u_x sψ − u_y cψ),
/// θ_d = asin((u_x cψ + u_y sψ) / cφ_d), after limiting |(u_x, u_y)| to
/// sin(`tilt_max`) so that the total tilt never exceeds `tilt_max`
/// (rad, in (0, π/2)). Never NaN: non-finite inputs give a level attitude.
pub fn attitude_from_virtual_inputs<L: Lane>(
    u_x: L,
    u_y: L,
    yaw: L,
    tilt_max: L,
) -> TiltDemand<L, L::Mask> {
    // The sine behind `select_with`: a scalar skips it for a non-finite limit.
    let sin_tilt_max = L::select_with(
        tilt_max.is_finite(),
        || tilt_max.sincos().0,
        || L::lit(f64::NAN),
    );
    invert(u_x, u_y, yaw.sincos(), sin_tilt_max)
}

/// [`attitude_from_virtual_inputs`] with sin ψ, cos ψ and sin(tilt_max)
/// already computed (`yaw_sin_cos = (sin ψ, cos ψ)`): the controller keeps
/// sin(tilt_max) from its configuration.
pub fn invert<L: Lane>(
    u_x: L,
    u_y: L,
    yaw_sin_cos: (L, L),
    sin_tilt_max: L,
) -> TiltDemand<L, L::Mask> {
    let (s_psi, c_psi) = yaw_sin_cos;
    // `and_with`: a scalar stops at the first non-finite input (`&&`).
    let finite = u_x
        .is_finite()
        .and_with(|| u_y.is_finite())
        .and_with(|| s_psi.is_finite())
        .and_with(|| c_psi.is_finite())
        .and_with(|| sin_tilt_max.is_finite());
    let level = TiltDemand {
        roll: L::zero(),
        pitch: L::zero(),
        limited: !finite,
    };
    if !finite.any() {
        return level;
    }
    let one = L::one();
    let s_max = sin_tilt_max.abs().fmin(one);
    // |u| is bounded by the clipped accelerations over the thrust floor, so
    // the squares cannot overflow even in f32 (hypot costs 430 instructions
    // on a Cortex-M4F).
    let norm = (u_x * u_x + u_y * u_y).fsqrt();
    let limited = norm.gt(s_max);
    let (mut ux, mut uy) = (u_x, u_y);
    if limited.any() {
        // norm > s_max ≥ 0 where limited, so the division is safe there.
        let k = s_max / norm;
        ux = L::select(limited, ux * k, ux);
        uy = L::select(limited, uy * k, uy);
    }
    let a = clip(ux * s_psi - uy * c_psi, one);
    let roll = a.fasin();
    // cos(asin a) = sqrt(1 − a²) (φ_d ∈ [−π/2, π/2]); |a| ≤ s_max < 1, so
    // cφ_d ≥ cos(tilt_max) > 0; floor it for rounding.
    let c_phi = (one - a * a).fmax(L::zero()).fsqrt().fmax(L::lit(1e-6));
    let b = clip((ux * c_psi + uy * s_psi) / c_phi, one);
    let tilt = TiltDemand {
        roll,
        pitch: b.fasin(),
        limited,
    };
    if finite.all() {
        return tilt;
    }
    // Lanes with a non-finite input: level, flagged.
    TiltDemand {
        roll: L::select(finite, tilt.roll, level.roll),
        pitch: L::select(finite, tilt.pitch, level.pitch),
        limited: limited | !finite,
    }
}
