//! `NativeEnv`: one environment (`quadsim.gym.QuadEnv` wraps it).

use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quad_env::{Env, OBS_DIM};

use super::{Pose, action, bounds, config_args, env_error};
use crate::convert;

/// One environment of quad-sim (`quadsim.gym.QuadEnv` wraps it):
/// `NativeEnv(task, action_mode, kwargs, seed)`.
#[pyclass(module = "quadsim")]
pub struct NativeEnv {
    env: Env,
    obs: [f32; OBS_DIM],
    /// The live view of `render_mode="foxglove"`, once served.
    live: std::sync::Mutex<Option<crate::live::EnvView>>,
}

#[pymethods]
impl NativeEnv {
    #[new]
    #[pyo3(signature = (task = None, action_mode = None, kwargs = None, seed = None), text_signature = "(task=\"hover\", action_mode=\"rotor\", kwargs=None, seed=0)")]
    fn new(
        task: Option<&Bound<'_, PyAny>>,
        action_mode: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (c, seed) = config_args(task, action_mode, kwargs, seed)?;
        let env = Env::new(Arc::new(c), seed).map_err(|e| env_error(&e))?;
        Ok(Self {
            env,
            obs: [0.0; OBS_DIM],
            live: std::sync::Mutex::new(None),
        })
    }

    /// A new episode; `seed` restarts the env's stream (None continues
    /// it). Returns the first observation (float32, 22).
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let seed = convert::seed(seed, "seed")?;
        self.env.reset(seed, &mut self.obs);
        if let Some(view) = self.live.get_mut().unwrap_or_else(|e| e.into_inner()) {
            view.record(&self.env, 0.0);
        }
        Ok(PyArray1::from_slice(py, &self.obs))
    }

    /// One step: `(obs, reward, terminated, truncated, info)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let a = self::action(action)?;
        let s = self.env.step(&a, &mut self.obs);
        if let Some(view) = self.live.get_mut().unwrap_or_else(|e| e.into_inner()) {
            view.record(&self.env, self.env.config().dt);
        }
        let obs = PyArray1::from_slice(py, &self.obs);
        (obs, s.reward, s.terminated, s.truncated, PyDict::new(py)).into_pyobject(py)
    }

    /// Serves the episodes live to Foxglove (`render_mode="foxglove"`,
    /// docs/live-view.md) on 127.0.0.1:`port` (8765; 0: a free one) at
    /// `speed` (1: real time, or `"max"`), from the next step on; returns
    /// the address. Served already: the same address.
    #[pyo3(signature = (port = None, speed = None))]
    fn serve_live(
        &self,
        py: Python<'_>,
        port: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<String> {
        let mut live = self.live.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(view) = &*live {
            return Ok(view.url());
        }
        let options = crate::live::LiveOptions::from_args(port, speed, None)?;
        let view = crate::live::EnvView::start(py, &self.env, &options)?;
        let url = view.url();
        *live = Some(view);
        Ok(url)
    }

    /// Ends the live view, if served: its rows are sent at its pace, then
    /// its last state for `linger` s (0 by default); Ctrl-C ends it.
    #[pyo3(signature = (linger = None))]
    fn close_live(&self, py: Python<'_>, linger: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let linger = match linger {
            None => Some(std::time::Duration::ZERO),
            Some(l) => crate::live::LiveOptions::from_args(None, None, Some(l))?.linger,
        };
        let view = self.live.lock().unwrap_or_else(|e| e.into_inner()).take();
        match view {
            Some(view) => view.finish(py, linger),
            None => Ok(()),
        }
    }

    /// The action that hovers the nominal vehicle (float32, 4).
    #[getter]
    fn hover_action<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_vec(py, self.env.hover_action().map(|x| x as f32).to_vec())
    }

    /// The observation box `(low, high)` (float32, 22 each).
    #[getter]
    fn observation_bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        bounds(py, self.env.config())
    }

    /// The env step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.env.config().dt
    }

    /// Env steps since the reset.
    #[getter]
    fn steps(&self) -> usize {
        self.env.steps()
    }

    /// The episode length in env steps (the step that reaches it is
    /// truncated).
    #[getter]
    fn max_episode_steps(&self) -> usize {
        self.env.config().max_episode_steps
    }

    /// The true pose: `(position (3,) m, rotation body to world (3, 3),
    /// reference position (3,) m)`, float64.
    fn pose<'py>(&self, py: Python<'py>) -> PyResult<Pose<'py>> {
        let s = self.env.state();
        let r = s.attitude.to_rotation_matrix();
        let m = r.matrix();
        let rows: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..3).map(|j| m[(i, j)]).collect())
            .collect();
        let (p_ref, _) = self.env.reference();
        Ok((
            PyArray1::from_slice(py, s.position.as_slice()),
            PyArray2::from_vec2(py, &rows)?,
            PyArray1::from_slice(py, p_ref.as_slice()),
        ))
    }

    /// This episode's vehicle (after randomization), as `Plant.params`.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::plant::params_dict(py, self.env.params())
    }

    /// The wind of the last plant step (this episode's constant wind in a
    /// calm world), world frame, m/s.
    #[getter]
    fn wind<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.env.wind().as_slice())
    }
}
