//! `quadsim.Controller` and one subclass per kind (`quadsim.Smc`,
//! `quadsim.Pid`, `quadsim.Se3`, generated from quad-controllers' one list):
//! any of quad-sim's flight controllers (`controller.kind`) behind
//! quad-control's `FlightController` trait, from Python, with the
//! conversions of measurements, references and status.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use quad_control::{AttitudeReference, Command, Measurement, PositionReference, Setpoint, Status};
use quad_sim::controller::{ControllerKind, DynController};

use crate::convert;
use crate::errors;

const MEASUREMENT: &str = "measurement (x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r)";

pub(crate) fn measurement(value: &Bound<'_, PyAny>) -> PyResult<Measurement<f64>> {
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

pub(crate) fn setpoint(value: Option<&Bound<'_, PyAny>>) -> PyResult<Setpoint<f64>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(Setpoint::MotorsOff);
    };
    if value.is_instance_of::<PyString>() {
        let s: String = value.extract()?;
        return if s == "off" {
            Ok(Setpoint::MotorsOff)
        } else {
            Err(crate::errors::argument(format!(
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
            crate::errors::argument("reference: expected a dict, (x, y, z[, yaw]), \"off\" or None")
        })?;
        return match v[..] {
            [x, y, z] => Ok(Setpoint::Position(PositionReference::hold([x, y, z], 0.0))),
            [x, y, z, yaw] => Ok(Setpoint::Position(PositionReference::hold([x, y, z], yaw))),
            _ => Err(crate::errors::argument(format!(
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
            return Err(crate::errors::argument(format!(
                "reference: unknown key {k:?}; a position reference has {POSITION_KEYS:?}, an attitude reference {ATTITUDE_KEYS:?}"
            )));
        }
    }
    let v3 = |k: &str| -> PyResult<[f64; 3]> {
        d.get_item(k)?.map_or(Ok([0.0; 3]), |v| {
            convert::floats::<3>(&v, &format!("reference[{k:?}]"))
        })
    };
    let f = |k: &str| -> PyResult<f64> {
        d.get_item(k)?.map_or(Ok(0.0), |v| {
            crate::args::float(&v, &format!("reference[{k:?}]"))
        })
    };
    if d.contains("attitude")? {
        if !d.contains("z")? {
            return Err(crate::errors::argument(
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
        Err(crate::errors::argument(
            "reference: a dict reference needs \"position\" or \"attitude\"",
        ))
    }
}

/// Sets `status` (a dict of the flags by name) and `status_bits` (the log's
/// `status` column) in `d`.
pub(crate) fn set_status(d: &Bound<'_, PyDict>, s: &Status) -> PyResult<()> {
    let status = PyDict::new(d.py());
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
    d.set_item("status_bits", s.bits())
}

/// A flight controller of any `controller.kind` (f64): `kind` is `"smc"`,
/// `"pid"` or `"se3"`; `config` a dict of a scenario's `[controller]` keys
/// but `kind` (for `"smc"` also a preset name, `"tuned"` or `"paper"`);
/// `vehicle` (the `[vehicle]` keys) the vehicle whose parameters the
/// controller's model takes unless `config["model"]` overrides them. The
/// same configuration, validation and code as a scenario's.
#[pyclass(module = "quadsim", subclass)]
pub struct Controller {
    controller: DynController,
    kind: ControllerKind,
    last: Command<f64>,
}

impl Controller {
    fn build(
        py: Python<'_>,
        kind: ControllerKind,
        config: Option<&Bound<'_, PyAny>>,
        vehicle: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let origin = format!("<{}>", class_name(kind));
        let table = PyDict::new(py);
        match config.filter(|c| !c.is_none()) {
            // A preset name (the kinds that have presets: the scenario's
            // `controller.preset`, refused by key for the others).
            Some(c) if c.is_instance_of::<PyString>() => table.set_item("preset", c)?,
            Some(c) => {
                let d = c.cast::<PyDict>().map_err(|_| {
                    crate::errors::argument(format!(
                        "{origin}: config: expected a dict of `[controller]` keys"
                    ))
                })?;
                if d.contains("kind")? {
                    return Err(crate::errors::argument(format!(
                        "{origin}: config: give the kind as `kind=`, not in the dict"
                    )));
                }
                table.update(d.as_mapping())?;
            }
            None => {}
        }
        table.set_item("kind", kind.name())?;
        let plan = convert::partial_plan(
            &origin,
            &[("vehicle", vehicle), ("controller", Some(table.as_any()))],
        )?;
        let controller = quad_sim::controller::build(&plan.setup.controller)
            .map_err(|e| errors::simulation(format!("{origin}: {e}")))?;
        let min = controller.model().rotor_speed_min;
        Ok(Self {
            controller,
            kind,
            last: Command {
                rotor_speed: [min; 4],
                ..Command::default()
            },
        })
    }

    fn output<'py>(&mut self, py: Python<'py>, c: Command<f64>) -> PyResult<Bound<'py, PyDict>> {
        self.last = c;
        let d = PyDict::new(py);
        d.set_item("rotor_speeds", PyArray1::from_slice(py, &c.rotor_speed))?;
        d.set_item("u", PyArray1::from_slice(py, &c.u))?;
        d.set_item(
            "attitude_reference",
            PyArray1::from_slice(py, &c.attitude_reference),
        )?;
        let telemetry = PyDict::new(py);
        for (ch, v) in self
            .controller
            .telemetry_channels()
            .iter()
            .zip(self.controller.telemetry())
        {
            telemetry.set_item(ch.name, *v)?;
        }
        d.set_item("telemetry", telemetry)?;
        if self.kind == ControllerKind::Smc {
            // NOTE: the name the sliding-mode controller's surfaces had in
            // its output before `Smc` became a `Controller` (its telemetry,
            // in order: s_roll, s_pitch, s_yaw, s_z, s_x, s_y); kept for the
            // scripts that read it.
            d.set_item(
                "sliding",
                PyArray1::from_slice(py, self.controller.telemetry()),
            )?;
        }
        set_status(&d, &c.status)?;
        Ok(d)
    }
}

pub(crate) fn kind_of(name: &str) -> PyResult<ControllerKind> {
    ControllerKind::ALL
        .into_iter()
        .find(|k| k.name() == name)
        .ok_or_else(|| {
            let all: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
            errors::scenario(format!("kind: expected one of {all:?}, got {name:?}"))
        })
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (kind = None, config = None, vehicle = None), text_signature = "(kind=\"smc\", config=None, vehicle=None)")]
    fn new(
        py: Python<'_>,
        kind: Option<&Bound<'_, PyAny>>,
        config: Option<&Bound<'_, PyAny>>,
        vehicle: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let kind = crate::args::optional_string(kind, "kind")?;
        Self::build(
            py,
            kind_of(kind.as_deref().unwrap_or("smc"))?,
            config,
            vehicle,
        )
    }

    /// The `controller.kind`: `"smc"`, `"pid"` or `"se3"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind.name()
    }

    /// `(name, unit, meaning)` of each value of `update(...)["telemetry"]`
    /// (the columns this controller's runs log after `wind_z`).
    #[getter]
    fn telemetry_channels(&self) -> Vec<(&'static str, &'static str, &'static str)> {
        self.controller
            .telemetry_channels()
            .iter()
            .map(|c| (c.name, c.unit, c.doc))
            .collect()
    }

    /// The columns of this controller's runs (`Result.columns`): the core
    /// channels, then its telemetry after `wind_z`.
    #[getter]
    fn channels(&self) -> Vec<&'static str> {
        quad_sim::channels::Layout::new(self.controller.telemetry_channels()).names()
    }

    /// Back to the state after construction (motors off, integrators and
    /// filters cleared).
    fn reset(&mut self) {
        self.controller.reset();
    }

    /// Outer then inner update with one `dt` (s): `reference` is a dict
    /// (`{"position": [x, y, z], "yaw": 0.0, ...}` or `{"attitude": [roll,
    /// pitch, yaw], "z": 2.0, ...}`), `(x, y, z[, yaw])`, or `None`/`"off"`
    /// for motors off. Returns a dict with `rotor_speeds` (rad/s), `u` (`[U1
    /// N, τφ, τθ, τψ N·m]` after the rotor limits), `attitude_reference`
    /// (rad), `telemetry` (name -> value), `status` and `status_bits`.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        measurement: &Bound<'_, PyAny>,
        reference: Option<&Bound<'_, PyAny>>,
        dt: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let dt = crate::args::float(dt, "dt")?;
        let c = self
            .controller
            .update(&self::measurement(measurement)?, &setpoint(reference)?, dt);
        self.output(py, c)
    }

    /// The outer loops (position, altitude) at the outer rate; `dt` s.
    fn update_outer(
        &mut self,
        measurement: &Bound<'_, PyAny>,
        reference: Option<&Bound<'_, PyAny>>,
        dt: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let dt = crate::args::float(dt, "dt")?;
        self.controller
            .update_outer(&self::measurement(measurement)?, &setpoint(reference)?, dt);
        Ok(())
    }

    /// The inner loops and the allocation at the inner rate; `dt` s. Returns
    /// what `update` returns.
    fn update_inner<'py>(
        &mut self,
        py: Python<'py>,
        measurement: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let dt = crate::args::float(dt, "dt")?;
        let c = self
            .controller
            .update_inner(&self::measurement(measurement)?, dt);
        self.output(py, c)
    }

    /// The rotor speed commands of the last update, rad/s.
    #[getter]
    fn rotor_speeds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.last.rotor_speed)
    }
}

