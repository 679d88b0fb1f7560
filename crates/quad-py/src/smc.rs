//! `quadsim.Smc`: quad-smc's cascaded sliding-mode controller, from Python.

use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use quad_control::{AttitudeReference, Measurement, PositionReference, Setpoint};
use quad_smc::{Controller, Output};

use crate::convert;
use crate::errors;

/// The paper's cascaded sliding-mode controller (quad-smc, f64).
///
/// `config` is `"tuned"`, `"paper"` or a dict of a scenario's `[controller]`
/// keys (`preset`, `gains`, `switching`, `tilt_max`, `model`, ...);
/// `vehicle` (the `[vehicle]` keys) is the vehicle whose parameters the
/// controller's model takes unless `config["model"]` overrides them.
#[pyclass(module = "quadsim")]
pub struct Smc {
    controller: Controller<f64>,
}

const MEASUREMENT: &str = "measurement (x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r)";

fn measurement(value: &Bound<'_, PyAny>) -> PyResult<Measurement<f64>> {
    let m = convert::floats::<12>(value, MEASUREMENT)?;
    Ok(Measurement {
        position: [m[0], m[1], m[2]],
        velocity: [m[3], m[4], m[5]],
        attitude: [m[6], m[7], m[8]],
        body_rate: [m[9], m[10], m[11]],
    })
}

const POSITION_KEYS: [&str; 6] = [
    "position",
    "velocity",
    "acceleration",
    "yaw",
    "yaw_rate",
    "yaw_acceleration",
];
const ATTITUDE_KEYS: [&str; 6] = [
    "attitude",
    "attitude_rate",
    "attitude_acceleration",
    "z",
    "z_rate",
    "z_acceleration",
];

fn setpoint(value: Option<&Bound<'_, PyAny>>) -> PyResult<Setpoint<f64>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(Setpoint::MotorsOff);
    };
    if value.is_instance_of::<PyString>() {
        let s: String = value.extract()?;
        return if s == "off" {
            Ok(Setpoint::MotorsOff)
        } else {
            Err(PyValueError::new_err(format!(
                "reference: the only string reference is \"off\", got {s:?}"
            )))
        };
    }
    let Ok(d) = value.cast::<PyDict>() else {
        let v: Vec<f64> = if value.hasattr("tolist")? {
            value.call_method0("tolist")?
        } else {
            value.clone()
        }
        .extract()
        .map_err(|_| {
            PyTypeError::new_err("reference: expected a dict, (x, y, z[, yaw]), \"off\" or None")
        })?;
        return match v[..] {
            [x, y, z] => Ok(Setpoint::Position(PositionReference::hold([x, y, z], 0.0))),
            [x, y, z, yaw] => Ok(Setpoint::Position(PositionReference::hold([x, y, z], yaw))),
            _ => Err(PyValueError::new_err(format!(
                "reference: expected (x, y, z[, yaw]), got {} numbers",
                v.len()
            ))),
        };
    };
    let keys: &[&str] = if d.contains("attitude")? {
        &ATTITUDE_KEYS
    } else {
        &POSITION_KEYS
    };
    for k in d.keys() {
        let k: String = k.extract()?;
        if !keys.contains(&k.as_str()) {
            return Err(PyValueError::new_err(format!(
                "reference: unknown key {k:?}; a position reference has {POSITION_KEYS:?}, an attitude reference {ATTITUDE_KEYS:?}"
            )));
        }
    }
    let v3 = |k: &str| -> PyResult<[f64; 3]> {
        d.get_item(k)?.map_or(Ok([0.0; 3]), |v| {
            convert::floats::<3>(&v, &format!("reference[{k:?}]"))
        })
    };
    let f = |k: &str| -> PyResult<f64> { d.get_item(k)?.map_or(Ok(0.0), |v| v.extract()) };
    if d.contains("attitude")? {
        if !d.contains("z")? {
            return Err(PyValueError::new_err(
                "reference: an attitude reference needs \"z\" (m)",
            ));
        }
        Ok(Setpoint::Attitude(AttitudeReference {
            attitude: v3("attitude")?,
            attitude_rate: v3("attitude_rate")?,
            attitude_acceleration: v3("attitude_acceleration")?,
            z: f("z")?,
            z_rate: f("z_rate")?,
            z_acceleration: f("z_acceleration")?,
        }))
    } else if d.contains("position")? {
        Ok(Setpoint::Position(PositionReference {
            position: v3("position")?,
            velocity: v3("velocity")?,
            acceleration: v3("acceleration")?,
            yaw: f("yaw")?,
            yaw_rate: f("yaw_rate")?,
            yaw_acceleration: f("yaw_acceleration")?,
        }))
    } else {
        Err(PyValueError::new_err(
            "reference: a dict reference needs \"position\" or \"attitude\"",
        ))
    }
}

