//! The AVX-512F kernel: lane types of 8 `f64` and 16 `f32` over
//! `core::arch`'s 512-bit registers (masks in `k` registers), and the block
//! loop compiled for AVX-512F; as [`super::avx2`], without FMA.
//!
//! Built with the `avx512` feature (the intrinsics are stable since Rust
//! 1.89). Soundness as for AVX2: the types are private to
//! [`crate::batch`], and blocks of them are built only for an [`Avx512`]
//! token, which exists only after `is_x86_feature_detected!("avx512f")`.

#![allow(unsafe_code)]
// NOTE: the AVX-512 intrinsics are newer than the workspace's
// rust-version; this module is behind the `avx512` feature for that reason.
#![allow(clippy::incompatible_msrv)]

use core::arch::x86_64::*;

use super::block::{self, Block};
use crate::lanes::PlantLane;
use crate::{Environment, Params, State};

/// Proof that the CPU has AVX-512F: made only by [`Avx512::detect`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Avx512(());

impl Avx512 {
    /// The token, when the CPU has AVX-512F.
    pub(super) fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx512f").then_some(Self(()))
    }
}

/// A comparison of `N` lanes: bit `i` is lane `i`'s truth value (a `k`
/// register's value).
#[derive(Clone, Copy, Debug)]
pub(super) struct KMask<const N: u32>(u16);

impl<const N: u32> KMask<N> {
    const ALL: u16 = ((1u32 << N) - 1) as u16;
}

impl<const N: u32> quad_lanes::Mask for KMask<N> {
    #[inline(always)]
    fn any(self) -> bool {
        self.0 != 0
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.0 == Self::ALL
    }
    #[inline(always)]
    fn test(self, i: usize) -> bool {
        (self.0 >> i) & 1 == 1
    }
}

impl<const N: u32> core::ops::BitAnd for KMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        Self(self.0 & o.0)
    }
}

impl<const N: u32> core::ops::BitOr for KMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        Self(self.0 | o.0)
    }
}

impl<const N: u32> core::ops::Not for KMask<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self(!self.0 & Self::ALL)
    }
}

macro_rules! avx512_lane {
    (
        $name:ident, $reg:ty, $t:ty, $n:literal, $k:ty,
        set1 = $set1:ident, loadu = $loadu:ident, storeu = $storeu:ident,
        add = $add:ident, sub = $sub:ident, mul = $mul:ident, div = $div:ident,
        sqrt = $sqrt:ident, max = $max:ident, min = $min:ident, abs = $abs:ident,
        cmp = $cmp:ident, blend = $blend:ident,
        to_int = $to_int:ident, from_int = $from_int:ident, sign = $sign:expr
    ) => {
        #[doc = concat!($n, " lanes of `", stringify!($t), "` in one AVX-512 register.")]
        #[derive(Clone, Copy, Debug)]
        #[repr(transparent)]
        pub(super) struct $name($reg);

        // SAFETY (every `unsafe` block below): the block executes AVX-512F
        // instructions on registers and, for loads and stores, on local
        // arrays of exactly one register's size; a value of this type
        // exists only on a CPU with AVX-512F (the module's docs).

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
            fn cmp<const P: i32>(self, o: Self) -> KMask<$n> {
                // SAFETY: see above.
                KMask(u16::from(unsafe { $cmp::<P>(self.0, o.0) }))
            }
        }

        avx512_lane!(@op $name, Add, add, $add);
        avx512_lane!(@op $name, Sub, sub, $sub);
        avx512_lane!(@op $name, Mul, mul, $mul);
        avx512_lane!(@op $name, Div, div, $div);

        impl core::ops::Neg for $name {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                // SAFETY: see above (an integer xor of the sign bits:
                // `_mm512_xor_pd` would need AVX-512DQ).
                Self(unsafe { $from_int(_mm512_xor_si512($to_int(self.0), $sign)) })
            }
        }

        impl quad_lanes::Lane for $name {
            type Scalar = $t;
            type Mask = KMask<$n>;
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
                Self(unsafe { $abs(self.0) })
            }
            #[inline(always)]
            fn fsqrt(self) -> Self {
                // SAFETY: see above.
                Self(unsafe { $sqrt(self.0) })
            }
            shared_lane_ops!($n, $max, $min);
            #[inline(always)]
            fn lt(self, o: Self) -> KMask<$n> {
                self.cmp::<_CMP_LT_OQ>(o)
            }
            #[inline(always)]
            fn le(self, o: Self) -> KMask<$n> {
                self.cmp::<_CMP_LE_OQ>(o)
            }
            #[inline(always)]
            fn gt(self, o: Self) -> KMask<$n> {
                self.cmp::<_CMP_GT_OQ>(o)
            }
            #[inline(always)]
            fn ge(self, o: Self) -> KMask<$n> {
                self.cmp::<_CMP_GE_OQ>(o)
            }
            #[inline(always)]
            fn eq(self, o: Self) -> KMask<$n> {
                self.cmp::<_CMP_EQ_OQ>(o)
            }
            #[inline(always)]
            fn ne(self, o: Self) -> KMask<$n> {
                self.cmp::<_CMP_NEQ_UQ>(o)
            }
            #[inline(always)]
            fn is_finite(self) -> KMask<$n> {
                self.abs().lt(Self::splat(<$t>::INFINITY))
            }
            #[inline(always)]
            fn select(mask: KMask<$n>, if_true: Self, if_false: Self) -> Self {
                // SAFETY: see above. The mask's bits above lane N are zero.
                Self(unsafe { $blend(mask.0 as $k, if_false.0, if_true.0) })
            }
        }
    };
    (@op $name:ident, $trait:ident, $method:ident, $intrinsic:ident) => {
        impl core::ops::$trait for $name {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                // SAFETY: see the module's docs: AVX-512F was detected.
                Self(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    };
}

avx512_lane!(
    F64x8,
    __m512d,
    f64,
    8,
    __mmask8,
    set1 = _mm512_set1_pd,
    loadu = _mm512_loadu_pd,
    storeu = _mm512_storeu_pd,
    add = _mm512_add_pd,
    sub = _mm512_sub_pd,
    mul = _mm512_mul_pd,
    div = _mm512_div_pd,
    sqrt = _mm512_sqrt_pd,
    max = _mm512_max_pd,
    min = _mm512_min_pd,
    abs = _mm512_abs_pd,
    cmp = _mm512_cmp_pd_mask,
    blend = _mm512_mask_blend_pd,
    to_int = _mm512_castpd_si512,
    from_int = _mm512_castsi512_pd,
    sign = _mm512_set1_epi64(i64::MIN)
);

avx512_lane!(
    F32x16,
    __m512,
    f32,
    16,
    __mmask16,
    set1 = _mm512_set1_ps,
    loadu = _mm512_loadu_ps,
    storeu = _mm512_storeu_ps,
    add = _mm512_add_ps,
    sub = _mm512_sub_ps,
    mul = _mm512_mul_ps,
    div = _mm512_div_ps,
    sqrt = _mm512_sqrt_ps,
    max = _mm512_max_ps,
    min = _mm512_min_ps,
    abs = _mm512_abs_ps,
    cmp = _mm512_cmp_ps_mask,
    blend = _mm512_mask_blend_ps,
    to_int = _mm512_castps_si512,
    from_int = _mm512_castsi512_ps,
    sign = _mm512_set1_epi32(i32::MIN)
);

kernel_entry!(Avx512, "avx512f", "AVX-512F");
