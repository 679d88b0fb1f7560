//! [`Lane`] for the `wide` crate's SIMD vectors (the `simd` feature):
//! `f64x4`, `f64x8`, `f32x8`, `f32x16`. A vector is its own mask (every bit
//! of a true lane set).
//!
//! Arithmetic, `fsqrt`, `fmax`, `fmin`, comparisons and `select` are the
//! IEEE operations lane by lane, so they give the bits of the scalar ones.
//! `sincos` is [`Real::sincos`]'s own kernels written over lanes (fdlibm's for
//! `f64` on [−π/4, π/4], the Cody-Waite reduction and Cephes polynomials for
//! `f32` up to 1e4 rad), with the scalar function lane by lane beyond: the
//! same bits as the scalar everywhere. `fasin`, `fatan2` and `ftanh` are
//! `wide`'s kernels: they differ from the scalar ones (libm's for `f32`, the
//! platform's for `f64`) by the bounds the tests below measure and hold: at
//! most 2 ulp for asin, 2 (f64) and 3 (f32) for atan2, 4 and 3 for tanh.

use crate::{Lane, Mask, Real};

pub use wide::{f32x8, f32x16, f64x4, f64x8};

/// Rounding that the `f32` reduction needs (not part of [`Lane`]).
trait Rounding {
    fn trunc(self) -> Self;
    fn floor(self) -> Self;
}

macro_rules! simd_lane {
    ($v:ident, $t:ty, $n:literal, $sincos:ident) => {
        impl Mask for $v {
            #[inline(always)]
            fn any(self) -> bool {
                $v::any(self)
            }
            #[inline(always)]
            fn all(self) -> bool {
                $v::all(self)
            }
            #[inline(always)]
            fn test(self, i: usize) -> bool {
                (self.to_bitmask() >> i) & 1 == 1
            }
        }

        impl Rounding for $v {
            #[inline(always)]
            fn trunc(self) -> Self {
                $v::trunc(self)
            }
            #[inline(always)]
            fn floor(self) -> Self {
                $v::floor(self)
            }
        }

        impl Lane for $v {
            type Scalar = $t;
            type Mask = $v;
            const LANES: usize = $n;

            #[inline(always)]
            fn splat(x: $t) -> Self {
                $v::splat(x)
            }
            #[inline(always)]
            fn from_fn(f: impl FnMut(usize) -> $t) -> Self {
                $v::new(core::array::from_fn(f))
            }
            #[inline(always)]
            fn lane(self, i: usize) -> $t {
                self.to_array()[i]
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $v::abs(self)
            }
            #[inline(always)]
            fn fsqrt(self) -> Self {
                $v::sqrt(self)
            }
            #[inline(always)]
            fn fmax(self, other: Self) -> Self {
                $v::max(self, other)
            }
            #[inline(always)]
            fn fmin(self, other: Self) -> Self {
                $v::min(self, other)
            }
            #[inline(always)]
            fn sincos(self) -> (Self, Self) {
                $sincos(self)
            }
            #[inline(always)]
            fn fasin(self) -> Self {
                $v::asin(self)
            }
            #[inline(always)]
            fn fatan2(self, x: Self) -> Self {
                $v::atan2(self, x)
            }
            #[inline(always)]
            fn ftanh(self) -> Self {
                $v::tanh(self)
            }
            #[inline(always)]
            fn lt(self, other: Self) -> $v {
                self.simd_lt(other)
            }
            #[inline(always)]
            fn le(self, other: Self) -> $v {
                self.simd_le(other)
            }
            #[inline(always)]
            fn gt(self, other: Self) -> $v {
                self.simd_gt(other)
            }
            #[inline(always)]
            fn ge(self, other: Self) -> $v {
                self.simd_ge(other)
            }
            #[inline(always)]
            fn eq(self, other: Self) -> $v {
                self.simd_eq(other)
            }
            #[inline(always)]
            fn ne(self, other: Self) -> $v {
                self.simd_ne(other)
            }
            #[inline(always)]
            fn is_finite(self) -> $v {
                $v::is_finite(self)
            }
            #[inline(always)]
            fn select(mask: $v, if_true: Self, if_false: Self) -> Self {
                mask.select(if_true, if_false)
            }
        }
    };
}