fn output<'py>(py: Python<'py>, o: &Output<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("rotor_speeds", PyArray1::from_slice(py, &o.rotor_speed))?;
    d.set_item("u", PyArray1::from_slice(py, &o.u))?;
    d.set_item(
        "attitude_reference",
        PyArray1::from_slice(py, &o.attitude_reference),
    )?;
    d.set_item("sliding", PyArray1::from_slice(py, &o.loops.sliding()))?;
    let s = &o.status;
    let status = PyDict::new(py);
    for (name, on) in [
        ("thrust_saturated", s.thrust_saturated),
        ("rotor_saturated", s.rotor_saturated),
        ("roll_pitch_reduced", s.roll_pitch_reduced),
        ("yaw_reduced", s.yaw_reduced),
        ("tilt_limited", s.tilt_limited),
        ("non_finite_input", s.non_finite_input),
        ("input_clamped", s.input_clamped),
        ("attitude_singular", s.attitude_singular),
        ("invalid_time_step", s.invalid_time_step),
        ("motors_off", s.motors_off),
    ] {
        status.set_item(name, on)?;
    }
    d.set_item("status", status)?;
    d.set_item("status_bits", s.bits())?;
    Ok(d)
}

#[pymethods]
impl Smc {
    #[new]
    #[pyo3(signature = (config = None, vehicle = None))]
    fn new(
        py: Python<'_>,
        config: Option<&Bound<'_, PyAny>>,
        vehicle: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let preset;
        let config = match config.filter(|c| !c.is_none()) {
            Some(c) if c.is_instance_of::<PyString>() => {
                let d = PyDict::new(py);
                d.set_item("preset", c)?;
                preset = d.into_any();
                Some(&preset)
            }
            other => other,
        };
        let plan = convert::partial_plan("<Smc>", &[("vehicle", vehicle), ("controller", config)])?;
        let quad_sim::controller::ControllerConfig::Smc(config) = plan.setup.controller else {
            return Err(errors::simulation(
                "<Smc>: the configuration is not the sliding-mode controller's".to_string(),
            ));
        };
        let controller =
            Controller::new(config).map_err(|e| errors::simulation(format!("<Smc>: {e}")))?;
        Ok(Self { controller })
    }

    /// Back to the state after construction (motors off, filters cleared).
    fn reset(&mut self) {
        self.controller.reset();
    }

    /// Outer then inner update: `reference` is a dict (`{"position": [x, y,
    /// z], "yaw": 0.0, ...}` or `{"attitude": [roll, pitch, yaw], "z": 2.0,
    /// ...}`), `(x, y, z[, yaw])`, or `None`/`"off"` for motors off. Returns
    /// a dict with `rotor_speeds`, `u`, `attitude_reference`, `sliding`,
    /// `status` and `status_bits`.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        measurement: &Bound<'_, PyAny>,
        reference: Option<&Bound<'_, PyAny>>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let out =
            self.controller
                .update(&self::measurement(measurement)?, &setpoint(reference)?, dt);
        output(py, &out)
    }

    /// The position and altitude loops (the outer rate): sets the attitude
    /// and thrust demand for the following inner updates.
    fn update_outer(
        &mut self,
        measurement: &Bound<'_, PyAny>,
        reference: Option<&Bound<'_, PyAny>>,
        dt: f64,
    ) -> PyResult<()> {
        self.controller
            .update_outer(&self::measurement(measurement)?, &setpoint(reference)?, dt);
        Ok(())
    }

    /// The attitude loop and the allocation (the inner rate); returns what
    /// `update` returns.
    fn update_inner<'py>(
        &mut self,
        py: Python<'py>,
        measurement: &Bound<'_, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let out = self
            .controller
            .update_inner(&self::measurement(measurement)?, dt);
        output(py, &out)
    }

    /// The rotor speed commands of the last update, rad/s.
    #[getter]
    fn rotor_speeds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.controller.rotor_speed())
    }
}