// NOTE: one class per kind of quad-controllers' one list, named as its
// `Kind` variant (`Smc`, `Pid`, `Se3`), each a `Controller` of its kind:
// a controller added to the list is a Python class with nothing written
// here.
macro_rules! classes {
    ($( $(#[$doc:meta])* $variant:ident, $name:literal, $krate:ident, $spec:ident; )+) => {
        $(
            $(#[$doc])*
            #[doc = concat!(
                "\n\n`", stringify!($variant), "(config, vehicle)` is `Controller(\"", $name,
                "\", config, vehicle)`: `config` the `[controller]` keys of `kind = \"", $name,
                "\"` (or a preset name), `vehicle` the `[vehicle]` keys."
            )]
            #[pyclass(module = "quadsim", extends = Controller)]
            pub struct $variant;

            #[pymethods]
            impl $variant {
                #[new]
                #[pyo3(signature = (config = None, vehicle = None))]
                fn new(
                    py: Python<'_>,
                    config: Option<&Bound<'_, PyAny>>,
                    vehicle: Option<&Bound<'_, PyAny>>,
                ) -> PyResult<PyClassInitializer<Self>> {
                    let controller = Controller::build(py, ControllerKind::$variant, config, vehicle)?;
                    Ok(PyClassInitializer::from(controller).add_subclass(Self))
                }
            }
        )+

        /// The Python class of `kind`, as errors name it.
        fn class_name(kind: ControllerKind) -> &'static str {
            match kind {
                $(ControllerKind::$variant => stringify!($variant),)+
            }
        }

        /// Adds `Controller` and the class of every kind to `m`.
        pub(crate) fn add_classes(m: &Bound<'_, PyModule>) -> PyResult<()> {
            m.add_class::<Controller>()?;
            $(m.add_class::<$variant>()?;)+
            Ok(())
        }
    };
}

quad_controllers::for_each_controller!(classes);
