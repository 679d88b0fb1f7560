//! `quadsim._quadsim.NativeEnv` and `NativeVecEnv`: quad-sim's
//! reinforcement-learning environments (`quad_env`), converted. The
//! Gymnasium classes of `quadsim.gym` wrap these.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quad_env::{
    ActionMode, EnvConfig, EnvError, Randomization, Task, Trajectory, observation_bounds,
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

mod single;
mod vector;

pub use single::NativeEnv;
pub use vector::NativeVecEnv;
