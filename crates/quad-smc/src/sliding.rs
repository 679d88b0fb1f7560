//! One sliding-mode loop for a second-order axis `ẍ = a` (eqs. (17)-(24),
//! signs made consistent; derivation in `docs/control-law.md`).
//!
//! With `e = x_d − x` and `ė = ẋ_d − ẋ`:
//!
//! ```text
//! s    = ẋ − ẋ_d − λ e = −ė − λ e                  (eq. (21))
//! ṡ    = e − κ s − η sw(s)                         (chosen; eq. (23) corrected)
//! a    = ẍ_d − λ² e − λ s + e − κ s − η sw(s)      (acceleration command)
//! V    = ½ (e² + s²),  V̇ = −λ e² − κ s² − η s sw(s) ≤ 0
//! ```
//!
//! With a braking acceleration α_b ([`SlidingAxis::with_braking`]), `λ e`
//! becomes `σ(e) = sign(e) min(λ |e|, √(2 α_b |e|))`: the same law, and
//! `V̇ = −e σ(e) − κ s² − η s sw(s) ≤ 0`.
//!
//! Written over lanes ([`Lane`]): one vehicle's loop (`f32`, `f64`) or a
//! block of vehicles' side by side. A branch of the law is a `select`; the
//! braking parabola, which only large errors reach, is computed when some
//! lane is on it, behind [`Lane::select_pair_with`]: one vehicle branches to
//! the side it is on (as the scalar law always did), a block computes both.

use quad_control::{Lane, Mask, clip};

use crate::config::{AxisGains, Switching};

/// Errors and rates beyond this magnitude are clipped before use, in the
/// loop's unit (m, m/s, rad, rad/s). Keeps every product finite in f32.
pub const ERROR_LIMIT: f64 = 1.0e6;

/// Acceleration commands (and reference accelerations) are clipped to this
/// magnitude, m/s² or rad/s².
pub const ACCELERATION_LIMIT: f64 = 1.0e6;

/// What one loop computed in one update.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisState<T> {
    /// Tracking error e = x_d − x (m or rad).
    pub error: T,
    /// Its rate ė = ẋ_d − ẋ (m/s or rad/s).
    pub error_rate: T,
    /// Sliding variable s = ẋ − ẋ_d − λ e (m/s or rad/s), eq. (21)
    /// (`− σ(e)` instead of `− λ e` on a braking surface).
    pub sliding: T,
    /// Lyapunov function V = ½ (e² + s²), eq. (22).
    pub lyapunov: T,
    /// Acceleration command ẍ_cmd (m/s² or rad/s²).
    pub acceleration: T,
}

/// sign(x) with sign(0) = 0 (`Float::signum` gives ±1 at ±0), per lane.
#[inline]
pub fn sign<L: Lane>(x: L) -> L {
    let zero = L::zero();
    L::select_with(x.gt(zero), L::one, || {
        L::select(x.lt(zero), -L::one(), zero)
    })
}

/// One sliding-mode loop: gains, switching function and (for
/// super-twisting) its integrator state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingAxis<T> {
    gains: AxisGains<T>,
    switching: Switching<T>,
    /// Super-twisting integrator w, unit of ṡ.
    w: T,
    /// Braking acceleration α_b of the surface, unit of ẍ (0: the linear
    /// surface of eq. (21)); see [`SlidingAxis::with_braking`].
    braking: T,
}

impl<L: Lane> SlidingAxis<L> {
    /// A loop with the given gains and switching function. Gains are assumed
    /// validated (see [`crate::Config::validate`]).
    pub fn new(gains: AxisGains<L>, switching: Switching<L>) -> Self {
        Self {
            gains,
            switching,
            w: L::zero(),
            braking: L::zero(),
        }
    }

