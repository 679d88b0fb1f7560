//! A Python object as quad-control's `FlightController<f64>`: the
//! controller of `quadsim.run(scenario, controller=obj)` and of a sweep's
//! `controller=factory`, flown by quad-sim's loop like a built-in kind.
//!
//! quadsim's own interface (docs/your-controller.md): the loop calls
//! `update_outer(t, measurement, setpoint)` at the outer rate and
//! `update_inner(t, measurement)` at the inner rate, or `update(t,
//! measurement, setpoint)` at the inner rate when the object has no
//! `update_inner`. `measurement` is a new float64 array `(12,)` of
//! quad-control's `Measurement` (x, y, z, vx, vy, vz, roll, pitch, yaw, p,
//! q, r; ARCHITECTURE.md's frames), `setpoint` a [`PySetpoint`]. The inner
//! update returns four rotor speeds (rad/s, a sequence), or a dict with
//! `rotor_speeds`, or `thrust` (N) and `moments` (N·m, body frame) which
//! quad-control's `allocate` turns into rotor speeds, and optionally
//! `attitude_reference` (rad, logged), `status` (a dict of quad-control's
//! `Status` flags by name, logged in the `status` column with the
//! allocation's) and `signals` (a dict of the floats named by the object's
//! `channels`, logged after `wind_z`).
//!
//! The GIL is held only for the calls: the loop runs without it. An
//! update that raises, returns what is not a command (a NaN, the wrong
//! shape or keys) or takes longer than the timeout is a fault
//! ([`FlightController::fault`]): the controller holds the minimum rotor
//! speed from then on, calls Python no more, and keeps the exception for
//! the front end, which raises `ControllerError` from it (or the
//! `KeyboardInterrupt` itself).

use std::collections::HashSet;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use numpy::PyArray1;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyString, PyTuple};
use quad_control::allocation::{allocate, wrench};
use quad_control::telemetry::MAX_CHANNELS;
use quad_control::{
    AttitudeReference, Channel, Command, FlightController, Measurement, ModelParams,
    PositionReference, Setpoint, Status,
};
use quad_sim::Timing;

use crate::errors;

/// How a faulted Python controller's exception reaches the front end.
#[derive(Debug)]
pub(crate) enum Caught {
    /// The exception the update raised (an `Exception`).
    Error(PyErr),
    /// A `KeyboardInterrupt` (or another `BaseException`, `SystemExit`),
    /// raised again as it is.
    Interrupt(PyErr),
}

/// The exception of a faulted controller, shared with the front end that
/// built it (the controller itself is moved into the loop).
pub(crate) type Slot = Arc<Mutex<Option<Caught>>>;

/// What the front end passes besides the object.
#[derive(Clone, Debug)]
pub(crate) struct Options {
    /// The controller's name in errors (`module:Class`, or the object's type).
    pub name: String,
    /// Longest wall time one update may take.
    pub timeout: Option<Duration>,
}

/// The set-point the loop's guidance gives the controller (quad-control's
/// `Setpoint`), read-only: `mode` is `"position"`, `"attitude"` or
/// `"off"`; a position set-point has `position`, `velocity`,
/// `acceleration` (world frame, m, m/s, m/s²), `yaw`, `yaw_rate`,
/// `yaw_acceleration` (rad, rad/s, rad/s²); an attitude set-point
/// `attitude`, `attitude_rate`, `attitude_acceleration` (Z-Y-X Euler
/// angles and their derivatives) and `z`, `z_rate`, `z_acceleration`. The
/// fields of the other mode are None.
#[pyclass(name = "Setpoint", module = "quadsim", frozen)]
pub struct PySetpoint {
    setpoint: Setpoint<f64>,
}

impl PySetpoint {
    fn position(&self) -> Option<&PositionReference<f64>> {
        match &self.setpoint {
            Setpoint::Position(r) => Some(r),
            _ => None,
        }
    }

    fn attitude_ref(&self) -> Option<&AttitudeReference<f64>> {
        match &self.setpoint {
            Setpoint::Attitude(r) => Some(r),
            _ => None,
        }
    }
}

fn array<'py>(py: Python<'py>, v: Option<[f64; 3]>) -> Option<Bound<'py, PyArray1<f64>>> {
    v.map(|v| PyArray1::from_slice(py, &v))
}

