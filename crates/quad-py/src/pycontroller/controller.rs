//! [`PyController`]: a Python object flown as a `FlightController<f64>`,
//! its calls timed and their faults kept.

use std::sync::{Arc, PoisonError};
use std::time::{Duration, Instant};

use numpy::PyArray1;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyTuple};
use quad_control::allocation::wrench;
use quad_control::{
    Channel, Command, FlightController, Measurement, ModelParams, Setpoint, Status,
};
use quad_sim::Timing;

use super::channels::declared_channels;
use super::setpoint::PySetpoint;
use super::{Caught, Failure, Options, Slot, called};
use crate::errors;

/// A Python object flown as a `FlightController<f64>`.
pub(crate) struct PyController {
    name: String,
    outer: Option<Py<PyAny>>,
    inner: Py<PyAny>,
    reset: Option<Py<PyAny>>,
    /// `update(t, measurement, setpoint)` rather than `update_inner(t,
    /// measurement)`.
    one_rate: bool,
    pub(super) model: ModelParams<f64>,
    pub(super) channels: &'static [Channel],
    pub(super) telemetry: Vec<f64>,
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
