//! A Python controller to fly, as `run`'s and a sweep's arguments or a
//! scenario's `controller.kind = "python"` name it.

use std::time::Duration;

use pyo3::prelude::*;

use super::{Options, PyController, Slot};
use crate::errors;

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
        let name = crate::run::controller_name(object);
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
                name: format!("`{}`", crate::run::controller_name(object)),
                timeout: self.timeout,
            },
        )
    }
}