#[pymethods]
impl PySetpoint {
    /// `"position"`, `"attitude"` or `"off"` (motors off).
    #[getter]
    fn mode(&self) -> &'static str {
        match self.setpoint {
            Setpoint::Position(_) => "position",
            Setpoint::Attitude(_) => "attitude",
            Setpoint::MotorsOff => "off",
        }
    }

    /// Desired position `[x, y, z]`, m (position mode).
    #[getter(position)]
    fn get_position<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        array(py, self.position().map(|r| r.position))
    }

    /// Desired velocity, m/s (position mode).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        array(py, self.position().map(|r| r.velocity))
    }

    /// Desired acceleration, m/s² (position mode).
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        array(py, self.position().map(|r| r.acceleration))
    }

    /// Desired yaw ψ_d, rad (position mode).
    #[getter]
    fn yaw(&self) -> Option<f64> {
        self.position().map(|r| r.yaw)
    }

    /// Desired yaw rate, rad/s (position mode).
    #[getter]
    fn yaw_rate(&self) -> Option<f64> {
        self.position().map(|r| r.yaw_rate)
    }

    /// Desired yaw acceleration, rad/s² (position mode).
    #[getter]
    fn yaw_acceleration(&self) -> Option<f64> {
        self.position().map(|r| r.yaw_acceleration)
    }

    /// Desired Euler angles `[roll, pitch, yaw]`, rad (attitude mode).
    #[getter]
    fn attitude<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        array(py, self.attitude_ref().map(|r| r.attitude))
    }

    /// Desired Euler-angle rates, rad/s (attitude mode).
    #[getter]
    fn attitude_rate<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        array(py, self.attitude_ref().map(|r| r.attitude_rate))
    }

    /// Desired Euler-angle accelerations, rad/s² (attitude mode).
    #[getter]
    fn attitude_acceleration<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        array(py, self.attitude_ref().map(|r| r.attitude_acceleration))
    }

    /// Desired altitude, m (attitude mode).
    #[getter]
    fn z(&self) -> Option<f64> {
        self.attitude_ref().map(|r| r.z)
    }

    /// Desired vertical velocity, m/s (attitude mode).
    #[getter]
    fn z_rate(&self) -> Option<f64> {
        self.attitude_ref().map(|r| r.z_rate)
    }

    /// Desired vertical acceleration, m/s² (attitude mode).
    #[getter]
    fn z_acceleration(&self) -> Option<f64> {
        self.attitude_ref().map(|r| r.z_acceleration)
    }

    fn __repr__(&self) -> String {
        match &self.setpoint {
            Setpoint::Position(r) => format!(
                "Setpoint(mode='position', position={:?}, yaw={})",
                r.position, r.yaw
            ),
            Setpoint::Attitude(r) => format!(
                "Setpoint(mode='attitude', attitude={:?}, z={})",
                r.attitude, r.z
            ),
            Setpoint::MotorsOff => "Setpoint(mode='off')".to_owned(),
        }
    }
}

/// The telemetry channels named by a controller's `channels`, interned:
/// the loop's layout holds `&'static` channels, so each distinct list is
/// leaked once for the life of the process (a sweep of a thousand runs of
/// one controller leaks one list, not a thousand).
// NOTE: rather than a `Layout` that owns its channels: the layout is
// `Copy` and `&'static` through quad-sim, quad-output and the sweeps, and
// a Python controller's list is known when it is built, before the run.
pub(crate) fn intern(channels: Vec<(String, String, String)>) -> &'static [Channel] {
    static LISTS: Mutex<Vec<&'static [Channel]>> = Mutex::new(Vec::new());
    let mut lists = LISTS.lock().unwrap_or_else(PoisonError::into_inner);
    let same = |list: &&&'static [Channel]| {
        list.len() == channels.len()
            && list
                .iter()
                .zip(&channels)
                .all(|(c, (n, u, d))| c.name == n && c.unit == u && c.doc == d)
    };
    if let Some(list) = lists.iter().find(same) {
        return list;
    }
    let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
    let list: &'static [Channel] = Box::leak(
        channels
            .into_iter()
            .map(|(n, u, d)| Channel::new(leak(n), leak(u), leak(d)))
            .collect::<Vec<_>>()
            .into_boxed_slice(),
    );
    lists.push(list);
    list
}

