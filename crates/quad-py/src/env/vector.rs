//! `NativeVecEnv`: many environments stepped at once (`quadsim.gym.QuadVectorEnv`
//! wraps it).

use numpy::ndarray::{Ix1, Ix2};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyReadwriteArray};
use pyo3::prelude::*;
use quad_env::{Seeds, VecEnv};

use super::{bounds, config_args, env_error};
use crate::args;
use crate::convert;
use crate::errors;

/// `num_envs` environments stepped at once (`quadsim.gym.QuadVectorEnv`
/// wraps it): `NativeVecEnv(num_envs, task, action_mode, kwargs, seed)`.
#[pyclass(module = "quadsim")]
pub struct NativeVecEnv {
    envs: VecEnv,
}

fn slice_mut<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    a: &'a mut PyReadwriteArray<'_, T, D>,
    what: &str,
) -> PyResult<&'a mut [T]> {
    a.as_slice_mut()
        .map_err(|_| errors::scenario(format!("{what}: expected a contiguous array")))
}

/// Most sub-environments of a vector env (a bound on memory, not a
/// physical limit: 22 floats of observation and an env's state each).
const MAX_ENVS: usize = 1 << 24;

/// The vector env, mutably: a `BusyError` saying what to do when another
/// thread is using it (pyo3 would raise `RuntimeError('Already borrowed')`).
fn busy<'py>(slf: &Bound<'py, NativeVecEnv>) -> PyResult<PyRefMut<'py, NativeVecEnv>> {
    slf.try_borrow_mut().map_err(|_| {
        errors::busy(
            "the vector env is in use by another thread (a step or reset runs there): \
             a vector env steps all its sub-environments on every core already; call it \
             from one thread, or give each thread its own env",
        )
    })
}

/// A buffer the step writes into, borrowed for writing (after the env's
/// own borrow: a second thread gets the env's `BusyError`, not numpy's
/// "already borrowed").
fn buffer<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    value: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<PyReadwriteArray<'py, T, D>> {
    value.extract::<PyReadwriteArray<'py, T, D>>().map_err(|e| {
        errors::argument(format!(
            "{what} = {}: expected a writeable {} array of {} dimension(s) ({e})",
            args::shown(value),
            std::any::type_name::<T>(),
            D::NDIM.unwrap_or(0)
        ))
    })
}

/// The `actions` argument as a float32 array, or the `ArgumentError`
/// naming it.
fn actions_array<'py>(actions: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArray2<'py, f32>> {
    actions.extract().map_err(|_| {
        errors::argument(format!(
            "actions = {}: expected a float32 array of shape (num_envs, 4)",
            args::shown(actions)
        ))
    })
}

/// The actions (num_envs, 4) as one slice, or the error `slice_mut` gives.
fn actions_slice<'a>(actions: &'a PyReadonlyArray2<'_, f32>) -> PyResult<&'a [f32]> {
    actions
        .as_slice()
        .map_err(|_| errors::scenario("actions: expected a contiguous array"))
}

#[pymethods]
impl NativeVecEnv {
    #[new]
    #[pyo3(signature = (num_envs, task = None, action_mode = None, kwargs = None, seed = None), text_signature = "(num_envs, task=\"hover\", action_mode=\"rotor\", kwargs=None, seed=0)")]
    fn new(
        num_envs: &Bound<'_, PyAny>,
        task: Option<&Bound<'_, PyAny>>,
        action_mode: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let num_envs = args::count(num_envs, "num_envs", 1, MAX_ENVS)?;
        let (c, seed) = config_args(task, action_mode, kwargs, seed)?;
        let envs = VecEnv::new(c, num_envs, seed).map_err(|e| env_error(&e))?;
        Ok(Self { envs })
    }

    /// The number of sub-environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// The episode length in env steps of every sub-environment.
    #[getter]
    fn max_episode_steps(&self) -> usize {
        self.envs.envs()[0].config().max_episode_steps
    }

