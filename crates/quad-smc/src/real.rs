//! The float type the controller is generic over.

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
}

/// Above this magnitude (rad) the three-part reduction below loses accuracy
/// and libm's reduction is used instead; the controller's angles are far
/// smaller.
const F32_REDUCTION_LIMIT: f32 = 1.0e4;

/// sin and cos in f32 arithmetic only: Cody-Waite reduction by multiples of
/// π/2 with π/2 split in three parts, then the minimax polynomials of Cephes'
/// `sinf`/`cosf` on [−π/4, π/4] (about 1 ulp there). Absolute error below
/// 2e-7 for |x| ≤ 1e4 (tested against f64).
fn sincos_f32(x: f32) -> (f32, f32) {
    if x.is_nan() || x.abs() > F32_REDUCTION_LIMIT {
        // NaN, infinities and huge arguments: libm handles them exactly.
        return num_traits::Float::sin_cos(x);
    }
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
    let r = ((x - jf * PIO2_1) - jf * PIO2_2) - jf * PIO2_3;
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
        num_traits::Float::sin_cos(self)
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
    fn f32_sincos_handles_non_finite_and_huge_arguments() {
        assert!(f32::NAN.sincos().0.is_nan());
        assert!(f32::INFINITY.sincos().1.is_nan());
        let (s, c) = 1.0e6f32.sincos();
        assert!((f64::from(s) - f64::from(1.0e6f32).sin()).abs() < 1e-6);
        assert!((f64::from(c) - f64::from(1.0e6f32).cos()).abs() < 1e-6);
    }
}