/// The channels a controller object declares (`channels`: names, or
/// `(name, unit[, meaning])` tuples), checked.
fn declared_channels(object: &Bound<'_, PyAny>, name: &str) -> PyResult<&'static [Channel]> {
    let Ok(declared) = object.getattr("channels") else {
        return Ok(&[]);
    };
    if declared.is_none() {
        return Ok(&[]);
    }
    let bad = |what: String| errors::argument(format!("controller {name}: channels: {what}"));
    let mut out = Vec::new();
    let mut seen = HashSet::new();
    for item in declared
        .try_iter()
        .map_err(|_| bad("expected a list of names or of (name, unit, meaning) tuples".into()))?
    {
        let item = item?;
        let (n, u, d): (String, String, String) = if item.is_instance_of::<PyString>() {
            (item.extract()?, "1".into(), String::new())
        } else if let Ok((n, u)) = item.extract::<(String, String)>() {
            (n, u, String::new())
        } else if let Ok(t) = item.extract::<(String, String, String)>() {
            t
        } else {
            return Err(bad(format!(
                "{}: expected a name or a (name, unit, meaning) tuple",
                crate::args::shown(&item)
            )));
        };
        let ok = !n.is_empty()
            && n.chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            && !n.starts_with(|c: char| c.is_ascii_digit());
        if !ok {
            return Err(bad(format!(
                "{n:?} is not a channel name (lower case letters, digits and _)"
            )));
        }
        if quad_sim::channels::core_index(&n).is_some() {
            return Err(bad(format!("{n:?} is one of quadsim's own channels")));
        }
        if !seen.insert(n.clone()) {
            return Err(bad(format!("{n:?} is named twice")));
        }
        out.push((n, u, d));
    }
    if out.len() > MAX_CHANNELS {
        return Err(bad(format!(
            "{} channels; at most {MAX_CHANNELS}",
            out.len()
        )));
    }
    Ok(intern(out))
}

/// A Python object flown as a `FlightController<f64>`.
pub(crate) struct PyController {
    name: String,
    outer: Option<Py<PyAny>>,
    inner: Py<PyAny>,
    reset: Option<Py<PyAny>>,
    /// `update(t, measurement, setpoint)` rather than `update_inner(t,
    /// measurement)`.
    one_rate: bool,
    model: ModelParams<f64>,
    channels: &'static [Channel],
    telemetry: Vec<f64>,
    setpoint: Setpoint<f64>,
    /// The `Setpoint` object of `setpoint`, made once per outer update.
    setpoint_object: Option<Py<PySetpoint>>,
    inner_tick: u64,
    timing: Timing,
    timeout: Option<Duration>,
    idle: Command<f64>,
    fault: Option<String>,
    slot: Slot,
}

impl PyController {
    /// The controller of `object` for a run of `timing`, its rotor limits
    /// from `model`; the slot receives its exception if it faults.
    pub(crate) fn new(
        object: &Bound<'_, PyAny>,
        model: ModelParams<f64>,
        timing: Timing,
        options: Options,
    ) -> PyResult<(Self, Slot)> {
        let name = options.name;
        let method = |n: &str| -> PyResult<Option<Py<PyAny>>> {
            match object.getattr(n) {
                Ok(m) if m.is_callable() => Ok(Some(m.unbind())),
                Ok(_) => Err(errors::argument(format!(
                    "controller {name}: `{n}` is not a method"
                ))),
                Err(_) => Ok(None),
            }
        };
        let (outer, inner, one_rate) = match (method("update_inner")?, method("update")?) {
            (Some(inner), _) => (method("update_outer")?, inner, false),
            (None, Some(update)) => (None, update, true),
            (None, None) => {
                return Err(errors::argument(format!(
                    "controller {name}: expected an object with `update(t, measurement, setpoint)` \
                     or `update_outer(t, measurement, setpoint)` and `update_inner(t, measurement)` \
                     (quadsim's interface), or RotorPy's `update(t, state, flat_output)` with \
                     interface=\"rotorpy\"; got {}",
                    crate::args::shown(object)
                )));
            }
        };
        let channels = declared_channels(object, &name)?;
        let reset = method("reset")?;
        let slot: Slot = Arc::default();
        let idle = Command {
            rotor_speed: [model.rotor_speed_min; 4],
            u: wrench(&model, [model.rotor_speed_min; 4]),
            status: Status {
                motors_off: true,
                ..Status::default()
            },
            ..Command::default()
        };
        Ok((
            Self {
                name,
                outer,
                inner,
                reset,
                one_rate,
                model,
                channels,
                telemetry: vec![0.0; channels.len()],
                setpoint: Setpoint::MotorsOff,
                setpoint_object: None,
                inner_tick: 0,
                timing,
                timeout: options.timeout,
                idle,
                fault: None,
                slot: Arc::clone(&slot),
            },
            slot,
        ))
    }

    /// Simulated time of the current control tick, s: the loop's own
    /// (`step × plant_dt`, the step of inner tick `n` being `n ×
    /// inner_every`).
    fn time(&self) -> f64 {
        (self.inner_tick * u64::from(self.timing.inner_every)) as f64 * self.timing.plant_dt
    }

    fn fail(&mut self, what: String, caught: Option<Caught>) {
        self.fault = Some(format!(
            "controller {} at t = {:.3} s: {what}",
            self.name,
            self.time()
        ));
        if let Some(c) = caught {
            *self.slot.lock().unwrap_or_else(PoisonError::into_inner) = Some(c);
        }
    }

    /// Calls `method` with `args` (the GIL held), timing it; `Err` is what
    /// went wrong, for [`PyController::fail`].
    fn invoke<'py>(
        &self,
        py: Python<'py>,
        which: &str,
        method: &Py<PyAny>,
        args: Bound<'py, PyTuple>,
    ) -> Result<Bound<'py, PyAny>, Failure> {
        let start = Instant::now();
        let returned = method.bind(py).call1(args);
        let elapsed = start.elapsed();
        let value = returned.map_err(|e| {
            let text = format!("{which} raised {e}");
            if e.is_instance_of::<PyException>(py) {
                (text, Some(Caught::Error(e)))
            } else {
                (
                    format!("{which} was interrupted"),
                    Some(Caught::Interrupt(e)),
                )
            }
        })?;
        if let Some(limit) = self.timeout.filter(|l| elapsed > *l) {
            return Err((
                format!(
                    "{which} took {:.3} s, longer than the timeout of {:.3} s",
                    elapsed.as_secs_f64(),
                    limit.as_secs_f64()
                ),
                None,
            ));
        }
        Ok(value)
    }

    fn measurement_array<'py>(py: Python<'py>, m: &Measurement<f64>) -> Bound<'py, PyArray1<f64>> {
        let mut v = [0.0; 12];
        v[0..3].copy_from_slice(&m.position);
        v[3..6].copy_from_slice(&m.velocity);
        v[6..9].copy_from_slice(&m.attitude);
        v[9..12].copy_from_slice(&m.body_rate);
        PyArray1::from_slice(py, &v)
    }

    fn setpoint_object(&mut self, py: Python<'_>) -> PyResult<Py<PySetpoint>> {
        if let Some(s) = &self.setpoint_object {
            return Ok(s.clone_ref(py));
        }
        let s = Py::new(
            py,
            PySetpoint {
                setpoint: self.setpoint,
            },
        )?;
        self.setpoint_object = Some(s.clone_ref(py));
        Ok(s)
    }

    /// Reads an inner update's return value into a command and the
    /// telemetry.
    fn command(&mut self, value: &Bound<'_, PyAny>) -> Result<Command<f64>, String> {
        let four = |v: &Bound<'_, PyAny>, what: &str| -> Result<[f64; 4], String> {
            floats::<4>(v).map_err(|got| format!("returned {what} {got}: expected 4 numbers"))
        };
        let mut attitude_reference = [0.0; 3];
        let mut flags = Status::default();
        let command = if let Ok(d) = value.cast::<PyDict>() {
            let mut speeds = None;
            let mut thrust = None;
            let mut moments = None;
            for (k, v) in d.iter() {
                let key: String = k.extract().map_err(|_| {
                    format!("returned a dict with the key {}", crate::args::shown(&k))
                })?;
                match key.as_str() {
                    "rotor_speeds" => speeds = Some(four(&v, "rotor_speeds")?),
                    "thrust" => {
                        thrust = Some(v.extract::<f64>().map_err(|_| {
                            format!(
                                "returned thrust {}: expected a number (N)",
                                crate::args::shown(&v)
                            )
                        })?);
                    }
                    "moments" => {
                        moments = Some(floats::<3>(&v).map_err(|got| {
                            format!("returned moments {got}: expected 3 numbers (N·m)")
                        })?);
                    }
                    "attitude_reference" => {
                        attitude_reference = floats::<3>(&v).map_err(|got| {
                            format!("returned attitude_reference {got}: expected 3 numbers (rad)")
                        })?;
                    }
                    "signals" => self.signals(&v)?,
                    "status" => flags = status_flags(&v)?,
                    other => {
                        return Err(format!(
                            "returned a dict with the key {other:?}; the keys are \
                             \"rotor_speeds\" (rad/s), or \"thrust\" (N) and \"moments\" (N·m), \
                             and \"signals\", \"attitude_reference\", \"status\""
                        ));
                    }
                }
            }
            match (speeds, thrust, moments) {
                (Some(w), None, None) => self.rotor_command(w)?,
                (None, Some(t), Some(m)) => self.wrench_command([t, m[0], m[1], m[2]])?,
                _ => {
                    return Err(
                        "returned a dict without one command: give \"rotor_speeds\" (4 numbers, rad/s), \
                         or \"thrust\" (N) and \"moments\" (3 numbers, N·m)"
                            .to_owned(),
                    );
                }
            }
        } else if value.is_none() {
            return Err("returned None: expected 4 rotor speeds (rad/s) or a dict".to_owned());
        } else {
            self.rotor_command(four(value, "")?)?
        };
        if !attitude_reference.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "returned attitude_reference {attitude_reference:?}: not finite"
            ));
        }
        let status = Status::from_bits(command.status.bits() | flags.bits());
        Ok(Command {
            attitude_reference,
            status,
            ..command
        })
    }

    fn rotor_command(&self, w: [f64; 4]) -> Result<Command<f64>, String> {
        if !w.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "returned rotor speeds {w:?}: not finite (NaN or infinite)"
            ));
        }
        let (lo, hi) = (self.model.rotor_speed_min, self.model.rotor_speed_max);
        let clamped = w.map(|v| v.clamp(lo, hi));
        let saturated = clamped != w;
        Ok(Command {
            rotor_speed: clamped,
            u: wrench(&self.model, clamped),
            status: Status {
                rotor_saturated: saturated,
                ..Status::default()
            },
            ..Command::default()
        })
    }

    fn wrench_command(&self, u: [f64; 4]) -> Result<Command<f64>, String> {
        if !u.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "returned thrust and moments {u:?}: not finite (NaN or infinite)"
            ));
        }
        let a = allocate(&self.model, u);
        Ok(Command {
            rotor_speed: a.rotor_speed,
            u: a.u,
            status: Status {
                thrust_saturated: a.thrust_saturated,
                rotor_saturated: a.rotor_saturated,
                roll_pitch_reduced: a.roll_pitch_reduced,
                yaw_reduced: a.yaw_reduced,
                ..Status::default()
            },
            ..Command::default()
        })
    }

    fn signals(&mut self, v: &Bound<'_, PyAny>) -> Result<(), String> {
        let d = v.cast::<PyDict>().map_err(|_| {
            format!(
                "returned signals {}: expected a dict of floats",
                crate::args::shown(v)
            )
        })?;
        for (k, v) in d.iter() {
            let key: String = k.extract().unwrap_or_default();
            let Some(i) = self.channels.iter().position(|c| c.name == key) else {
                let declared: Vec<&str> = self.channels.iter().map(|c| c.name).collect();
                return Err(format!(
                    "returned the signal {}, which its `channels` do not declare (they are {declared:?})",
                    crate::args::shown(&k)
                ));
            };
            let x: f64 = v.extract().map_err(|_| {
                format!(
                    "returned the signal {key:?} = {}: expected a number",
                    crate::args::shown(&v)
                )
            })?;
            if !x.is_finite() {
                return Err(format!(
                    "returned the signal {key:?} = {x}: not finite (NaN or infinite)"
                ));
            }
            self.telemetry[i] = x;
        }
        Ok(())
    }

    /// While the motors are off no update is called: the signals are
    /// checked now and then, so that Ctrl-C stops a run that waits on the
    /// ground.
    fn check_signals(&mut self) {
        if self.inner_tick % 256 != 0 {
            return;
        }
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            self.fail("interrupted".into(), Some(Caught::Interrupt(e)));
        }
    }
}