    /// The observation box of one sub-environment `(low, high)`.
    #[getter]
    fn observation_bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        bounds(py, self.envs.envs()[0].config())
    }

    /// The env step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.envs.envs()[0].config().dt
    }

    /// Resets every sub-environment into `obs` (float32, (num_envs, 22)),
    /// or with `mask` (bool, (num_envs,)) only those where it is true (the
    /// others' rows untouched); an int `seed` reseeds sub-environment `i`
    /// with `seed + i`, a sequence of `num_envs` ints or Nones each one
    /// with its own (None: it continues its stream).
    #[pyo3(signature = (obs, seed = None, mask = None))]
    fn reset<'py>(
        slf: &Bound<'py, Self>,
        obs: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
        mask: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<()> {
        // NOTE: a list of seeds is read into a Vec: a reset, not a step.
        let (base, each) = match seed.filter(|s| !s.is_none()) {
            Some(s) if !s.is_instance_of::<pyo3::types::PyInt>() && s.hasattr("__len__")? => {
                let list = s.try_iter()?.collect::<PyResult<Vec<_>>>()?;
                let each = list
                    .iter()
                    .enumerate()
                    .map(|(i, v)| convert::seed(Some(v), &format!("seed[{i}]")))
                    .collect::<PyResult<Vec<_>>>()?;
                (None, Some(each))
            }
            other => (convert::seed(other, "seed")?, None),
        };
        let seeds = match &each {
            Some(each) => Seeds::Each(each),
            None => Seeds::from(base),
        };
        let mut this = busy(slf)?;
        let mut obs = buffer::<f32, Ix2>(obs, "obs")?;
        let o = slice_mut(&mut obs, "obs")?;
        let mask = match mask.filter(|m| !m.is_none()) {
            Some(m) => Some(m.extract::<PyReadonlyArray1<'py, bool>>().map_err(|_| {
                errors::argument(format!(
                    "reset_mask = {}: expected a bool array",
                    args::shown(m)
                ))
            })?),
            None => None,
        };
        let mask = match &mask {
            Some(m) => Some(
                m.as_slice()
                    .map_err(|_| errors::argument("reset_mask: expected a contiguous array"))?,
            ),
            None => None,
        };
        let envs = &mut this.envs;
        slf.py()
            .detach(|| envs.reset_masked(seeds, mask, o))
            .map_err(|e| env_error(&e))
    }

    /// One step of every sub-environment with `actions` (float32,
    /// (num_envs, 4)), written into `obs`, `rewards` (float64), `terminated`
    /// and `truncated` (bool); the GIL is released and the sub-environments
    /// run on every core.
    fn step<'py>(
        slf: &Bound<'py, Self>,
        actions: &Bound<'py, PyAny>,
        obs: &Bound<'py, PyAny>,
        rewards: &Bound<'py, PyAny>,
        terminated: &Bound<'py, PyAny>,
        truncated: &Bound<'py, PyAny>,
    ) -> PyResult<()> {
        let py = slf.py();
        let mut this = busy(slf)?;
        let actions = actions_array(actions)?;
        let mut obs = buffer::<f32, Ix2>(obs, "obs")?;
        let mut rewards = buffer::<f64, Ix1>(rewards, "rewards")?;
        let mut terminated = buffer::<bool, Ix1>(terminated, "terminated")?;
        let mut truncated = buffer::<bool, Ix1>(truncated, "truncated")?;
        let a = actions_slice(&actions)?;
        let o = slice_mut(&mut obs, "obs")?;
        let r = slice_mut(&mut rewards, "rewards")?;
        let te = slice_mut(&mut terminated, "terminated")?;
        let tr = slice_mut(&mut truncated, "truncated")?;
        let envs = &mut this.envs;
        py.detach(|| envs.step(a, o, r, te, tr))
            .map_err(|e| env_error(&e))
    }

    /// `step` with Gymnasium's same-step autoreset: a sub-environment whose
    /// episode ends writes its last observation into its row of
    /// `final_obs` (float32, (num_envs, 22); other rows untouched) and
    /// `obs` holds the first observation of its next episode.
    #[allow(clippy::too_many_arguments)]
    fn step_same_step<'py>(
        slf: &Bound<'py, Self>,
        actions: &Bound<'py, PyAny>,
        obs: &Bound<'py, PyAny>,
        final_obs: &Bound<'py, PyAny>,
        rewards: &Bound<'py, PyAny>,
        terminated: &Bound<'py, PyAny>,
        truncated: &Bound<'py, PyAny>,
    ) -> PyResult<()> {
        let py = slf.py();
        let mut this = busy(slf)?;
        let actions = actions_array(actions)?;
        let mut obs = buffer::<f32, Ix2>(obs, "obs")?;
        let mut rewards = buffer::<f64, Ix1>(rewards, "rewards")?;
        let mut terminated = buffer::<bool, Ix1>(terminated, "terminated")?;
        let mut truncated = buffer::<bool, Ix1>(truncated, "truncated")?;
        let a = actions_slice(&actions)?;
        let o = slice_mut(&mut obs, "obs")?;
        let mut final_obs = buffer::<f32, Ix2>(final_obs, "final_obs")?;
        let f = slice_mut(&mut final_obs, "final_obs")?;
        let r = slice_mut(&mut rewards, "rewards")?;
        let te = slice_mut(&mut terminated, "terminated")?;
        let tr = slice_mut(&mut truncated, "truncated")?;
        let envs = &mut this.envs;
        py.detach(|| envs.step_same_step(a, o, f, r, te, tr))
            .map_err(|e| env_error(&e))
    }
}
