//! The set-point object a Python controller receives (`quadsim.Setpoint`).

use numpy::PyArray1;
use pyo3::prelude::*;
use quad_control::{AttitudeReference, PositionReference, Setpoint};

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
    pub(super) setpoint: Setpoint<f64>,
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
