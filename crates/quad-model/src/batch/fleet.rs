//! [`Fleet`]: many vehicles stepped in SIMD blocks by the kernel chosen at
//! construction.

use quad_lanes::{f32x8, f64x4};

#[cfg(target_arch = "x86_64")]
use super::avx2::{self, Avx2};
#[cfg(all(target_arch = "x86_64", feature = "avx512"))]
use super::avx512::{self, Avx512};
use super::block::{self, Block};
use super::{Kernel, Precision};
use crate::lanes::PlantLane;
use crate::{Environment, Model, ParamError, Params, Plant, State};

/// Why a [`Fleet`] cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum FleetError {
    /// No vehicles.
    #[error("a fleet needs at least one vehicle")]
    Empty,
    /// A vehicle's parameters or initial state are invalid ([`Plant::new`]).
    #[error("vehicle {index}: {error}")]
    Vehicle {
        /// The vehicle's index.
        index: usize,
        /// What [`Plant::new`] found.
        error: ParamError,
    },
    /// A vehicle is of another kind than vehicle 0 ([`Model::same_kind`]):
    /// a fleet's vehicles share the flags of the model.
    #[error("vehicle {index} differs from vehicle 0 in a model flag (ground effect, aerodynamics)")]
    MixedKinds {
        /// The vehicle's index.
        index: usize,
    },
    /// The kernel asked for is not in this build or not on this CPU.
    #[error("kernel {0} is not available on this CPU or in this build")]
    Unavailable(Kernel),
}

/// The blocks, in the kernel's lane type; the AVX ones with the token that
/// proves the CPU runs them.
#[derive(Clone, Debug)]
enum Blocks {
    BaselineF64(Vec<Block<f64x4>>),
    BaselineF32(Vec<Block<f32x8>>),
    #[cfg(target_arch = "x86_64")]
    Avx2F64(Avx2, Vec<Block<avx2::F64x4>>),
    #[cfg(target_arch = "x86_64")]
    Avx2F32(Avx2, Vec<Block<avx2::F32x8>>),
    #[cfg(all(target_arch = "x86_64", feature = "avx512"))]
    Avx512F64(Avx512, Vec<Block<avx512::F64x8>>),
    #[cfg(all(target_arch = "x86_64", feature = "avx512"))]
    Avx512F32(Avx512, Vec<Block<avx512::F32x16>>),
}

/// `N` vehicles stepped together: the plant of [`Plant::step`] over SIMD
/// blocks ([`crate::step`]), by the widest kernel the CPU has ([`Kernel`]),
/// chosen once at construction. In [`Precision::F64`] each vehicle's state
/// is, bit for bit, what its own [`Plant`] would have.
///
/// ```
/// use nalgebra::Vector3;
/// use quad_model::batch::{Fleet, Precision};
/// use quad_model::{Environment, Params, State};
///
/// let p = Params::paper();
/// let vehicles = vec![(p, State::at_rest(Vector3::new(0.0, 0.0, 2.0))); 10];
/// let mut fleet = Fleet::new(&vehicles, Precision::F64)?;
/// let commands = vec![[p.hover_rotor_speed(); 4]; 10];
/// fleet.step(&commands, &vec![Environment::CALM; 10], 0.001);
/// assert!(fleet.state(9).position.z > 1.99);
/// println!("kernel: {}", fleet.kernel());
/// # Ok::<(), quad_model::batch::FleetError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Fleet {
    blocks: Blocks,
    kernel: Kernel,
    precision: Precision,
    len: usize,
    time: f64,
}

impl Fleet {
    /// The fleet of `vehicles` (parameters and initial state, validated as
    /// [`Plant::new`] does, of one kind) with [`Kernel::selected`].
    pub fn new(vehicles: &[(Params, State)], precision: Precision) -> Result<Self, FleetError> {
        Self::with_kernel(vehicles, precision, Kernel::selected())
    }

    /// [`Fleet::new`] with the given kernel (tests and benchmarks).
    pub fn with_kernel(
        vehicles: &[(Params, State)],
        precision: Precision,
        kernel: Kernel,
    ) -> Result<Self, FleetError> {
        let first = vehicles.first().ok_or(FleetError::Empty)?;
        let first = Model::new(&first.0);
        let mut valid = Vec::with_capacity(vehicles.len());
        for (index, (p, s)) in vehicles.iter().enumerate() {
            let plant = Plant::new(*p, *s).map_err(|error| FleetError::Vehicle { index, error })?;
            if !Model::new(p).same_kind(&first) {
                return Err(FleetError::MixedKinds { index });
            }
            valid.push((*p, *plant.state()));
        }
        let blocks = Self::blocks(&valid, precision, kernel)?;
        Ok(Self {
            blocks,
            kernel,
            precision,
            len: vehicles.len(),
            time: 0.0,
        })
    }

