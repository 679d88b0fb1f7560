//! The AVX2 kernel: lane types of 4 `f64` and 8 `f32` over `core::arch`'s
//! 256-bit registers, and the block loop compiled for AVX2.
//!
//! The `wide` crate picks its implementation from the build's target
//! features, so in a baseline (SSE2) build its `f64x4` is two 128-bit
//! halves even inside a `#[target_feature(enable = "avx2")]` function (LLVM
//! does not fuse them: measured 1.57x the scalar plant there against 2.99x
//! for a `-C target-cpu=x86-64-v3` build). These types are the intrinsics
//! themselves, so the block loop below, inlined whole into one AVX2
//! function, is 256-bit code in a baseline build.
//!
//! No FMA: a fused multiply-add rounds once where the scalar plant rounds
//! twice, and the `f64` blocks give the scalar plant's bits.
//!
//! Soundness: every method executes AVX instructions, so a value of these
//! types must exist only on a CPU with AVX2. The types are private to
//! [`crate::batch`]; an [`Avx2`] token exists only after
//! `is_x86_feature_detected!("avx2")`, and this module builds blocks only
//! for a token ([`blocks`]), which the fleet keeps beside them.

#![allow(unsafe_code)]

use core::arch::x86_64::*;

use super::block::{self, Block};
use crate::lanes::PlantLane;
use crate::{Environment, Params, State};

/// Proof that the CPU has AVX2: made only by [`Avx2::detect`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Avx2(());

impl Avx2 {
    /// The token, when the CPU has AVX2.
    pub(super) fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Self(()))
    }
}

