//! What a Python controller's inner update returns, read into a command:
//! rotor speeds, or thrust and moments through quad-control's allocation,
//! and the signals, attitude reference and status flags beside them.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use quad_control::allocation::{allocate, wrench};
use quad_control::{Command, Status};

use super::PyController;

impl PyController {
    /// Reads an inner update's return value into a command and the
    /// telemetry.
    pub(super) fn command(&mut self, value: &Bound<'_, PyAny>) -> Result<Command<f64>, String> {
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
