//! The float type every controller and the guidance are generic over, and
//! the few float operations they share.

use core::fmt::Debug;

/// A float the controller can run on: `f32` on a microcontroller, `f64` on
/// the host. One code path serves both.
pub trait Real:
    num_traits::Float + num_traits::FloatConst + Debug + Default + Send + Sync + 'static
{
    /// Converts an `f64` constant (a gain, a limit) to this type.
    fn lit(x: f64) -> Self;
    /// Converts to `f64` (for logs and tests).
    fn to_f64_lossy(self) -> f64;
    /// Sine and cosine, computed in this type's own precision. For `f32`
    /// this matters on a Cortex-M4F: libm's `sinf`/`cosf` evaluate their
    /// kernels in f64, which that FPU does in software (about 1200
    /// instructions a call against about 60 here; docs/embedded.md).
    fn sincos(self) -> (Self, Self);

    /// The larger of `self` and `other`, ignoring a NaN (C's `fmax`: NaN
    /// only when both are NaN). On ARM a compare and a select: there LLVM
    /// turns `max` (core's and num-traits') into a call to libm's `fmaxf`,
    /// about five times the cost on a Cortex-M4F. Elsewhere core's `max`,
    /// which is branch-free (`maxsd` on x86-64). The controller uses this
    /// instead of num-traits' (clippy's `disallowed-methods` in
    /// `clippy.toml` enforces it).
    #[inline(always)]
    fn fmax(self, other: Self) -> Self {
        if self > other || other.is_nan() {
            self
        } else {
            other
        }
    }

    /// The smaller of `self` and `other`, ignoring a NaN (C's `fmin`).
    /// See [`Real::fmax`].
    #[inline(always)]
    fn fmin(self, other: Self) -> Self {
        if self < other || other.is_nan() {
            self
        } else {
            other
        }
    }

    /// The square root, correctly rounded as IEEE 754 requires (so the same
    /// bits on every target). For `f32` on an ARM hard-float target this is
    /// the FPU's `vsqrt.f32`, one instruction; libm's `sqrtf`, which
    /// num-traits calls without std, is a software routine of about 70
    /// instructions there.
    #[inline(always)]
    #[allow(clippy::disallowed_methods)] // the one place it is meant
    fn fsqrt(self) -> Self {
        num_traits::Float::sqrt(self)
    }

    /// Arcsine, rad. For `f32` this is libm's `asinf` on every target: the
    /// function a microcontroller build calls, whereas a host build with
    /// `std` would call the platform's (glibc's differs in the last bit), so
    /// an `f32` controller gives the same bits on the host as on the MCU
    /// (the processor-in-the-loop parity, docs/embedded.md). `f64`: the
    /// platform's, as before.
    #[inline(always)]
    fn fasin(self) -> Self {
        num_traits::Float::asin(self)
    }

    /// Hyperbolic tangent; for `f32` libm's `tanhf` everywhere, as
    /// [`Real::fasin`].
    #[inline(always)]
    fn ftanh(self) -> Self {
        num_traits::Float::tanh(self)
    }

    /// Four-quadrant arctangent of `self / x`, rad; for `f32` libm's
    /// `atan2f` everywhere, as [`Real::fasin`].
    #[inline(always)]
    fn fatan2(self, x: Self) -> Self {
        num_traits::Float::atan2(self, x)
    }
}

/// Clamps `x` to `[-limit, limit]` (`limit ≥ 0`); NaN maps to `-limit`
/// (never returned for finite inputs, which is how the controllers call it).
/// Branch-free through [`Lane::fmax`](crate::Lane::fmax) and [`Lane::fmin`](crate::Lane::fmin), for a scalar
/// ([`Real::fmax`], [`Real::fmin`]) or per lane.
#[inline]
pub fn clip<L: crate::Lane>(x: L, limit: L) -> L {
    x.fmax(-limit).fmin(limit)
}