simd_lane!(f64x4, f64, 4, sincos_f64);
simd_lane!(f64x8, f64, 8, sincos_f64);
simd_lane!(f32x8, f32, 8, sincos_f32);
simd_lane!(f32x16, f32, 16, sincos_f32);

/// The lanes of `x` outside `inside`, replaced by the scalar [`Real::sincos`]
/// (a rare path: a lane beyond the kernels' range).
#[inline(never)]
fn scalar_beyond<L: Lane>(x: L, inside: L::Mask, sin: L, cos: L) -> (L, L) {
    let mut s = [<L::Scalar as Real>::lit(0.0); 16];
    let mut c = [<L::Scalar as Real>::lit(0.0); 16];
    for i in 0..L::LANES {
        (s[i], c[i]) = if inside.test(i) {
            (sin.lane(i), cos.lane(i))
        } else {
            Real::sincos(x.lane(i))
        };
    }
    (L::from_fn(|i| s[i]), L::from_fn(|i| c[i]))
}

/// `sincos_f64` of real.rs over lanes: fdlibm's `__kernel_sin` and
/// `__kernel_cos` where |x| ≤ π/4 (the same operations in the same order,
/// so the same bits), the scalar function beyond.
#[inline(always)]
fn sincos_f64<L: Lane<Scalar = f64>>(x: L) -> (L, L) {
    use crate::real::kernel::{C1, C2, C3, C4, C5, C6, S1, S2, S3, S4, S5, S6};
    let k = L::splat;
    let z = x * x;
    let w = z * z;
    let r = k(S2) + z * (k(S3) + z * k(S4)) + z * w * (k(S5) + z * k(S6));
    let sin = x + z * x * (k(S1) + z * r);
    let r = z * (k(C1) + z * (k(C2) + z * k(C3))) + w * w * (k(C4) + z * (k(C5) + z * k(C6)));
    let hz = k(0.5) * z;
    let one_minus_hz = k(1.0) - hz;
    let cos = one_minus_hz + (((k(1.0) - one_minus_hz) - hz) + z * r);
    let inside = x.abs().le(k(core::f64::consts::FRAC_PI_4));
    if inside.all() {
        (sin, cos)
    } else {
        scalar_beyond(x, inside, sin, cos)
    }
}

/// `sincos_f32` of real.rs over lanes: its Cody-Waite reduction by π/2 in
/// three parts and Cephes' polynomials, the quadrant chosen by `select`,
/// where |x| ≤ 1e4 (the same operations, so the same bits), the scalar
/// function beyond and for non-finite lanes.
#[inline(always)]
fn sincos_f32<L: Lane<Scalar = f32> + Rounding>(x: L) -> (L, L) {
    const PIO2_1: f32 = 1.570_312_5;
    const PIO2_2: f32 = 4.837_513e-4;
    const PIO2_3: f32 = 7.549_79e-8;
    let k = L::splat;
    let y = x * k(core::f32::consts::FRAC_2_PI);
    // `(y ± 0.5) as i32` of the scalar code: a truncation, exact here.
    let j = L::select(y.ge(k(0.0)), (y + k(0.5)).trunc(), (y - k(0.5)).trunc());
    let r = ((x - j * k(PIO2_1)) - j * k(PIO2_2)) - j * k(PIO2_3);
    let z = r * r;
    let s = r + r * z * (k(-1.666_665_5e-1) + z * (k(8.332_161e-3) + z * k(-1.951_529_6e-4)));
    let c = k(1.0) - k(0.5) * z
        + z * z * (k(4.166_664_6e-2) + z * (k(-1.388_731_6e-3) + z * k(2.443_315_7e-5)));
    // j & 3, exactly, for |j| ≤ 6.4e3.
    let quadrant = j - k(4.0) * (j * k(0.25)).floor();
    let (q0, q1, q2) = (
        quadrant.eq(k(0.0)),
        quadrant.eq(k(1.0)),
        quadrant.eq(k(2.0)),
    );
    let sin = L::select(q0, s, L::select(q1, c, L::select(q2, -s, -c)));
    let cos = L::select(q0, c, L::select(q1, -s, L::select(q2, -c, s)));
    let inside = x.abs().le(k(1.0e4));
    if inside.all() {
        (sin, cos)
    } else {
        scalar_beyond(x, inside, sin, cos)
    }
}

