//! The batched plant with run-time CPU dispatch (the `batch` feature):
//! [`Fleet`] steps many vehicles in SIMD blocks with the widest kernel the
//! CPU has ([`Kernel`]: AVX-512F, AVX2, or the build's baseline SIMD, SSE2
//! on x86-64 and NEON on aarch64), chosen once at run time: the workspace
//! builds for the baseline, and no `RUSTFLAGS` are needed.

/// The [`Lane`](quad_lanes::Lane) operations whose bodies the AVX kernels
/// share, inside each kernel's `impl Lane`: `fmax` and `fmin` by the
/// kernel's `$max` and `$min` intrinsics with [`quad_lanes::Real::fmax`]'s
/// NaN rule (`vmaxp` gives its second operand unless the first is larger,
/// so a NaN `other` is replaced by `self`), and the transcendentals lane by
/// lane with the scalar functions (the same bits; the plant calls none of
/// them) over `$n` lanes.
macro_rules! shared_lane_ops {
    ($n:expr, $max:ident, $min:ident) => {
        #[inline(always)]
        fn fmax(self, other: Self) -> Self {
            // SAFETY: the kernel's intrinsics, as its other operations.
            let max = Self(unsafe { $max(self.0, other.0) });
            Self::select(other.ne(other), self, max)
        }
        #[inline(always)]
        fn fmin(self, other: Self) -> Self {
            // SAFETY: as `fmax`.
            let min = Self(unsafe { $min(self.0, other.0) });
            Self::select(other.ne(other), self, min)
        }
        #[inline]
        fn sincos(self) -> (Self, Self) {
            let x = self.to_array();
            let (mut s, mut c) = ([0.0; $n], [0.0; $n]);
            for i in 0..$n {
                (s[i], c[i]) = quad_lanes::Real::sincos(x[i]);
            }
            (Self::from_array(s), Self::from_array(c))
        }
        #[inline]
        fn fasin(self) -> Self {
            Self::from_array(self.to_array().map(quad_lanes::Real::fasin))
        }
        #[inline]
        fn fatan2(self, x: Self) -> Self {
            let (y, x) = (self.to_array(), x.to_array());
            Self::from_fn(|i| quad_lanes::Real::fatan2(y[i], x[i]))
        }
        #[inline]
        fn ftanh(self) -> Self {
            Self::from_array(self.to_array().map(quad_lanes::Real::ftanh))
        }
    };
}

/// A kernel's entry points, for its token `$token` and target feature
/// `$feature` (`$name` in the docs): `blocks` builds a fleet's blocks in the
/// kernel's lane type, `step` steps them with [`block::step`] compiled for
/// that feature, one function per `AERO` so that each is one contiguous loop.
macro_rules! kernel_entry {
    ($token:ty, $feature:literal, $name:literal) => {
        #[doc = concat!("The blocks of `vehicles` (validated) in lanes of ", $name, " registers")]
        /// (this module's `f64` or `f32` lane type).
        pub(super) fn blocks<L: PlantLane>(
            _: $token,
            vehicles: &[(Params, State)],
        ) -> Vec<Block<L>> {
            block::blocks(vehicles)
        }

        #[doc = concat!("[`block::step`] compiled for ", $name, ".")]
        ///
        /// # Safety
        ///
        #[doc = concat!("The CPU must have ", $name, ".")]
        #[target_feature(enable = $feature)]
        unsafe fn step_with<L: PlantLane, const AERO: bool>(
            blocks: &mut [Block<L>],
            commands: &[[f64; 4]],
            envs: &[Environment],
            dt: f64,
        ) -> bool {
            block::step::<L, AERO>(blocks, commands, envs, dt)
        }

        /// One step of every block ([`block::step`]).
        pub(super) fn step<L: PlantLane>(
            _: $token,
            blocks: &mut [Block<L>],
            commands: &[[f64; 4]],
            envs: &[Environment],
            dt: f64,
        ) -> bool {
            // SAFETY: the token proves the CPU has the feature.
            unsafe {
                if block::aero(blocks) {
                    step_with::<_, true>(blocks, commands, envs, dt)
                } else {
                    step_with::<_, false>(blocks, commands, envs, dt)
                }
            }
        }
    };
}

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(all(target_arch = "x86_64", feature = "avx512"))]
mod avx512;
mod block;
mod fleet;
mod kernel;
#[cfg(test)]
mod lane_tests;

pub use fleet::{Fleet, FleetError};
pub use kernel::{KERNEL_ENV, Kernel, Precision};