/// The flags of quad-control's `Status` a controller reports (`{"tilt_limited":
/// True}`; logged in the `status` column, OR'd with the allocation's).
fn status_flags(v: &Bound<'_, PyAny>) -> Result<Status, String> {
    const NAMES: [&str; 10] = [
        "thrust_saturated",
        "rotor_saturated",
        "roll_pitch_reduced",
        "yaw_reduced",
        "tilt_limited",
        "non_finite_input",
        "input_clamped",
        "attitude_singular",
        "invalid_time_step",
        "motors_off",
    ];
    let d = v.cast::<PyDict>().map_err(|_| {
        format!(
            "returned status {}: expected a dict of flags",
            crate::args::shown(v)
        )
    })?;
    let mut bits = 0u32;
    for (k, on) in d.iter() {
        let key: String = k.extract().unwrap_or_default();
        let Some(i) = NAMES.iter().position(|n| *n == key) else {
            return Err(format!(
                "returned the status flag {}; the flags are {NAMES:?}",
                crate::args::shown(&k)
            ));
        };
        if on.is_truthy().map_err(|e| e.to_string())? {
            bits |= 1 << i;
        }
    }
    Ok(Status::from_bits(bits))
}

/// `value` as N floats (a sequence or an array of N numbers), or what it
/// was.
fn floats<const N: usize>(value: &Bound<'_, PyAny>) -> Result<[f64; N], String> {
    if let Ok(v) = value.extract::<[f64; N]>() {
        return Ok(v);
    }
    let shape = value
        .getattr("shape")
        .ok()
        .map(|s| format!(" of shape {}", crate::args::shown(&s)))
        .unwrap_or_default();
    Err(format!("{}{shape}", crate::args::shown(value)))
}

