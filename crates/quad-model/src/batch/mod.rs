//! The batched plant with run-time CPU dispatch (the `batch` feature):
//! [`Fleet`] steps many vehicles in SIMD blocks with the widest kernel the
//! CPU has ([`Kernel`]: AVX-512F, AVX2, or the build's baseline SIMD, SSE2
//! on x86-64 and NEON on aarch64), chosen once at run time: the workspace
//! builds for the baseline, and no `RUSTFLAGS` are needed.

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