macro_rules! avx_lane {
    (
        $name:ident, $mask:ident, $reg:ty, $t:ty, $n:literal, $bits:literal,
        set1 = $set1:ident, loadu = $loadu:ident, storeu = $storeu:ident,
        add = $add:ident, sub = $sub:ident, mul = $mul:ident, div = $div:ident,
        sqrt = $sqrt:ident, max = $max:ident, min = $min:ident,
        and = $and:ident, or = $or:ident, andnot = $andnot:ident, xor = $xor:ident,
        cmp = $cmp:ident, blendv = $blendv:ident, movemask = $movemask:ident
    ) => {
        #[doc = concat!($n, " lanes of `", stringify!($t), "` in one AVX register.")]
        #[derive(Clone, Copy, Debug)]
        #[repr(transparent)]
        pub(super) struct $name($reg);

        #[doc = concat!("A comparison of [`", stringify!($name), "`]s: all bits of a true lane set.")]
        #[derive(Clone, Copy, Debug)]
        #[repr(transparent)]
        pub(super) struct $mask($reg);

        // SAFETY (every `unsafe` block below): the block executes AVX
        // instructions on registers and, for loads and stores, on local
        // arrays of exactly one register's size; a value of these types
        // exists only on a CPU with AVX2 (the module's docs).

        impl $name {
            #[inline(always)]
            fn to_array(self) -> [$t; $n] {
                let mut out = [0.0; $n];
                // SAFETY: see above; `out` holds one register.
                unsafe { $storeu(out.as_mut_ptr(), self.0) };
                out
            }
            #[inline(always)]
            fn from_array(a: [$t; $n]) -> Self {
                // SAFETY: see above; `a` holds one register.
                Self(unsafe { $loadu(a.as_ptr()) })
            }
            #[inline(always)]
            fn cmp<const P: i32>(self, o: Self) -> $mask {
                // SAFETY: see above.
                $mask(unsafe { $cmp::<P>(self.0, o.0) })
            }
        }

        impl quad_lanes::Mask for $mask {
            #[inline(always)]
            fn any(self) -> bool {
                // SAFETY: see above.
                unsafe { $movemask(self.0) != 0 }
            }
            #[inline(always)]
            fn all(self) -> bool {
                // SAFETY: see above.
                unsafe { $movemask(self.0) == (1 << $n) - 1 }
            }
            #[inline(always)]
            fn test(self, i: usize) -> bool {
                // SAFETY: see above.
                unsafe { ($movemask(self.0) >> i) & 1 == 1 }
            }
        }

        impl core::ops::BitAnd for $mask {
            type Output = Self;
            #[inline(always)]
            fn bitand(self, o: Self) -> Self {
                // SAFETY: see above.
                Self(unsafe { $and(self.0, o.0) })
            }
        }

        impl core::ops::BitOr for $mask {
            type Output = Self;
            #[inline(always)]
            fn bitor(self, o: Self) -> Self {
                // SAFETY: see above.
                Self(unsafe { $or(self.0, o.0) })
            }
        }

        impl core::ops::Not for $mask {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                // SAFETY: see above.
                Self(unsafe { $xor(self.0, $set1(<$t>::from_bits($bits))) })
            }
        }

        avx_lane!(@op $name, Add, add, $add);
        avx_lane!(@op $name, Sub, sub, $sub);
        avx_lane!(@op $name, Mul, mul, $mul);
        avx_lane!(@op $name, Div, div, $div);

        impl core::ops::Neg for $name {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                // SAFETY: see above.
                Self(unsafe { $xor(self.0, $set1(-0.0)) })
            }
        }

        impl quad_lanes::Lane for $name {
            type Scalar = $t;
            type Mask = $mask;
            const LANES: usize = $n;

            #[inline(always)]
            fn splat(x: $t) -> Self {
                // SAFETY: see above.
                Self(unsafe { $set1(x) })
            }
            #[inline(always)]
            fn from_fn(f: impl FnMut(usize) -> $t) -> Self {
                Self::from_array(core::array::from_fn(f))
            }
            #[inline(always)]
            fn lane(self, i: usize) -> $t {
                self.to_array()[i]
            }
            #[inline(always)]
            fn abs(self) -> Self {
                // SAFETY: see above.
                Self(unsafe { $andnot($set1(-0.0), self.0) })
            }
            #[inline(always)]
            fn fsqrt(self) -> Self {
                // SAFETY: see above.
                Self(unsafe { $sqrt(self.0) })
            }
            shared_lane_ops!($n, $max, $min);
            #[inline(always)]
            fn lt(self, o: Self) -> $mask {
                self.cmp::<_CMP_LT_OQ>(o)
            }
            #[inline(always)]
            fn le(self, o: Self) -> $mask {
                self.cmp::<_CMP_LE_OQ>(o)
            }
            #[inline(always)]
            fn gt(self, o: Self) -> $mask {
                self.cmp::<_CMP_GT_OQ>(o)
            }
            #[inline(always)]
            fn ge(self, o: Self) -> $mask {
                self.cmp::<_CMP_GE_OQ>(o)
            }
            #[inline(always)]
            fn eq(self, o: Self) -> $mask {
                self.cmp::<_CMP_EQ_OQ>(o)
            }
            #[inline(always)]
            fn ne(self, o: Self) -> $mask {
                self.cmp::<_CMP_NEQ_UQ>(o)
            }
            #[inline(always)]
            fn is_finite(self) -> $mask {
                self.abs().lt(Self::splat(<$t>::INFINITY))
            }
            #[inline(always)]
            fn select(mask: $mask, if_true: Self, if_false: Self) -> Self {
                // SAFETY: see above.
                Self(unsafe { $blendv(if_false.0, if_true.0, mask.0) })
            }
        }
    };
    (@op $name:ident, $trait:ident, $method:ident, $intrinsic:ident) => {
        impl core::ops::$trait for $name {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                // SAFETY: see the module's docs: AVX2 was detected.
                Self(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    };
}

avx_lane!(
    F64x4,
    M64x4,
    __m256d,
    f64,
    4,
    0xFFFF_FFFF_FFFF_FFFF,
    set1 = _mm256_set1_pd,
    loadu = _mm256_loadu_pd,
    storeu = _mm256_storeu_pd,
    add = _mm256_add_pd,
    sub = _mm256_sub_pd,
    mul = _mm256_mul_pd,
    div = _mm256_div_pd,
    sqrt = _mm256_sqrt_pd,
    max = _mm256_max_pd,
    min = _mm256_min_pd,
    and = _mm256_and_pd,
    or = _mm256_or_pd,
    andnot = _mm256_andnot_pd,
    xor = _mm256_xor_pd,
    cmp = _mm256_cmp_pd,
    blendv = _mm256_blendv_pd,
    movemask = _mm256_movemask_pd
);

avx_lane!(
    F32x8,
    M32x8,
    __m256,
    f32,
    8,
    0xFFFF_FFFF,
    set1 = _mm256_set1_ps,
    loadu = _mm256_loadu_ps,
    storeu = _mm256_storeu_ps,
    add = _mm256_add_ps,
    sub = _mm256_sub_ps,
    mul = _mm256_mul_ps,
    div = _mm256_div_ps,
    sqrt = _mm256_sqrt_ps,
    max = _mm256_max_ps,
    min = _mm256_min_ps,
    and = _mm256_and_ps,
    or = _mm256_or_ps,
    andnot = _mm256_andnot_ps,
    xor = _mm256_xor_ps,
    cmp = _mm256_cmp_ps,
    blendv = _mm256_blendv_ps,
    movemask = _mm256_movemask_ps
);

kernel_entry!(Avx2, "avx2", "AVX2");