/// What went wrong in a call, and the exception if it raised.
type Failure = (String, Option<Caught>);

fn called(e: PyErr) -> Failure {
    ("could not be called".to_owned(), Some(Caught::Error(e)))
}

impl FlightController<f64> for PyController {
    fn update_outer(&mut self, meas: &Measurement<f64>, setpoint: &Setpoint<f64>, _dt: f64) {
        if self.fault.is_some() {
            return;
        }
        let was_off = matches!(self.setpoint, Setpoint::MotorsOff);
        if *setpoint != self.setpoint {
            self.setpoint = *setpoint;
            self.setpoint_object = None;
        }
        if matches!(setpoint, Setpoint::MotorsOff) {
            if !was_off {
                self.reset();
            }
            return;
        }
        if self.outer.is_none() {
            return;
        }
        let t = self.time();
        let result = Python::attach(|py| -> Result<(), Failure> {
            let s = self.setpoint_object(py).map_err(called)?;
            let args = PyTuple::new(
                py,
                [
                    PyFloat::new(py, t).into_any(),
                    Self::measurement_array(py, meas).into_any(),
                    s.into_bound(py).into_any(),
                ],
            )
            .map_err(called)?;
            let outer = self.outer.as_ref().expect("checked above");
            self.invoke(py, "update_outer", outer, args)?;
            Ok(())
        });
        if let Err((what, caught)) = result {
            self.fail(what, caught);
        }
    }

