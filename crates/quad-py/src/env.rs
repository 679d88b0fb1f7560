//! `quadsim._quadsim.NativeEnv` and `NativeVecEnv`: quad-sim's
//! reinforcement-learning environments (`quad_env`), converted. The
//! Gymnasium classes of `quadsim.gym` wrap these.

use std::sync::Arc;

use numpy::ndarray::{Ix1, Ix2};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadwriteArray,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quad_env::{
    ActionMode, Env, EnvConfig, EnvError, OBS_DIM, Randomization, Seeds, Task, Trajectory, VecEnv,
    observation_bounds,
};
use quad_sim::sampling::Law;

use crate::args;
use crate::convert;
use crate::errors;

/// The keyword arguments an environment takes besides `task` and
/// `action_mode` (docs/rl.md documents each).
const KEYS: &[&str] = &[
    "dt",
    "substeps",
    "max_episode_steps",
    "target",
    "init_position",
    "init_velocity",
    "init_tilt",
    "init_yaw",
    "init_body_rate",
    "max_distance",
    "max_body_rate",
    "max_tilt",
    "trajectory",
    "trajectory_radius",
    "trajectory_period",
    "reward",
    "vehicle",
    "noise",
    "wind",
    "disturbance",
    "world",
    "randomize",
];

const REWARD_KEYS: &[&str] = &[
    "alive",
    "position",
    "velocity",
    "tilt",
    "body_rate",
    "action_change",
    "crash",
];

const RANDOMIZE_KEYS: &[&str] = &[
    "mass",
    "inertia",
    "thrust_coefficient",
    "torque_coefficient",
    "drag_coefficient",
    "motor_time_constant",
    "wind_speed",
    "sensor_noise",
];

fn env_error(e: &EnvError) -> PyErr {
    errors::scenario(e.to_string())
}

fn float(v: &Bound<'_, PyAny>, key: &str) -> PyResult<f64> {
    v.extract::<f64>()
        .map_err(|_| errors::scenario(format!("{key} = {v}: expected a number")))
}

fn count(v: &Bound<'_, PyAny>, key: &str) -> PyResult<usize> {
    v.extract::<usize>()
        .map_err(|_| errors::scenario(format!("{key} = {v}: expected a non-negative integer")))
}

fn unknown(key: &str, allowed: &[&str]) -> PyErr {
    errors::scenario(format!(
        "unknown keyword argument `{key}`; allowed: {}",
        allowed.join(", ")
    ))
}

/// `("uniform", low, high)`, `("normal", mean, std)` or
/// `("log_uniform", low, high)`.
fn law(v: &Bound<'_, PyAny>, key: &str) -> PyResult<Law> {
    let (kind, a, b): (String, f64, f64) = v.extract().map_err(|_| {
        errors::scenario(format!(
            "{key} = {v}: expected a law (\"uniform\", low, high), (\"normal\", mean, std) \
             or (\"log_uniform\", low, high)"
        ))
    })?;
    Ok(match kind.as_str() {
        "uniform" => Law::Uniform { low: a, high: b },
        "normal" => Law::Normal { mean: a, std: b },
        "log_uniform" => Law::LogUniform { low: a, high: b },
        _ => {
            return Err(errors::scenario(format!(
                "{key}: unknown law \"{kind}\"; allowed: uniform, normal, log_uniform"
            )));
        }
    })
}

fn dict<'a, 'py>(v: &'a Bound<'py, PyAny>, key: &str) -> PyResult<&'a Bound<'py, PyDict>> {
    v.cast::<PyDict>()
        .map_err(|_| errors::scenario(format!("{key}: expected a dict")))
}

