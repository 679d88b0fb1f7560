//! The lane type: one vehicle's value or a block of vehicles' values side by
//! side, with comparison masks and `select`.
//!
//! Code over [`Lane`] is written once and runs scalar (`f64`, `f32`: lanes of
//! one, masks `bool`) or batched (the SIMD vectors of the `simd` feature).
//! The operations have the names of [`Real`]'s (`fmax`, `fsqrt`, `sincos`,
//! `fasin`, ...), and for `f64` and `f32` they *are* [`Real`]'s, so a scalar
//! instantiation computes what the scalar code computed, bit for bit: a
//! branch `if c { a } else { b }` becomes `L::select(c, a, b)` with both
//! sides computed, which for a scalar changes no result (neither side has a
//! side effect). A rare path stays a branch, taken when `mask.any()` lane is
//! in it; where it cannot be written over lanes it runs lane by lane
//! ([`Lane::map`], [`Lane::from_fn`]) with the scalar code.

use core::fmt::Debug;
use core::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use crate::Real;

/// The result of comparing lanes: one truth value per lane (`bool` for a
/// scalar).
pub trait Mask:
    Copy + Debug + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self>
{
    /// True when some lane is true.
    fn any(self) -> bool;
    /// True when every lane is true.
    fn all(self) -> bool;
    /// Lane `i`'s truth value (`i` < [`Lane::LANES`]).
    fn test(self, i: usize) -> bool;

    /// `self & other()` with the second test computed on demand: a mask of
    /// one (`bool`) computes it only when `self` holds (`&&`, as scalar code
    /// would be written), a block computes it and ands. The test must have
    /// no side effect.
    #[inline(always)]
    fn and_with(self, other: impl FnOnce() -> Self) -> Self {
        self & other()
    }
}

impl Mask for bool {
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
    #[inline(always)]
    fn test(self, _i: usize) -> bool {
        self
    }
    #[inline(always)]
    fn and_with(self, other: impl FnOnce() -> Self) -> Self {
        self && other()
    }
}

/// A float of one vehicle or of [`Lane::LANES`] vehicles at once.
///
/// The transcendental functions of the SIMD lanes are the `wide` crate's
/// kernels where they cannot be today's exactly; the `simd` module's tests
/// state by how much they differ from [`Real`]'s.
pub trait Lane:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The float of one lane.
    type Scalar: Real;
    /// What a comparison gives.
    type Mask: Mask;
    /// Vehicles side by side.
    const LANES: usize;

    /// Every lane `x`.
    fn splat(x: Self::Scalar) -> Self;
    /// Lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> Self::Scalar) -> Self;
    /// Lane `i`'s value (`i` < [`Lane::LANES`]).
    fn lane(self, i: usize) -> Self::Scalar;

    /// An `f64` constant (a gain, a limit) in every lane, rounded as
    /// [`Real::lit`] rounds it.
    #[inline(always)]
    fn lit(x: f64) -> Self {
        Self::splat(<Self::Scalar as Real>::lit(x))
    }
    /// Zero in every lane.
    #[inline(always)]
    fn zero() -> Self {
        Self::lit(0.0)
    }
    /// One in every lane.
    #[inline(always)]
    fn one() -> Self {
        Self::lit(1.0)
    }
    /// `f` applied lane by lane: the scalar code, for a rare path.
    #[inline]
    fn map(self, mut f: impl FnMut(Self::Scalar) -> Self::Scalar) -> Self {
        Self::from_fn(|i| f(self.lane(i)))
    }

    /// `|x|`.
    fn abs(self) -> Self;
    /// The square root, correctly rounded ([`Real::fsqrt`]).
    fn fsqrt(self) -> Self;
    /// The larger, ignoring a NaN ([`Real::fmax`]).
    fn fmax(self, other: Self) -> Self;
    /// The smaller, ignoring a NaN ([`Real::fmin`]).
    fn fmin(self, other: Self) -> Self;
    /// Sine and cosine ([`Real::sincos`]).
    fn sincos(self) -> (Self, Self);
    /// Arcsine, rad ([`Real::fasin`]).
    fn fasin(self) -> Self;
    /// Four-quadrant arctangent of `self / x`, rad ([`Real::fatan2`]).
    fn fatan2(self, x: Self) -> Self;
    /// Hyperbolic tangent ([`Real::ftanh`]).
    fn ftanh(self) -> Self;

    /// `self < other` per lane (false where either is NaN).
    fn lt(self, other: Self) -> Self::Mask;
    /// `self ≤ other` per lane.
    fn le(self, other: Self) -> Self::Mask;
    /// `self > other` per lane.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self ≥ other` per lane.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self == other` per lane.
    fn eq(self, other: Self) -> Self::Mask;
    /// `self != other` per lane (true where either is NaN).
    fn ne(self, other: Self) -> Self::Mask;
    /// Finite (neither infinite nor NaN) per lane.
    fn is_finite(self) -> Self::Mask;

    /// `if_true` where `mask` is true, `if_false` elsewhere, per lane.
    fn select(mask: Self::Mask, if_true: Self, if_false: Self) -> Self;

    /// [`Lane::select`] of two sides computed on demand: a scalar computes
    /// only the side its mask takes (a branch, as scalar code would be
    /// written), a block computes both and selects. For a side that costs
    /// more than a few instructions; neither side may have a side effect.
    #[inline(always)]
    fn select_with(
        mask: Self::Mask,
        if_true: impl FnOnce() -> Self,
        if_false: impl FnOnce() -> Self,
    ) -> Self {
        Self::select(mask, if_true(), if_false())
    }

    /// [`Lane::select_with`] of two sides that each compute a pair (say a
    /// value and its derivative): a scalar computes only the side its mask
    /// takes, a block computes both and selects each half.
    #[inline(always)]
    fn select_pair_with(
        mask: Self::Mask,
        if_true: impl FnOnce() -> (Self, Self),
        if_false: impl FnOnce() -> (Self, Self),
    ) -> (Self, Self) {
        let (t0, t1) = if_true();
        let (f0, f1) = if_false();
        (Self::select(mask, t0, f0), Self::select(mask, t1, f1))
    }
}

