//! Pass criteria: conditions on a finished run that set its exit status.

use crate::channels as ch;
use crate::log::Log;
use crate::termination::Termination;

/// What must hold from time `after` on for a run to pass.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PassCriteria {
    /// Time from which the bounds apply, s.
    pub after: f64,
    /// Largest distance between position and position reference, m.
    pub max_position_error: Option<f64>,
    /// Largest |z_ref - z|, m.
    pub max_altitude_error: Option<f64>,
    /// Largest roll, pitch or yaw error (wrapped), rad.
    pub max_attitude_error: Option<f64>,
    /// Largest tilt, rad.
    pub max_tilt: Option<f64>,
    /// The run must end with the mission landed.
    pub landed: bool,
}

/// One criterion that did not hold.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// The criterion's key, e.g. `pass.max_position_error`.
    pub criterion: &'static str,
    /// Its bound (unit of the criterion; NaN for `landed`).
    pub bound: f64,
    /// The worst value seen.
    pub worst: f64,
    /// Time of the worst value, s.
    pub time: f64,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.criterion == "pass.landed" {
            write!(f, "{}: the mission did not end landed", self.criterion)
        } else {
            write!(
                f,
                "{}: {:.4} at t = {:.3} s exceeds {}",
                self.criterion, self.worst, self.time, self.bound
            )
        }
    }
}

fn wrap(a: f64) -> f64 {
    let a = a.rem_euclid(std::f64::consts::TAU);
    if a > std::f64::consts::PI {
        a - std::f64::consts::TAU
    } else {
        a
    }
}

impl PassCriteria {
    /// True when no criterion is set.
    pub fn is_empty(&self) -> bool {
        self.max_position_error.is_none()
            && self.max_altitude_error.is_none()
            && self.max_attitude_error.is_none()
            && self.max_tilt.is_none()
            && !self.landed
    }

    /// Checks the criteria on a finished run. A diverged run fails on its own
    /// (the caller reports the divergence); the bounds are still checked.
    pub fn evaluate(&self, log: &Log, termination: &Termination) -> Vec<Failure> {
        type Measure = fn(&[f64; ch::COUNT]) -> f64;
        let checks: [(&'static str, Option<f64>, Measure); 4] = [
            (
                "pass.max_position_error",
                self.max_position_error,
                crate::metrics::position_error,
            ),
            ("pass.max_altitude_error", self.max_altitude_error, |r| {
                (r[ch::Z_REF] - r[ch::Z]).abs()
            }),
            ("pass.max_attitude_error", self.max_attitude_error, |r| {
                (0..3)
                    .map(|i| wrap(r[ch::ROLL_REF + i] - r[ch::ROLL + i]).abs())
                    .fold(0.0, f64::max)
            }),
            ("pass.max_tilt", self.max_tilt, |r| {
                (r[ch::ROLL].cos() * r[ch::PITCH].cos())
                    .clamp(-1.0, 1.0)
                    .acos()
            }),
        ];
        let mut failures = Vec::new();
        for (criterion, bound, measure) in checks {
            let Some(bound) = bound else { continue };
            let worst = log
                .rows()
                .iter()
                .filter(|r| r[ch::T] >= self.after)
                .map(|r| (measure(r), r[ch::T]))
                .fold((0.0, self.after), |a, b| {
                    if b.0 > a.0 || b.0.is_nan() { b } else { a }
                });
            if worst.0 > bound || worst.0.is_nan() {
                failures.push(Failure {
                    criterion,
                    bound,
                    worst: worst.0,
                    time: worst.1,
                });
            }
        }
        if self.landed && !matches!(termination, Termination::Landed) {
            let landed_at_end = log
                .rows()
                .last()
                .is_some_and(|r| r[ch::PHASE] == quad_guidance::Phase::Landed as u8 as f64);
            if !landed_at_end {
                failures.push(Failure {
                    criterion: "pass.landed",
                    bound: f64::NAN,
                    worst: f64::NAN,
                    time: log.rows().last().map_or(0.0, |r| r[ch::T]),
                });
            }
        }
        failures
    }
}