    fn update_inner(&mut self, meas: &Measurement<f64>, _dt: f64) -> Command<f64> {
        if self.fault.is_some() {
            return self.idle;
        }
        if matches!(self.setpoint, Setpoint::MotorsOff) {
            self.check_signals();
            self.inner_tick += 1;
            return self.idle;
        }
        let t = self.time();
        let which = if self.one_rate {
            "update"
        } else {
            "update_inner"
        };
        let result = Python::attach(|py| -> Result<Command<f64>, Failure> {
            let t = PyFloat::new(py, t).into_any();
            let m = Self::measurement_array(py, meas).into_any();
            let args = if self.one_rate {
                let s = self.setpoint_object(py).map_err(called)?;
                PyTuple::new(py, [t, m, s.into_bound(py).into_any()])
            } else {
                PyTuple::new(py, [t, m])
            }
            .map_err(called)?;
            let value = self.invoke(py, which, &self.inner, args)?;
            self.command(&value)
                .map_err(|what| (format!("{which} {what}"), None))
        });
        let command = match result {
            Ok(c) => c,
            Err((what, caught)) => {
                self.fail(what, caught);
                self.idle
            }
        };
        self.inner_tick += 1;
        command
    }

    fn reset(&mut self) {
        if self.fault.is_some() {
            return;
        }
        self.telemetry.fill(0.0);
        let Some(reset) = &self.reset else {
            return;
        };
        let result = Python::attach(|py| {
            self.invoke(py, "reset", reset, PyTuple::empty(py))
                .map(|_| ())
        });
        if let Err((what, caught)) = result {
            self.fail(what, caught);
        }
    }

    fn model(&self) -> &ModelParams<f64> {
        &self.model
    }

    fn telemetry_channels(&self) -> &'static [Channel] {
        self.channels
    }

    fn telemetry(&self) -> &[f64] {
        &self.telemetry
    }

    fn fault(&self) -> Option<&str> {
        self.fault.as_deref()
    }
}

/// Which interface a Python controller speaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Interface {
    /// quadsim's own (this module's doc).
    Quadsim,
    /// RotorPy's `update(t, state, flat_output)`, through
    /// `quadsim.rotorpy.adapt`.
    Rotorpy,
}

/// A Python controller to fly, as `run`'s and a sweep's arguments give it.
pub(crate) struct Request {
    /// The object (for `run`) or the factory (for a sweep).
    pub object: Py<PyAny>,
    /// `None`: RotorPy's for an object of a `rotorpy` module, else quadsim's.
    pub interface: Option<Interface>,
    /// RotorPy's control abstraction (`cmd_motor_speeds`, ...).
    pub abstraction: Option<String>,
    /// Longest wall time of one update.
    pub timeout: Option<Duration>,
}

