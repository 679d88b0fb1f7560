//! The exception hierarchy, and every conversion of a Rust error into it.
//!
//! ```text
//! QuadsimError(Exception)
//! ├── ScenarioError(QuadsimError, ValueError)   bad scenario, key or override
//! │   └── ArgumentError(ScenarioError, TypeError)  a bad argument, named
//! ├── SimulationError(QuadsimError, RuntimeError) a validated run refused at setup
//! │   └── ControllerError(SimulationError)         a Python controller failed in flight
//! ├── OutputError(QuadsimError, OSError)         an output file not written
//! └── BusyError(QuadsimError, RuntimeError)      an object in use by another thread
//! ```
//!
//! `create_exception!` makes types with a single base; the three subclasses
//! also derive from a builtin (so `except ValueError` catches a bad scenario),
//! so they are made once, with both bases, by calling `type(...)`.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

create_exception!(
    quadsim,
    QuadsimError,
    PyException,
    "Base class of every error raised by quadsim."
);

static SCENARIO_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static SIMULATION_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static OUTPUT_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static ARGUMENT_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static BUSY_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static CONTROLLER_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// A subclass of `QuadsimError` and `builtin`, in module `quadsim`.
fn subclass(
    py: Python<'_>,
    name: &str,
    builtin: Bound<'_, PyType>,
    doc: &str,
) -> PyResult<Py<PyType>> {
    subclass_of(py, name, [py.get_type::<QuadsimError>(), builtin], doc)
}

/// A subclass of `bases`, in module `quadsim`.
fn subclass_of(
    py: Python<'_>,
    name: &str,
    bases: [Bound<'_, PyType>; 2],
    doc: &str,
) -> PyResult<Py<PyType>> {
    let bases = PyTuple::new(py, bases)?;
    let dict = PyDict::new(py);
    dict.set_item("__module__", "quadsim")?;
    dict.set_item("__doc__", doc)?;
    let ty = py.get_type::<PyType>().call1((name, bases, dict))?;
    Ok(ty.cast_into::<PyType>()?.unbind())
}

fn scenario_error(py: Python<'_>) -> &Bound<'_, PyType> {
    SCENARIO_ERROR
        .get_or_init(py, || {
            subclass(
                py,
                "ScenarioError",
                py.get_type::<PyValueError>(),
                "A scenario could not be read, parsed or validated, or an override or key is bad. \
                 The message is the one the `quad` CLI prints: file, line and column or key, \
                 what is wrong and what is allowed.",
            )
            .expect("creating an exception type cannot fail")
        })
        .bind(py)
}

fn simulation_error(py: Python<'_>) -> &Bound<'_, PyType> {
    SIMULATION_ERROR
        .get_or_init(py, || {
            subclass(
                py,
                "SimulationError",
                py.get_type::<PyRuntimeError>(),
                "A validated scenario, plant or controller was refused when the run was built.",
            )
            .expect("creating an exception type cannot fail")
        })
        .bind(py)
}

fn output_error(py: Python<'_>) -> &Bound<'_, PyType> {
    OUTPUT_ERROR
        .get_or_init(py, || {
            subclass(
                py,
                "OutputError",
                py.get_type::<PyOSError>(),
                "An output file (CSV, MCAP, summary) could not be written.",
            )
            .expect("creating an exception type cannot fail")
        })
        .bind(py)
}

fn argument_error(py: Python<'_>) -> &Bound<'_, PyType> {
    ARGUMENT_ERROR
        .get_or_init(py, || {
            subclass_of(
                py,
                "ArgumentError",
                [scenario_error(py).clone(), py.get_type::<PyTypeError>()],
                "An argument of a quadsim function or method has the wrong type or value. \
                 The message names the argument, what it got and what is allowed. A \
                 ScenarioError (so a ValueError) and a TypeError.",
            )
            .expect("creating an exception type cannot fail")
        })
        .bind(py)
}

fn busy_error(py: Python<'_>) -> &Bound<'_, PyType> {
    BUSY_ERROR
        .get_or_init(py, || {
            subclass(
                py,
                "BusyError",
                py.get_type::<PyRuntimeError>(),
                "An object was used by a thread while another thread was using it (a vector \
                 env stepped from two threads at once): give each thread its own.",
            )
            .expect("creating an exception type cannot fail")
        })
        .bind(py)
}

fn controller_error(py: Python<'_>) -> &Bound<'_, PyType> {
    CONTROLLER_ERROR
        .get_or_init(py, || {
            let bases =
                PyTuple::new(py, [simulation_error(py).clone()]).expect("a tuple of one type");
            let dict = PyDict::new(py);
            dict.set_item("__module__", "quadsim").expect("a str key");
            dict.set_item(
                "__doc__",
                "A Python controller's update raised, returned what is not a command (a NaN or \
                 an infinity, the wrong shape or keys, the wrong abstraction) or took longer \
                 than the timeout: the run ended without a result. The message names the \
                 controller, the simulated time and what was wrong; the controller's own \
                 exception, with its traceback, is the `__cause__`.",
            )
            .expect("a str key");
            py.get_type::<PyType>()
                .call1(("ControllerError", bases, dict))
                .and_then(|t| Ok(t.cast_into::<PyType>()?.unbind()))
                .expect("creating an exception type cannot fail")
        })
        .bind(py)
}

/// A `ControllerError` with the message `message` and the controller's
/// own exception, if any, as its cause.
pub fn controller(py: Python<'_>, message: impl Into<String>, cause: Option<PyErr>) -> PyErr {
    let e = PyErr::from_type(controller_error(py).clone(), message.into());
    e.set_cause(py, cause);
    e
}

/// Adds the exception types to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("QuadsimError", py.get_type::<QuadsimError>())?;
    m.add("ScenarioError", scenario_error(py))?;
    m.add("SimulationError", simulation_error(py))?;
    m.add("OutputError", output_error(py))?;
    m.add("ArgumentError", argument_error(py))?;
    m.add("BusyError", busy_error(py))?;
    m.add("ControllerError", controller_error(py))?;
    Ok(())
}

/// A `ScenarioError` with the message `message`.
pub fn scenario(message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| PyErr::from_type(scenario_error(py).clone(), message))
}

/// A `SimulationError` with the message `message`.
pub fn simulation(message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| PyErr::from_type(simulation_error(py).clone(), message))
}

/// An `OutputError` with the message `message`.
pub fn output(message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| PyErr::from_type(output_error(py).clone(), message))
}

/// An `ArgumentError` with the message `message` (it names the argument).
pub fn argument(message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| PyErr::from_type(argument_error(py).clone(), message))
}

/// A `BusyError` with the message `message`.
pub fn busy(message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| PyErr::from_type(busy_error(py).clone(), message))
}

/// quad-sim's scenario error, with its `Display` (the CLI's message).
pub fn from_scenario(e: &quad_scenario::ScenarioError) -> PyErr {
    scenario(e.to_string())
}

/// A run that could not be set up, `origin: reason` as the CLI says it.
pub fn from_setup(origin: &str, e: &quad_sim::SetupError) -> PyErr {
    simulation(format!("{origin}: {e}"))
}

/// An output file that could not be written.
pub fn from_output(e: &quad_output::OutputError) -> PyErr {
    output(e.to_string())
}