/// The configuration of `task` and `action_mode` with the keyword
/// arguments of `kwargs` applied.
pub(crate) fn config(
    task: &str,
    action_mode: &str,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<EnvConfig> {
    let task = Task::from_name(task).ok_or_else(|| {
        errors::scenario(format!(
            "task = {task:?}: unknown task; allowed: hover, track, recover"
        ))
    })?;
    let mode = ActionMode::from_name(action_mode).ok_or_else(|| {
        errors::scenario(format!(
            "action_mode = {action_mode:?}: unknown mode; allowed: rotor, rates, attitude"
        ))
    })?;
    let mut c = EnvConfig::new(task, mode);
    let Some(kwargs) = kwargs else {
        return Ok(c);
    };
    let (mut vehicle, mut noise, mut wind, mut disturbance) = (None, None, None, None);
    let mut world: Option<std::path::PathBuf> = None;
    let (mut radius, mut period, mut shape) = (None, None, "circle".to_string());
    for (k, v) in kwargs.iter() {
        let key: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let key = key.as_str();
        match key {
            "dt" => c.dt = float(&v, key)?,
            "substeps" => c.substeps = count(&v, key)?,
            "max_episode_steps" => c.max_episode_steps = count(&v, key)?,
            "target" => c.target = convert::floats::<3>(&v, key)?,
            "init_position" => c.spread.position = float(&v, key)?,
            "init_velocity" => c.spread.velocity = float(&v, key)?,
            "init_tilt" => c.spread.tilt = float(&v, key)?,
            "init_yaw" => c.spread.yaw = float(&v, key)?,
            "init_body_rate" => c.spread.body_rate = float(&v, key)?,
            "max_distance" => c.max_distance = float(&v, key)?,
            "max_body_rate" => c.max_body_rate = float(&v, key)?,
            "max_tilt" => c.max_tilt = float(&v, key)?,
            "trajectory" => {
                shape = v.extract().map_err(|_| {
                    errors::scenario(format!(
                        "trajectory = {v}: expected \"circle\" or \"lemniscate\""
                    ))
                })?
            }
            "trajectory_radius" => radius = Some(float(&v, key)?),
            "trajectory_period" => period = Some(float(&v, key)?),
            "reward" => {
                for (wk, wv) in dict(&v, key)?.iter() {
                    let name: String = wk.extract()?;
                    let full = format!("reward.{name}");
                    let x = float(&wv, &full)?;
                    let w = &mut c.reward;
                    match name.as_str() {
                        "alive" => w.alive = x,
                        "position" => w.position = x,
                        "velocity" => w.velocity = x,
                        "tilt" => w.tilt = x,
                        "body_rate" => w.body_rate = x,
                        "action_change" => w.action_change = x,
                        "crash" => w.crash = x,
                        _ => return Err(unknown(&full, REWARD_KEYS)),
                    }
                }
            }
            "vehicle" => vehicle = Some(v.clone()),
            "noise" => noise = Some(v.clone()),
            "wind" => wind = Some(v.clone()),
            "disturbance" => disturbance = Some(v.clone()),
            "world" => {
                world = Some(v.extract().map_err(|_| {
                    errors::scenario(format!(
                        "world = {v}: expected the path of a scenario file (str or os.PathLike)"
                    ))
                })?)
            }
            "randomize" => c.randomization = randomization(dict(&v, key)?)?,
            _ => return Err(unknown(key, KEYS)),
        }
    }
    let (radius, period) = (radius.unwrap_or(1.0), period.unwrap_or(8.0));
    c.trajectory = match shape.as_str() {
        "circle" => Trajectory::Circle { radius, period },
        "lemniscate" => Trajectory::Lemniscate { radius, period },
        other => {
            return Err(errors::scenario(format!(
                "trajectory = {other:?}: unknown trajectory; allowed: circle, lemniscate"
            )));
        }
    };
    let tables = [
        ("vehicle", vehicle.as_ref()),
        ("noise", noise.as_ref()),
        ("wind", wind.as_ref()),
        ("disturbance", disturbance.as_ref()),
    ];
    let given: Vec<&str> = tables
        .iter()
        .filter(|(_, v)| v.is_some())
        .map(|(k, _)| *k)
        .collect();
    if let Some(path) = world {
        // A scenario file's world: its `[vehicle]`, `[noise]`, `[wind]` and
        // `[[disturbance]]`, validated as `quad check` would (errors name
        // the file, line and column).
        if !given.is_empty() {
            return Err(errors::scenario(format!(
                "world and {}: the world's scenario file gives its [vehicle], [noise], [wind] \
                 and [[disturbance]]; give either `world` or those tables",
                given.join(", ")
            )));
        }
        // A world file may be a whole scenario or only its tables.
        let plan = quad_scenario::Document::load(&path)
            .and_then(|d| d.plan_tables())
            .map_err(|e| crate::errors::from_scenario(&e))?;
        c.fly_in(&plan.setup);
    } else if !given.is_empty() {
        // The scenario's tables, validated as a scenario's (errors name
        // `vehicle.mass`, `noise.position.sigma`, `disturbance[0].end`).
        let plan = convert::partial_plan("<env>", &tables)?;
        c.fly_in(&plan.setup);
    }
    c.validate().map_err(|e| env_error(&e))?;
    Ok(c)
}

fn randomization(d: &Bound<'_, PyDict>) -> PyResult<Randomization> {
    let mut r = Randomization::default();
    for (k, v) in d.iter() {
        let name: String = k.extract()?;
        let full = format!("randomize.{name}");
        let l = Some(law(&v, &full)?);
        match name.as_str() {
            "mass" => r.mass = l,
            "inertia" => r.inertia = l,
            "thrust_coefficient" => r.thrust_coefficient = l,
            "torque_coefficient" => r.torque_coefficient = l,
            "drag_coefficient" => r.drag_coefficient = l,
            "motor_time_constant" => r.motor_time_constant = l,
            "wind_speed" => r.wind_speed = l,
            "sensor_noise" => r.sensor_noise = l,
            _ => return Err(unknown(&full, RANDOMIZE_KEYS)),
        }
    }
    Ok(r)
}

/// An action argument: 4 numbers, taken as float32 (the action space's
/// dtype), so that a single env and a vector env see the same values.
fn action(value: &Bound<'_, PyAny>) -> PyResult<[f64; 4]> {
    if let Ok(a) = value.cast::<PyArray1<f32>>() {
        let a = a.readonly();
        if let Ok(s) = a.as_slice() {
            if s.len() == 4 {
                return Ok([s[0] as f64, s[1] as f64, s[2] as f64, s[3] as f64]);
            }
        }
    }
    let a = convert::floats::<4>(value, "action")?;
    Ok(a.map(|x| x as f32 as f64))
}

fn bounds<'py>(
    py: Python<'py>,
    c: &EnvConfig,
) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
    let (low, high) = observation_bounds(c.max_distance);
    (
        PyArray1::from_slice(py, &low),
        PyArray1::from_slice(py, &high),
    )
}

/// Position, rotation matrix and reference position.
type Pose<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
);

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

/// `config`'s arguments as `NativeEnv` and `NativeVecEnv` take them, and
/// the seed (0 by default).
fn config_args(
    task: Option<&Bound<'_, PyAny>>,
    action_mode: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
) -> PyResult<(EnvConfig, u64)> {
    let task = args::optional_string(task, "task")?.unwrap_or_else(|| "hover".into());
    let mode = args::optional_string(action_mode, "action_mode")?.unwrap_or_else(|| "rotor".into());
    let kwargs = match kwargs.filter(|k| !k.is_none()) {
        Some(k) => Some(k.cast::<PyDict>().map_err(|_| {
            errors::argument(format!("kwargs = {}: expected a dict", args::shown(k)))
        })?),
        None => None,
    };
    let seed = convert::seed(seed, "seed")?.unwrap_or(0);
    Ok((config(&task, &mode, kwargs)?, seed))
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