/// Every [`Real`] (`f32`, `f64`) is a lane of one whose operations are
/// [`Real`]'s and whose mask is `bool`. A blanket implementation, so that
/// code generic over `T: Real` (the PID, the SE(3) controller) can call
/// functions written over lanes with `L = T`, and code over `L: Lane`
/// never sees [`Real`]'s (or num-traits') methods of the same names.
impl<T: Real> Lane for T {
    type Scalar = T;
    type Mask = bool;
    const LANES: usize = 1;

    #[inline(always)]
    fn splat(x: T) -> Self {
        x
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> T) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> T {
        self
    }
    #[inline(always)]
    fn lit(x: f64) -> Self {
        <T as Real>::lit(x)
    }
    #[inline(always)]
    fn map(self, mut f: impl FnMut(T) -> T) -> Self {
        f(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        num_traits::Float::abs(self)
    }
    #[inline(always)]
    fn fsqrt(self) -> Self {
        Real::fsqrt(self)
    }
    #[inline(always)]
    fn fmax(self, other: Self) -> Self {
        Real::fmax(self, other)
    }
    #[inline(always)]
    fn fmin(self, other: Self) -> Self {
        Real::fmin(self, other)
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        Real::sincos(self)
    }
    #[inline(always)]
    fn fasin(self) -> Self {
        Real::fasin(self)
    }
    #[inline(always)]
    fn fatan2(self, x: Self) -> Self {
        Real::fatan2(self, x)
    }
    #[inline(always)]
    fn ftanh(self) -> Self {
        Real::ftanh(self)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn ne(self, other: Self) -> bool {
        self != other
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        num_traits::Float::is_finite(self)
    }
    #[inline(always)]
    fn select(mask: bool, if_true: Self, if_false: Self) -> Self {
        if mask { if_true } else { if_false }
    }
    #[inline(always)]
    fn select_with(
        mask: bool,
        if_true: impl FnOnce() -> Self,
        if_false: impl FnOnce() -> Self,
    ) -> Self {
        if mask { if_true() } else { if_false() }
    }
    #[inline(always)]
    fn select_pair_with(
        mask: bool,
        if_true: impl FnOnce() -> (Self, Self),
        if_false: impl FnOnce() -> (Self, Self),
    ) -> (Self, Self) {
        if mask { if_true() } else { if_false() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A few operations written over lanes give, for a scalar, the bits of
    /// the same operations written on the scalar.
    #[test]
    fn scalar_lanes_are_the_real_operations() {
        for x in [-3.5f64, -0.0, 0.0, 0.3, 1.0, 7.25, f64::NAN] {
            assert_eq!(Lane::fsqrt(x).to_bits(), Real::fsqrt(x).to_bits());
            assert_eq!(Lane::fmax(x, 0.5).to_bits(), Real::fmax(x, 0.5).to_bits());
            assert_eq!(Lane::sincos(x).0.to_bits(), Real::sincos(x).0.to_bits());
            let xf = x as f32;
            assert_eq!(Lane::fasin(xf).to_bits(), Real::fasin(xf).to_bits());
            assert_eq!(Lane::ftanh(xf).to_bits(), Real::ftanh(xf).to_bits());
            assert_eq!(
                Lane::fatan2(xf, -0.5).to_bits(),
                Real::fatan2(xf, -0.5).to_bits()
            );
            assert_eq!(Lane::gt(x, 0.5), x > 0.5);
            assert_eq!(
                <f64 as Lane>::select(x > 0.5, 1.0, 2.0),
                if x > 0.5 { 1.0 } else { 2.0 }
            );
        }
        assert_eq!(<f64 as Lane>::LANES, 1);
        assert!(Mask::any(true) && !Mask::all(false));
    }

    /// For a scalar, the on-demand operations compute only the side (or the
    /// second test) their mask takes, as the branches of scalar code do.
    #[test]
    fn scalar_on_demand_operations_compute_one_side() {
        use core::cell::Cell;
        for mask in [false, true] {
            let (t, f) = (Cell::new(0), Cell::new(0));
            let side = |c: &Cell<u32>, x: f64| {
                c.set(c.get() + 1);
                x
            };
            let x = <f64 as Lane>::select_with(mask, || side(&t, 1.0), || side(&f, 2.0));
            assert_eq!(x, if mask { 1.0 } else { 2.0 });
            let (a, b) = <f32 as Lane>::select_pair_with(
                mask,
                || (side(&t, 1.0) as f32, 3.0),
                || (side(&f, 2.0) as f32, 4.0),
            );
            assert_eq!((a, b), if mask { (1.0, 3.0) } else { (2.0, 4.0) });
            assert_eq!((t.get(), f.get()), if mask { (2, 0) } else { (0, 2) });
            let second = Cell::new(false);
            let m = mask.and_with(|| {
                second.set(true);
                true
            });
            assert_eq!((m, second.get()), (mask, mask));
        }
    }
}