impl Request {
    /// The request of `run(..., controller=, interface=, abstraction=,
    /// timeout=)`, `None` without a controller.
    pub(crate) fn from_args(
        controller: Option<&Bound<'_, PyAny>>,
        interface: Option<&Bound<'_, PyAny>>,
        abstraction: Option<&Bound<'_, PyAny>>,
        timeout: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Option<Self>> {
        let interface = match crate::args::optional_string(interface, "interface")?.as_deref() {
            None => None,
            Some("quadsim") => Some(Interface::Quadsim),
            Some("rotorpy") => Some(Interface::Rotorpy),
            Some(other) => {
                return Err(errors::argument(format!(
                    "interface = {other:?}: expected \"quadsim\" or \"rotorpy\""
                )));
            }
        };
        let abstraction = crate::args::optional_string(abstraction, "abstraction")?;
        let timeout = crate::args::optional_float(timeout, "timeout")?;
        let timeout = match timeout {
            None => None,
            Some(t) if t > 0.0 && t.is_finite() => Some(Duration::from_secs_f64(t)),
            Some(t) => {
                return Err(errors::argument(format!(
                    "timeout = {t}: expected a positive number of seconds"
                )));
            }
        };
        let Some(object) = controller.filter(|c| !c.is_none()) else {
            if interface.is_some() || abstraction.is_some() || timeout.is_some() {
                return Err(errors::argument(
                    "interface, abstraction and timeout apply to a Python controller: give controller=",
                ));
            }
            return Ok(None);
        };
        if abstraction.is_some() && interface == Some(Interface::Quadsim) {
            return Err(errors::argument(
                "abstraction: RotorPy's control abstractions apply to interface=\"rotorpy\"; \
                 quadsim's interface returns rotor speeds, or thrust and moments",
            ));
        }
        Ok(Some(Self {
            object: object.clone().unbind(),
            interface,
            abstraction,
            timeout,
        }))
    }

    /// The request of the controller a scenario names (`controller.kind =
    /// "python"`): the object built (for a run) or its factory (for a
    /// sweep), by `quadsim._entry`.
    pub(crate) fn named(
        py: Python<'_>,
        named: &quad_scenario::controller::PythonController,
        factory: bool,
    ) -> PyResult<Self> {
        let args = serde_json::to_value(&named.args)
            .map_err(|e| errors::scenario(format!("controller.args: {e}")))?;
        let args = crate::convert::from_json(py, &args)?;
        let entry = py.import("quadsim._entry")?;
        let object = entry
            .getattr(if factory { "factory" } else { "build" })?
            .call1((named.entry.as_str(), args))?;
        Ok(Self {
            object: object.unbind(),
            interface: None,
            abstraction: None,
            timeout: None,
        })
    }

    /// The controller of `object` (this request's object, or what its
    /// factory made) for a run of `scenario`'s `plan`.
    pub(crate) fn build(
        &self,
        object: &Bound<'_, PyAny>,
        scenario: &crate::scenario::Scenario,
        plan: &quad_scenario::Plan,
    ) -> PyResult<(PyController, Slot)> {
        let py = object.py();
        let name = crate::result::controller_name(object);
        let module = name.split(':').next().unwrap_or_default().to_owned();
        let rotorpy = match self.interface {
            Some(i) => i == Interface::Rotorpy,
            None => module == "rotorpy" || module.starts_with("rotorpy."),
        };
        let adapted;
        let object = if rotorpy {
            let scenario = Py::new(py, scenario.clone())?;
            adapted = py.import("quadsim.rotorpy")?.getattr("adapt")?.call1((
                object,
                scenario,
                self.abstraction.as_deref().unwrap_or("cmd_motor_speeds"),
            ))?;
            &adapted
        } else {
            object
        };
        PyController::new(
            object,
            *plan.setup.controller.model(),
            plan.setup.timing,
            Options {
                name: format!("`{name}`"),
                timeout: self.timeout,
            },
        )
    }
}

impl Request {
    /// The controller of `object` (quadsim's interface) for a sweep run of
    /// `plan`.
    pub(crate) fn build_for_sweep(
        &self,
        object: &Bound<'_, PyAny>,
        plan: &quad_scenario::Plan,
    ) -> PyResult<(PyController, Slot)> {
        PyController::new(
            object,
            *plan.setup.controller.model(),
            plan.setup.timing,
            Options {
                name: format!("`{}`", crate::result::controller_name(object)),
                timeout: self.timeout,
            },
        )
    }
}

/// Flies `plan` with `controller` through quad-sim's loop and evaluation
/// (`flight::fly_with`, the GIL released between the controller's calls),
/// raising its fault as `ControllerError` (or the `KeyboardInterrupt`).
pub(crate) fn fly(
    py: Python<'_>,
    plan: &quad_scenario::Plan,
    origin: &str,
    controller: PyController,
    slot: &Slot,
) -> PyResult<quad_sim::Flight> {
    let evaluation = plan.evaluation();
    let flown = py.detach(|| {
        let never = std::sync::atomic::AtomicBool::new(false);
        quad_sim::flight::fly_with(
            &plan.setup,
            &evaluation,
            Box::new(controller),
            |_| {},
            &never,
        )
    });
    match flown {
        Ok(flight) => Ok(flight.expect("a run that is never stopped ends or faults")),
        Err(quad_sim::SetupError::Fault(fault)) => {
            let caught = slot.lock().unwrap_or_else(PoisonError::into_inner).take();
            Err(match caught {
                Some(Caught::Interrupt(e)) => e,
                Some(Caught::Error(e)) => errors::controller(py, fault.message, Some(e)),
                None => errors::controller(py, fault.message, None),
            })
        }
        Err(e) => Err(errors::from_setup(origin, &e)),
    }
}

/// The CSV columns of `columns` (row indices of a run of `from`'s layout)
/// in a run of `to`'s: quadsim's own channels stay, a telemetry channel is
/// found by name, and the default (every channel) stays every channel.
pub(crate) fn remap_columns(
    from: quad_sim::channels::Layout,
    to: quad_sim::channels::Layout,
    columns: &[usize],
) -> PyResult<Vec<usize>> {
    if columns.iter().copied().eq(from.file_order()) {
        return Ok(to.file_order().collect());
    }
    columns
        .iter()
        .map(|&i| {
            let name = from.channel(i).name;
            to.index_of(name).ok_or_else(|| {
                errors::scenario(format!(
                    "output.channels: the controller logs no `{name}`; its channels are {:?}",
                    to.controller().iter().map(|c| c.name).collect::<Vec<_>>()
                ))
            })
        })
        .collect()
}

/// `_run_info(scenario) -> dict`: what a pure-Python controller adapter
/// (`quadsim.rotorpy`) needs of a scenario: the plant's `vehicle`
/// (quad-model's `Params`, SI units), the controller's `model` (the
/// `[controller.model]` quad-control's `ModelParams`) and the `timing`
/// (`plant_dt`, `inner_dt`, `outer_dt`, `duration`, s).
#[pyfunction]
#[pyo3(name = "_run_info")]
pub fn run_info<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = crate::scenario::resolve(scenario, &[])?;
    let plan = scenario.plan()?;
    let p = &plan.setup.plant;
    let vehicle = PyDict::new(py);
    vehicle.set_item("mass", p.mass)?;
    vehicle.set_item("gravity", p.gravity)?;
    vehicle.set_item("arm_length", p.arm_length)?;
    vehicle.set_item("inertia", [p.inertia.x, p.inertia.y, p.inertia.z])?;
    vehicle.set_item("rotor_inertia", p.rotor_inertia)?;
    vehicle.set_item("thrust_coefficient", p.thrust_coefficient)?;
    vehicle.set_item("torque_coefficient", p.torque_coefficient)?;
    vehicle.set_item("rotor_speed_min", p.rotor_speed_min)?;
    vehicle.set_item("rotor_speed_max", p.rotor_speed_max)?;
    vehicle.set_item("motor_time_constant", p.motor_time_constant)?;
    vehicle.set_item("motor_time_constant_falling", p.falling_time_constant())?;
    vehicle.set_item(
        "drag_coefficient",
        [
            p.drag_coefficient.x,
            p.drag_coefficient.y,
            p.drag_coefficient.z,
        ],
    )?;
    vehicle.set_item("drag_area", p.drag_area)?;
    vehicle.set_item("air_density", p.air_density)?;
    vehicle.set_item("rotor_radius", p.rotor_radius)?;
    vehicle.set_item("ground_effect", p.ground_effect)?;
    let m = plan.setup.controller.model();
    let model = PyDict::new(py);
    for (k, v) in [
        ("mass", m.mass),
        ("gravity", m.gravity),
        ("arm_length", m.arm_length),
        ("ixx", m.ixx),
        ("iyy", m.iyy),
        ("izz", m.izz),
        ("rotor_inertia", m.rotor_inertia),
        ("thrust_coefficient", m.thrust_coefficient),
        ("torque_coefficient", m.torque_coefficient),
        ("rotor_speed_min", m.rotor_speed_min),
        ("rotor_speed_max", m.rotor_speed_max),
    ] {
        model.set_item(k, v)?;
    }
    let t = plan.setup.timing;
    let timing = PyDict::new(py);
    timing.set_item("plant_dt", t.plant_dt)?;
    timing.set_item("inner_dt", t.inner_dt())?;
    timing.set_item("outer_dt", t.outer_dt())?;
    timing.set_item("duration", t.duration)?;
    let d = PyDict::new(py);
    d.set_item("vehicle", vehicle)?;
    d.set_item("model", model)?;
    d.set_item("timing", timing)?;
    Ok(d)
}
