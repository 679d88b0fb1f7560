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
}
