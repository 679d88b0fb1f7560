//! A block of vehicles in one lane type, and the loop that steps a fleet's
//! blocks, written once over lanes and compiled per kernel: everything it
//! calls on the common path is `#[inline(always)]`, so that in a kernel's
//! `#[target_feature]` function the whole step is that kernel's code.

use quad_lanes::{Lane, Real};

use crate::lanes::{LaneEnvironment, LaneState, PlantLane, Vec3};
use crate::{Environment, Model, Params, State};

/// [`Lane::LANES`] vehicles side by side: their model and their state.
#[derive(Clone, Debug)]
pub(crate) struct Block<L> {
    /// The block's coefficients.
    pub(crate) model: Model<L>,
    /// The block's state.
    pub(crate) state: LaneState<L>,
}

/// `vehicles` (validated, of one kind) in blocks of `L`; the last block's
/// spare lanes repeat the last vehicle.
pub(crate) fn blocks<L: PlantLane>(vehicles: &[(Params, State)]) -> Vec<Block<L>> {
    let n = vehicles.len();
    (0..n.div_ceil(L::LANES))
        .map(|b| {
            let v = |i: usize| &vehicles[(b * L::LANES + i).min(n - 1)];
            Block {
                model: Model::from_models(|i| Model::new(&v(i).0)),
                state: LaneState::from_states(|i| v(i).1),
            }
        })
        .collect()
}

/// Lane `i` is `f(i)`'s component, rounded to the lane's scalar.
#[inline(always)]
fn gather<L: Lane>(f: impl Fn(usize) -> f64) -> L {
    L::from_fn(|i| <L::Scalar as Real>::lit(f(i)))
}

/// A nalgebra vector per lane as a [`Vec3`] of lanes.
#[inline(always)]
fn gather_vec3<L: Lane>(f: impl Fn(usize) -> nalgebra::Vector3<f64>) -> Vec3<L> {
    Vec3::new(gather(|i| f(i).x), gather(|i| f(i).y), gather(|i| f(i).z))
}

/// One plant step ([`crate::step`], with the rotor aerodynamics when
/// `AERO`: the fleet's [`Model::has_aerodynamics`]) of every block with
/// vehicle `i`'s command (rad/s) and environment; false, leaving the blocks unchanged,
/// when `dt` is not positive and finite. The lengths are the fleet's
/// (checked by it); the last block's spare lanes take the last vehicle's.
#[inline(always)]
pub(crate) fn step<L: PlantLane, const AERO: bool>(
    blocks: &mut [Block<L>],
    commands: &[[f64; 4]],
    envs: &[Environment],
    dt: f64,
) -> bool {
    let n = commands.len();
    let full = n / L::LANES;
    let mut stepped = true;
    for (b, block) in blocks.iter_mut().enumerate() {
        let lanes = b * L::LANES..(b + 1) * L::LANES;
        stepped = if b < full {
            step_block::<L, AERO>(block, &commands[lanes.clone()], &envs[lanes], dt)
        } else {
            // NOTE: the last, partial block from padded copies (16 is the
            // widest lane), so that the full blocks index without a test.
            let at = |i: usize| (lanes.start + i).min(n - 1);
            let c: [[f64; 4]; 16] = core::array::from_fn(|i| commands[at(i)]);
            let e: [Environment; 16] = core::array::from_fn(|i| envs[at(i)]);
            step_block::<L, AERO>(block, &c[..L::LANES], &e[..L::LANES], dt)
        };
    }
    stepped
}

/// [`crate::step`] of one block; `commands` and `envs` hold its lanes'.
#[inline(always)]
fn step_block<L: PlantLane, const AERO: bool>(
    block: &mut Block<L>,
    commands: &[[f64; 4]],
    envs: &[Environment],
    dt: f64,
) -> bool {
    let (commands, envs) = (&commands[..L::LANES], &envs[..L::LANES]);
    let command: [L; 4] = core::array::from_fn(|r| gather(|i| commands[i][r]));
    let env = LaneEnvironment {
        wind: gather_vec3(|i| envs[i].wind),
        force: gather_vec3(|i| envs[i].force),
        torque: gather_vec3(|i| envs[i].torque),
    };
    let dt = <L::Scalar as Real>::lit(dt);
    crate::step::<L, AERO>(&block.model, &mut block.state, &command, &env, dt)
}

/// Whether the blocks' vehicles have the rotor aerodynamics (one flag for
/// a fleet: [`Model::has_aerodynamics`]).
pub(crate) fn aero<L: PlantLane>(blocks: &[Block<L>]) -> bool {
    blocks.first().is_some_and(|b| b.model.has_aerodynamics())
}

/// [`step`] with `AERO` from the blocks ([`aero`]): the baseline kernel's.
pub(crate) fn step_blocks<L: PlantLane>(
    blocks: &mut [Block<L>],
    commands: &[[f64; 4]],
    envs: &[Environment],
    dt: f64,
) -> bool {
    if aero(blocks) {
        step::<L, true>(blocks, commands, envs, dt)
    } else {
        step::<L, false>(blocks, commands, envs, dt)
    }
}