    fn blocks(
        v: &[(Params, State)],
        precision: Precision,
        kernel: Kernel,
    ) -> Result<Blocks, FleetError> {
        let unavailable = Err(FleetError::Unavailable(kernel));
        Ok(match (kernel, precision) {
            (Kernel::Baseline, Precision::F64) => Blocks::BaselineF64(block::blocks(v)),
            (Kernel::Baseline, Precision::F32) => Blocks::BaselineF32(block::blocks(v)),
            #[cfg(target_arch = "x86_64")]
            (Kernel::Avx2, p) => {
                let Some(t) = Avx2::detect() else {
                    return unavailable;
                };
                match p {
                    Precision::F64 => Blocks::Avx2F64(t, avx2::blocks(t, v)),
                    Precision::F32 => Blocks::Avx2F32(t, avx2::blocks(t, v)),
                }
            }
            #[cfg(all(target_arch = "x86_64", feature = "avx512"))]
            (Kernel::Avx512, p) => {
                let Some(t) = Avx512::detect() else {
                    return unavailable;
                };
                match p {
                    Precision::F64 => Blocks::Avx512F64(t, avx512::blocks(t, v)),
                    Precision::F32 => Blocks::Avx512F32(t, avx512::blocks(t, v)),
                }
            }
            #[allow(unreachable_patterns)]
            _ => return unavailable,
        })
    }

    /// Advances every vehicle by `dt` seconds: vehicle `i` with the rotor
    /// command `commands[i]` (rad/s) and the environment `envs[i]`, as
    /// [`Plant::step`] does. A `dt` that is not positive and finite leaves
    /// the fleet unchanged. Does not allocate.
    ///
    /// # Panics
    ///
    /// If `commands` or `envs` does not hold one entry per vehicle.
    pub fn step(&mut self, commands: &[[f64; 4]], envs: &[Environment], dt: f64) {
        assert_eq!(commands.len(), self.len, "one command per vehicle");
        assert_eq!(envs.len(), self.len, "one environment per vehicle");
        let stepped = match &mut self.blocks {
            Blocks::BaselineF64(b) => block::step_blocks(b, commands, envs, dt),
            Blocks::BaselineF32(b) => block::step_blocks(b, commands, envs, dt),
            #[cfg(target_arch = "x86_64")]
            Blocks::Avx2F64(t, b) => avx2::step(*t, b, commands, envs, dt),
            #[cfg(target_arch = "x86_64")]
            Blocks::Avx2F32(t, b) => avx2::step(*t, b, commands, envs, dt),
            #[cfg(all(target_arch = "x86_64", feature = "avx512"))]
            Blocks::Avx512F64(t, b) => avx512::step(*t, b, commands, envs, dt),
            #[cfg(all(target_arch = "x86_64", feature = "avx512"))]
            Blocks::Avx512F32(t, b) => avx512::step(*t, b, commands, envs, dt),
        };
        if stepped {
            self.time += dt;
        }
    }

    /// Vehicle `i`'s state (in `f64`).
    ///
    /// # Panics
    ///
    /// If `i` is not below [`Fleet::len`].
    pub fn state(&self, i: usize) -> State {
        assert!(i < self.len, "vehicle {i} of {}", self.len);
        fn get<L: PlantLane>(blocks: &[Block<L>], i: usize) -> State {
            blocks[i / L::LANES].state.state(i % L::LANES)
        }
        match &self.blocks {
            Blocks::BaselineF64(b) => get(b, i),
            Blocks::BaselineF32(b) => get(b, i),
            #[cfg(target_arch = "x86_64")]
            Blocks::Avx2F64(_, b) => get(b, i),
            #[cfg(target_arch = "x86_64")]
            Blocks::Avx2F32(_, b) => get(b, i),
            #[cfg(all(target_arch = "x86_64", feature = "avx512"))]
            Blocks::Avx512F64(_, b) => get(b, i),
            #[cfg(all(target_arch = "x86_64", feature = "avx512"))]
            Blocks::Avx512F32(_, b) => get(b, i),
        }
    }

    /// The kernel that steps the fleet.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// The float the vehicles are stepped in.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// Vehicles in the fleet.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a fleet has at least one vehicle.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Simulated time since the start, s.
    pub fn time(&self) -> f64 {
        self.time
    }
}
