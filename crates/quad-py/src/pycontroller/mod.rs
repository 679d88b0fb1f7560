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

mod channels;
mod controller;
mod info;
mod reply;
mod request;
mod setpoint;

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use pyo3::prelude::*;

use crate::errors;

pub(crate) use channels::{intern, remap_columns};
pub(crate) use controller::PyController;
pub use info::run_info;
pub(crate) use request::Request;
pub use setpoint::PySetpoint;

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

/// What went wrong in a call, and the exception if it raised.
type Failure = (String, Option<Caught>);

fn called(e: PyErr) -> Failure {
    ("could not be called".to_owned(), Some(Caught::Error(e)))
}

/// Flies `plan` with `controller` through quad-sim's loop and evaluation
/// (`flight::fly_with`, the GIL released between the controller's calls),
/// raising its fault as `ControllerError` (or the `KeyboardInterrupt`).
/// `watcher`, when given, is shown every row too (the live view's
/// recorder, `run(..., live=True)`).
pub(crate) fn fly(
    py: Python<'_>,
    plan: &quad_scenario::Plan,
    origin: &str,
    controller: PyController,
    slot: &Slot,
    watcher: Option<&mut quad_live::LiveRecorder>,
) -> PyResult<quad_sim::Flight> {
    let evaluation = plan.evaluation();
    let flown = py.detach(|| {
        let never = std::sync::atomic::AtomicBool::new(false);
        let controller = Box::new(controller);
        match watcher {
            Some(w) => quad_sim::flight::fly_with_watched(
                &plan.setup,
                &evaluation,
                controller,
                w,
                |_| {},
                &never,
            ),
            None => {
                quad_sim::flight::fly_with(&plan.setup, &evaluation, controller, |_| {}, &never)
            }
        }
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