impl Real for f32 {
    #[inline(always)]
    fn lit(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64_lossy(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn sincos(self) -> (Self, Self) {
        sincos_f32(self)
    }
    #[inline(always)]
    fn fasin(self) -> Self {
        libm::asinf(self)
    }
    #[inline(always)]
    fn ftanh(self) -> Self {
        libm::tanhf(self)
    }
    #[inline(always)]
    fn fatan2(self, x: Self) -> Self {
        libm::atan2f(self, x)
    }
    #[cfg(not(target_arch = "arm"))]
    #[inline(always)]
    fn fmax(self, other: Self) -> Self {
        f32::max(self, other)
    }
    #[cfg(not(target_arch = "arm"))]
    #[inline(always)]
    fn fmin(self, other: Self) -> Self {
        f32::min(self, other)
    }
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    #[inline(always)]
    #[allow(unsafe_code)] // one FPU instruction; see the SAFETY note
    fn fsqrt(self) -> Self {
        let root: u32;
        // NOTE: through core registers and a clobbered s0, because Rust
        // accepts an `sreg` operand only with the double-precision `vfp2`
        // feature, which single-precision FPUs (the M4F's vfp4d16sp) lack.
        // SAFETY: moves a value into s0 (declared clobbered), takes its
        // root and moves it out: registers only, no memory, no stack, no
        // flags (vsqrt sets FPSCR's cumulative exception bits only, as every
        // float operation does). Every eabihf target has a VFP unit.
        unsafe {
            core::arch::asm!(
                "vmov s0, {x}",
                "vsqrt.f32 s0, s0",
                "vmov {root}, s0",
                x = in(reg) self.to_bits(),
                root = lateout(reg) root,
                out("s0") _,
                options(pure, nomem, nostack, preserves_flags),
            );
        }
        f32::from_bits(root)
    }
}

/// Above this magnitude (rad) the three-part f32 reduction below loses
/// accuracy and the argument is reduced in f64 instead. The controller's
/// angles are far smaller.
const F32_REDUCTION_LIMIT: f32 = 1.0e4;

/// Above this magnitude (rad) even the f64 reduction is not accurate: an f32
/// this large has an ulp of 64 rad or more, so its angle means nothing.
const F64_REDUCTION_LIMIT: f32 = 1.0e9;

/// sin and cos in f32 arithmetic: Cody-Waite reduction by multiples of π/2,
/// then the minimax polynomials of Cephes' `sinf`/`cosf` on [−π/4, π/4]
/// (about 1 ulp there). Absolute error below 2e-7 for |x| ≤ 1e9 (tested
/// against f64); beyond that the results are finite and within [−1, 1] but
/// not accurate. NaN and infinities give NaN. libm is not called: its
/// Payne-Hanek reduction and kernels would cost 7 KB of a microcontroller's
/// flash, for arguments no attitude has.
fn sincos_f32(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    let (r, j) = if x.abs() <= F32_REDUCTION_LIMIT {
        reduce_f32(x)
    } else {
        reduce_f64(x)
    };
    let z = r * r;
    let s = r + r * z * (-1.666_665_5e-1 + z * (8.332_161e-3 + z * -1.951_529_6e-4));
    let c = 1.0 - 0.5 * z + z * z * (4.166_664_6e-2 + z * (-1.388_731_6e-3 + z * 2.443_315_7e-5));
    match j & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `x = j π/2 + r` with |r| ≤ π/4 (a hair more from rounding), for
/// |x| ≤ [`F32_REDUCTION_LIMIT`]: π/2 in three f32 parts, the first with 8
/// significant bits so that `j · PIO2_1` is exact.
fn reduce_f32(x: f32) -> (f32, i32) {
    const PIO2_1: f32 = 1.570_312_5;
    const PIO2_2: f32 = 4.837_513e-4;
    const PIO2_3: f32 = 7.549_79e-8;
    let y = x * core::f32::consts::FRAC_2_PI;
    // Round to nearest; |y| ≤ 6.4e3, so the cast is exact and safe.
    let j = if y >= 0.0 {
        (y + 0.5) as i32
    } else {
        (y - 0.5) as i32
    };
    let jf = j as f32;
    (((x - jf * PIO2_1) - jf * PIO2_2) - jf * PIO2_3, j)
}

/// [`reduce_f32`] in f64 for larger |x|: fdlibm's π/2 in three parts of 33
/// bits (`j · PIO2_1` is exact for |j| < 2^20 and off by an f64 rounding,
/// 1e-7 rad at most, up to [`F64_REDUCTION_LIMIT`]). Arguments beyond that
/// limit are taken at the limit, and `r` is clamped to [−π/4, π/4] against
/// rounding, so the polynomials stay bounded.
fn reduce_f64(x: f32) -> (f32, i32) {
    const PIO2_1: f64 = 1.570_796_326_734_125_6;
    const PIO2_2: f64 = 6.077_100_506_303_966e-11;
    const PIO2_3: f64 = 2.022_266_248_711_166_5e-21;
    let x = f64::from(x.fmax(-F64_REDUCTION_LIMIT).fmin(F64_REDUCTION_LIMIT));
    let y = x * core::f64::consts::FRAC_2_PI;
    // |y| < 6.4e8 fits an i32.
    let j = if y >= 0.0 {
        (y + 0.5) as i32
    } else {
        (y - 0.5) as i32
    };
    let jd = f64::from(j);
    let r = ((x - jd * PIO2_1) - jd * PIO2_2) - jd * PIO2_3;
    let quarter = core::f32::consts::FRAC_PI_4;
    #[allow(clippy::cast_possible_truncation)]
    let r = (r as f32).fmax(-quarter).fmin(quarter);
    (r, j)
}

/// The coefficients of fdlibm's `__kernel_sin` (`S1..S6`) and
/// `__kernel_cos` (`C1..C6`), as in musl: [`sincos_f64`]'s, and the lanes'
/// (`simd.rs`), which must compute the same bits.
pub(crate) mod kernel {
    pub(crate) const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    pub(crate) const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    pub(crate) const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    pub(crate) const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    pub(crate) const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    pub(crate) const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    pub(crate) const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    pub(crate) const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    pub(crate) const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    pub(crate) const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    pub(crate) const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    pub(crate) const C6: f64 = -1.135_964_755_778_819_482_65e-11;
}

/// sin and cos in f64. On [−π/4, π/4], where the controller's roll and
/// pitch live, the kernels of fdlibm (`__kernel_sin`, `__kernel_cos`, as in
/// musl; error below 1 ulp) with no range reduction: about a third of the
/// platform's `sincos`, which the closed loop calls twice per inner update.
/// Outside, the platform's (or libm's) `sin_cos`.
fn sincos_f64(x: f64) -> (f64, f64) {
    if x.abs() > core::f64::consts::FRAC_PI_4 || x.is_nan() {
        #[allow(clippy::disallowed_methods)] // the reduction is the platform's
        return num_traits::Float::sin_cos(x);
    }
    use kernel::{C1, C2, C3, C4, C5, C6, S1, S2, S3, S4, S5, S6};
    let z = x * x;
    let w = z * z;
    // __kernel_sin(x, 0, 0).
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let sin = x + z * x * (S1 + z * r);
    // __kernel_cos(x, 0).
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus_hz = 1.0 - hz;
    let cos = one_minus_hz + (((1.0 - one_minus_hz) - hz) + z * r);
    (sin, cos)
}

impl Real for f64 {
    #[inline(always)]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64_lossy(self) -> f64 {
        self
    }
    #[inline]
    fn sincos(self) -> (Self, Self) {
        sincos_f64(self)
    }
    #[cfg(not(target_arch = "arm"))]
    #[inline(always)]
    fn fmax(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[cfg(not(target_arch = "arm"))]
    #[inline(always)]
    fn fmin(self, other: Self) -> Self {
        f64::min(self, other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_sincos_is_within_2e7_of_f64_up_to_1e4() {
        let mut worst = 0.0f64;
        for i in -200_000..=200_000 {
            let x = i as f32 * 0.05; // [-1e4, 1e4]
            let (s, c) = x.sincos();
            let (s64, c64) = f64::from(x).sin_cos();
            worst = worst
                .max((f64::from(s) - s64).abs())
                .max((f64::from(c) - c64).abs());
        }
        assert!(worst < 2e-7, "worst error {worst}");
        // Small angles, where the controller lives, to a relative 1 ulp or so.
        for i in 1..10_000 {
            let x = i as f32 * 1e-4;
            let (s, _) = x.sincos();
            let rel = (f64::from(s) - f64::from(x).sin()).abs() / f64::from(x).sin();
            assert!(rel < 2.5e-7, "x = {x}: relative error {rel}");
        }
        assert_eq!(0.0f32.sincos(), (0.0, 1.0));
    }

    #[test]
    fn f64_sincos_is_within_1_ulp_of_the_platform() {
        // Through the kernel (|x| <= pi/4) and the fallback beyond.
        let ulp = |v: f64| f64::from_bits(v.abs().to_bits() + 1) - v.abs();
        for i in -200_000..=200_000 {
            let x = i as f64 * 4e-6 * core::f64::consts::PI; // [-0.8 pi, 0.8 pi]
            let (s, c) = x.sincos();
            let (s_ref, c_ref) = (x.sin(), x.cos());
            assert!(
                (s - s_ref).abs() <= ulp(s_ref),
                "sin({x}) = {s}, platform {s_ref}"
            );
            assert!(
                (c - c_ref).abs() <= ulp(c_ref),
                "cos({x}) = {c}, platform {c_ref}"
            );
        }
        assert_eq!(0.0f64.sincos(), (0.0, 1.0));
        assert!(f64::NAN.sincos().0.is_nan() && f64::INFINITY.sincos().1.is_nan());
    }

    #[test]
    fn fmax_and_fmin_ignore_nan_like_c() {
        assert_eq!(1.0f32.fmax(2.0), 2.0);
        assert_eq!(2.0f64.fmax(1.0), 2.0);
        assert_eq!(1.0f32.fmin(2.0), 1.0);
        assert_eq!(f32::NAN.fmax(3.0), 3.0);
        assert_eq!(3.0f64.fmax(f64::NAN), 3.0);
        assert_eq!(f64::NAN.fmin(-3.0), -3.0);
        assert_eq!((-3.0f32).fmin(f32::NAN), -3.0);
        assert!(f32::NAN.fmax(f32::NAN).is_nan());
        assert_eq!(f64::NEG_INFINITY.fmax(-1e300), -1e300);
    }

    #[test]
    fn fsqrt_is_correctly_rounded() {
        for i in 0..100_000u32 {
            let x = i as f32 * 0.37 + 1e-3;
            // The f64 root of an f32, rounded to f32, is the correctly
            // rounded f32 root (f64 has more than 2 × 24 + 2 bits).
            assert_eq!(x.fsqrt(), (f64::from(x).sqrt()) as f32, "x = {x}");
        }
        assert!((-1.0f32).fsqrt().is_nan());
        assert_eq!(0.0f64.fsqrt(), 0.0);
    }

    #[test]
    fn f32_sincos_is_within_2e7_of_f64_from_1e4_to_1e9() {
        let mut worst = 0.0f64;
        // Geometric steps through the f64-reduced range, both signs.
        let mut x = 1.0e4f32;
        while x <= 1.0e9 {
            for x in [x, -x, x.next_up()] {
                let (s, c) = x.sincos();
                let (s64, c64) = f64::from(x).sin_cos();
                worst = worst
                    .max((f64::from(s) - s64).abs())
                    .max((f64::from(c) - c64).abs());
            }
            x *= 1.000_37;
        }
        assert!(worst < 2e-7, "worst error {worst}");
    }

    #[test]
    fn f32_sincos_is_nan_for_non_finite_and_bounded_for_huge_arguments() {
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            let (s, c) = x.sincos();
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
        for x in [1.0e10f32, -3.0e20, f32::MAX, f32::MIN] {
            let (s, c) = x.sincos();
            assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "{x}: {s} {c}");
            assert!((s * s + c * c - 1.0).abs() < 1e-6, "{x}");
        }
    }
}