    /// The same loop on a surface that never asks to approach the reference
    /// faster than a braking acceleration `braking` (unit of ẍ, > 0; 0 keeps
    /// the linear surface) can stop: `s = −ė − σ(e)` with
    /// `σ(e) = sign(e) min(λ |e|, √(2 α_b |e|))`, linear for
    /// `|e| ≤ 2 α_b / λ²` and a braking parabola beyond
    /// (docs/control-law.md, section 1).
    pub fn with_braking(mut self, braking: L) -> Self {
        self.braking = braking;
        self
    }

    /// The loop's gains.
    pub fn gains(&self) -> &AxisGains<L> {
        &self.gains
    }

    /// Clears the super-twisting integrator.
    pub fn reset(&mut self) {
        self.w = L::zero();
    }

    /// The super-twisting integrator w (zero for the other switching
    /// functions), unit of ṡ.
    pub fn integrator(&self) -> L {
        self.w
    }

    /// The reaching term that replaces `−η sw(s)` for this loop's switching
    /// function, without advancing any state.
    #[inline]
    fn reaching(&self, s: L) -> L {
        let eta = self.gains.switching;
        match self.switching {
            Switching::Sign => -eta * sign(s),
            Switching::Saturation { boundary_layer } => -eta * clip(s / boundary_layer, L::one()),
            Switching::Tanh { boundary_layer } => -eta * (s / boundary_layer).ftanh(),
            Switching::SuperTwisting { alpha, .. } => -alpha * s.abs().fsqrt() * sign(s) + self.w,
        }
    }

    /// One update. `error = x_d − x`, `error_rate = ẋ_d − ẋ`,
    /// `reference_acceleration = ẍ_d`; `dt` (s) only advances the
    /// super-twisting integrator and is ignored unless finite and positive.
    /// Finite inputs give finite outputs.
    pub fn update(
        &mut self,
        error: L,
        error_rate: L,
        reference_acceleration: L,
        dt: L,
    ) -> AxisState<L> {
        let elim = L::lit(ERROR_LIMIT);
        let alim = L::lit(ACCELERATION_LIMIT);
        let e = clip(error, elim);
        let e_dot = clip(error_rate, elim);
        let xdd_d = clip(reference_acceleration, alim);
        let lambda = self.gains.slope;
        let kappa = self.gains.linear;

        let two_braking = self.braking + self.braking;
        let on_parabola = two_braking
            .gt(L::zero())
            .and_with(|| (lambda * lambda * e.abs()).gt(two_braking));
        // eq. (21): s = x2 − ẋ_d − λ e1 = −ė − λ e.
        let line = || {
            let s = -e_dot - lambda * e;
            let reach = self.reaching(s);
            // ṡ = ẍ − ẍ_d + λ² e + λ s must equal e − κ s + reach.
            let a = xdd_d - lambda * lambda * e - lambda * s + e - kappa * s + reach;
            (s, a)
        };
        // Braking parabola σ = sign(e) √(2 α_b |e|), σ' = α_b / |σ|:
        // s = −ė − σ, and ṡ = ẍ − ẍ_d − σ' ė must equal e − κ s + reach.
        let parabola = || {
            let root = (two_braking * e.abs()).fsqrt();
            let s = -e_dot - sign(e) * root;
            let reach = self.reaching(s);
            let a = xdd_d + self.braking / root * e_dot + e - kappa * s + reach;
            (s, a)
        };
        // The parabola only when some lane is on it, and then behind
        // `select_pair_with`: a scalar branches to one side as it always
        // did, a block with lanes on both computes both.
        let (s, a) = if on_parabola.any() {
            L::select_pair_with(on_parabola, parabola, line)
        } else {
            line()
        };

        if let Switching::SuperTwisting { beta, .. } = self.switching {
            let advance = dt.is_finite().and_with(|| dt.gt(L::zero()));
            if advance.any() {
                let w = clip(self.w - beta * sign(s) * dt, alim);
                self.w = L::select(advance, w, self.w);
            }
        }

        AxisState {
            error: e,
            error_rate: e_dot,
            sliding: s,
            lyapunov: L::lit(0.5) * (e * e + s * s),
            acceleration: clip(a, alim),
        }
    }
}