#[cfg(test)]
mod tests {
    //! The SIMD lanes against the scalar [`Real`] operations: bit for bit
    //! where the kernels are the same, within a stated number of units in
    //! the last place (ulp) where they are `wide`'s.

    use super::*;

    /// A block's on-demand operations compute both sides (both tests) and
    /// select (and) per lane.
    #[test]
    fn block_on_demand_operations_select_per_lane() {
        use core::cell::Cell;
        let x = f64x4::from_fn(|i| i as f64);
        let mask = x.gt(f64x4::splat(1.5));
        let calls = Cell::new(0);
        let side = |v: f64x4| {
            calls.set(calls.get() + 1);
            v
        };
        let got = f64x4::select_with(mask, || side(x), || side(-x));
        let (a, b) = f64x4::select_pair_with(mask, || (side(x), x), || (side(-x), -x));
        let m = mask.and_with(|| {
            calls.set(calls.get() + 1);
            x.lt(f64x4::splat(2.5))
        });
        assert_eq!(calls.get(), 5);
        for i in 0..4 {
            let want = if i > 1 { i as f64 } else { -(i as f64) };
            assert_eq!((got.lane(i), a.lane(i), b.lane(i)), (want, want, want));
            assert_eq!(m.test(i), i == 2);
        }
    }

    /// Distance in ulps between two floats of the same sign (0 when equal).
    fn ulps_f64(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        let key = |x: f64| {
            let bits = x.to_bits() as i64;
            if bits < 0 { i64::MIN - bits } else { bits }
        };
        key(a).abs_diff(key(b))
    }

    fn ulps_f32(a: f32, b: f32) -> u64 {
        if a == b {
            return 0;
        }
        let key = |x: f32| {
            let bits = x.to_bits() as i32;
            i64::from(if bits < 0 { i32::MIN - bits } else { bits })
        };
        key(a).abs_diff(key(b))
    }

    /// The worst ulp distance and absolute error of `lanes` against `scalar`
    /// over `xs`, in chunks of `L::LANES`.
    fn worst<L: Lane>(
        xs: &[L::Scalar],
        lanes: impl Fn(L) -> L,
        scalar: impl Fn(L::Scalar) -> L::Scalar,
        ulps: impl Fn(L::Scalar, L::Scalar) -> u64,
    ) -> (u64, f64) {
        let (mut u, mut e) = (0u64, 0.0f64);
        for chunk in xs.chunks_exact(L::LANES) {
            let got = lanes(L::from_fn(|i| chunk[i]));
            for (i, &x) in chunk.iter().enumerate() {
                let (g, want) = (got.lane(i), scalar(x));
                u = u.max(ulps(g, want));
                e = e.max((g.to_f64_lossy() - want.to_f64_lossy()).abs());
            }
        }
        (u, e)
    }

    fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    }

    #[test]
    fn sincos_is_the_scalar_bit_for_bit() {
        // Inside the kernels' range, beyond it (lane by lane), and
        // non-finite lanes.
        let mut xs = grid(-20.0, 20.0, 400_000);
        xs.extend([
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            0.0,
            -0.0,
            3e5,
            -1e12,
            1e-300,
        ]);
        while xs.len() % 16 != 0 {
            xs.push(0.25);
        }
        let (u, _) = worst::<f64x4>(&xs, |l| l.sincos().0, |x| Real::sincos(x).0, ulps_f64);
        assert_eq!(u, 0, "f64x4 sin");
        let (u, _) = worst::<f64x4>(&xs, |l| l.sincos().1, |x| Real::sincos(x).1, ulps_f64);
        assert_eq!(u, 0, "f64x4 cos");
        let (u, _) = worst::<f64x8>(
            &xs,
            |l| l.sincos().0 + l.sincos().1,
            |x| Real::sincos(x).0 + Real::sincos(x).1,
            ulps_f64,
        );
        assert_eq!(u, 0, "f64x8");
        let xf: Vec<f32> = xs
            .iter()
            .map(|&x| x as f32)
            .chain([1.5e4, -2e9, 6.4e3, -6.4e3])
            .collect();
        let xf = &xf[..xf.len() / 16 * 16];
        let (u, _) = worst::<f32x8>(xf, |l| l.sincos().0, |x| Real::sincos(x).0, ulps_f32);
        assert_eq!(u, 0, "f32x8 sin");
        let (u, _) = worst::<f32x16>(xf, |l| l.sincos().1, |x| Real::sincos(x).1, ulps_f32);
        assert_eq!(u, 0, "f32x16 cos");
    }

    /// `wide`'s asin, atan2 and tanh against the scalar ones, over the
    /// ranges the controllers use them on (asin of a tilt demand in [−1, 1],
    /// atan2 of a heading, tanh of a sliding variable over a boundary
    /// layer). The bounds are the measured worst cases, rounded up: the test
    /// fails if a kernel gets worse.
    #[test]
    fn asin_atan2_tanh_are_within_the_stated_ulps() {
        let xs = grid(-1.0, 1.0, 200_000);
        let xf: Vec<f32> = xs.iter().map(|&x| x as f32).collect();
        let (u, e) = worst::<f64x4>(&xs, |l| l.fasin(), Real::fasin, ulps_f64);
        report("asin f64", u, e, ASIN_F64_ULPS);
        let (u, e) = worst::<f32x8>(&xf, |l| l.fasin(), Real::fasin, ulps_f32);
        report("asin f32", u, e, ASIN_F32_ULPS);

        // atan2(sin a, cos a) around the circle, radius 1e-3 to 1e3.
        let angles = grid(
            -0.9999 * core::f64::consts::PI,
            0.9999 * core::f64::consts::PI,
            100_000,
        );
        for radius in [1e-3, 1.0, 1e3] {
            let ys: Vec<f64> = angles.iter().map(|a| radius * a.sin()).collect();
            let xs: Vec<f64> = angles.iter().map(|a| radius * a.cos()).collect();
            let (mut u, mut e) = (0, 0.0f64);
            let (mut uf, mut ef) = (0, 0.0f64);
            for (yc, xc) in ys.chunks_exact(8).zip(xs.chunks_exact(8)) {
                let got = f64x8::from_fn(|i| yc[i]).fatan2(f64x8::from_fn(|i| xc[i]));
                let gotf =
                    f32x8::from_fn(|i| yc[i] as f32).fatan2(f32x8::from_fn(|i| xc[i] as f32));
                for i in 0..8 {
                    let want = Real::fatan2(yc[i], xc[i]);
                    u = u.max(ulps_f64(got.lane(i), want));
                    e = e.max((got.lane(i) - want).abs());
                    let wantf = Real::fatan2(yc[i] as f32, xc[i] as f32);
                    uf = uf.max(ulps_f32(gotf.lane(i), wantf));
                    ef = ef.max(f64::from(gotf.lane(i) - wantf).abs());
                }
            }
            report("atan2 f64", u, e, ATAN2_F64_ULPS);
            report("atan2 f32", uf, ef, ATAN2_F32_ULPS);
        }

        let ts = grid(-25.0, 25.0, 400_000);
        let tf: Vec<f32> = ts.iter().map(|&x| x as f32).collect();
        let (u, e) = worst::<f64x4>(&ts, |l| l.ftanh(), Real::ftanh, ulps_f64);
        report("tanh f64", u, e, TANH_F64_ULPS);
        let (u, e) = worst::<f32x16>(&tf, |l| l.ftanh(), Real::ftanh, ulps_f32);
        report("tanh f32", u, e, TANH_F32_ULPS);
    }

    /// Measured on x86-64 (baseline build, glibc's f64 functions, 2026-12):
    /// asin 2.2e-16 (f64) and 1.2e-7 (f32) absolute, atan2 4.4e-16 and
    /// 4.8e-7, tanh 2.2e-16 and 1.2e-7.
    const ASIN_F64_ULPS: u64 = 2;
    const ASIN_F32_ULPS: u64 = 2;
    const ATAN2_F64_ULPS: u64 = 2;
    const ATAN2_F32_ULPS: u64 = 3;
    const TANH_F64_ULPS: u64 = 4;
    const TANH_F32_ULPS: u64 = 3;

    fn report(what: &str, ulps: u64, abs: f64, bound: u64) {
        println!("{what}: worst {ulps} ulp, {abs:.3e} absolute (bound {bound} ulp)");
        assert!(ulps <= bound, "{what}: {ulps} ulp > {bound}");
    }
}
