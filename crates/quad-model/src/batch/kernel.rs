//! The kernels a [`Fleet`](super::Fleet) can step with, and the choice of one
//! at run time from the CPU's features.

use std::sync::OnceLock;

/// The environment variable that forces a kernel (`baseline`, `avx2`,
/// `avx512`), for tests and benchmarks; a kernel the CPU or the build lacks
/// is refused with a note on stderr and the best one is used.
pub const KERNEL_ENV: &str = "QUADSIM_KERNEL";

/// A compiled version of the batched plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// The build's own SIMD (the `wide` crate's `f64x4` and `f32x8` for the
    /// build's target features): SSE2 on a baseline x86-64 build, NEON on
    /// aarch64. Runs everywhere.
    Baseline,
    /// 256-bit AVX2 registers, 4 `f64` or 8 `f32` lanes (x86-64 CPUs that
    /// have AVX2); no FMA, so `f64` keeps the scalar plant's bits.
    Avx2,
    /// 512-bit AVX-512F registers, 8 `f64` or 16 `f32` lanes (x86-64 CPUs
    /// that have AVX-512F; built with the `avx512` feature, Rust ≥ 1.89).
    Avx512,
}

impl Kernel {
    /// Every kernel, the fallback first.
    pub const ALL: [Kernel; 3] = [Kernel::Baseline, Kernel::Avx2, Kernel::Avx512];

    /// Its name, as [`KERNEL_ENV`] takes it.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Baseline => "baseline",
            Kernel::Avx2 => "avx2",
            Kernel::Avx512 => "avx512",
        }
    }

    /// The kernel of a name ([`Kernel::name`]), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name.trim())
    }

    /// Whether this build has the kernel and this CPU can run it.
    pub fn is_available(self) -> bool {
        match self {
            Kernel::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => super::avx2::Avx2::detect().is_some(),
            #[cfg(all(target_arch = "x86_64", feature = "avx512"))]
            Kernel::Avx512 => super::avx512::Avx512::detect().is_some(),
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }

    /// The widest kernel available (the CPU checked once).
    pub fn best() -> Self {
        static BEST: OnceLock<Kernel> = OnceLock::new();
        *BEST.get_or_init(|| {
            Self::ALL
                .into_iter()
                .rev()
                .find(|k| k.is_available())
                .unwrap_or(Kernel::Baseline)
        })
    }

    /// The kernel [`KERNEL_ENV`] names if it is available, else
    /// [`Kernel::best`] (decided once per process).
    pub fn selected() -> Self {
        static SELECTED: OnceLock<Kernel> = OnceLock::new();
        *SELECTED.get_or_init(|| {
            let Ok(name) = std::env::var(KERNEL_ENV) else {
                return Self::best();
            };
            match Self::from_name(&name) {
                Some(k) if k.is_available() => k,
                _ => {
                    let runs: Vec<&str> = Self::ALL
                        .into_iter()
                        .filter(|k| k.is_available())
                        .map(Self::name)
                        .collect();
                    eprintln!(
                        "{KERNEL_ENV}={name}: not a kernel this build and CPU can run (one of: {}); using {}",
                        runs.join(", "),
                        Self::best().name()
                    );
                    Self::best()
                }
            }
        })
    }

    /// Lanes per block for `f64` or `f32` vehicles.
    pub fn lanes(self, precision: Precision) -> usize {
        match (self, precision) {
            (Kernel::Baseline | Kernel::Avx2, Precision::F64) => 4,
            (Kernel::Baseline | Kernel::Avx2, Precision::F32) => 8,
            (Kernel::Avx512, Precision::F64) => 8,
            (Kernel::Avx512, Precision::F32) => 16,
        }
    }
}

impl core::fmt::Display for Kernel {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// The float a fleet's vehicles are stepped in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    /// `f64`: the scalar [`Plant`](crate::Plant)'s states, bit for bit.
    F64,
    /// `f32`: twice the lanes; close to the `f64` plant, not equal.
    F32,
}
