//! Pass criteria: conditions on a run that set its verdict (and the CLI's
//! exit status), checked online as the rows arrive ([`PassCheck`]).
//!
//! A bound covers the rows where it applies, as the metrics do
//! ([`crate::metrics::scope`]): the vehicle airborne, and for the position,
//! altitude and attitude errors the axes referenced by the active
//! `[[mission]]` entry (see [`Criterion::key`] and docs/metrics.md). A
//! bound set on a mission that never references its axes is refused when
//! the scenario is loaded; a bound that applied to no row of a run (the
//! vehicle never flew such a segment) fails, saying so.

use std::fmt;

use quad_guidance::Phase;

use crate::channels::{self as ch, PHASE, T};
use crate::log::Log;
use crate::metrics::{EntryScope, RowScope, Scope};
use crate::record::Recorder;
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

/// One pass criterion: a `[pass]` key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Criterion {
    /// `pass.max_position_error`, m.
    MaxPositionError,
    /// `pass.max_altitude_error`, m.
    MaxAltitudeError,
    /// `pass.max_attitude_error`, rad.
    MaxAttitudeError,
    /// `pass.max_tilt`, rad.
    MaxTilt,
    /// `pass.landed`.
    Landed,
}

impl Criterion {
    /// The bounds, in the order they are checked and reported.
    pub const BOUNDS: [Criterion; 4] = [
        Criterion::MaxPositionError,
        Criterion::MaxAltitudeError,
        Criterion::MaxAttitudeError,
        Criterion::MaxTilt,
    ];

    /// The scenario key, e.g. `pass.max_position_error`.
    pub fn key(self) -> &'static str {
        match self {
            Criterion::MaxPositionError => "pass.max_position_error",
            Criterion::MaxAltitudeError => "pass.max_altitude_error",
            Criterion::MaxAttitudeError => "pass.max_attitude_error",
            Criterion::MaxTilt => "pass.max_tilt",
            Criterion::Landed => "pass.landed",
        }
    }

    /// Whether a bound criterion applies to a row of this scope: airborne,
    /// with x, y, z commanded (position), z commanded (altitude), an angle
    /// tracked (attitude).
    #[inline]
    fn applies(self, s: &RowScope) -> bool {
        match self {
            Criterion::MaxPositionError => s.commanded.bits() & 0b111 == 0b111,
            Criterion::MaxAltitudeError => s.commanded.contains(2),
            Criterion::MaxAttitudeError => s.tracked.bits() & 0b11_1000 != 0,
            Criterion::MaxTilt => s.airborne,
            Criterion::Landed => false,
        }
    }

    /// Whether the criterion can apply under a mission entry of this scope.
    pub fn can_apply(self, e: &EntryScope) -> bool {
        self.applies(&RowScope {
            airborne: true,
            tracked: e.tracked,
            commanded: e.commanded,
        })
    }

    /// What the rows it covers are, for messages.
    pub fn rows(self) -> &'static str {
        match self {
            Criterion::MaxPositionError => {
                "airborne in a position segment (take-off, hover, waypoints, trajectory, position step, landing)"
            }
            Criterion::MaxAltitudeError => "airborne in a segment with an altitude reference",
            Criterion::MaxAttitudeError => "airborne in a segment with a flying set-point",
            Criterion::MaxTilt => "airborne",
            Criterion::Landed => "the last row",
        }
    }

    /// The measured value of a bound criterion in one row (m or rad); for
    /// the attitude error, over the angles of `tracked`.
    fn measure(self, r: &[f64], s: &RowScope) -> f64 {
        match self {
            Criterion::MaxPositionError => crate::metrics::position_error(r),
            Criterion::MaxAltitudeError => (r[ch::Z_REF] - r[ch::Z]).abs(),
            Criterion::MaxAttitudeError => (0..3)
                .filter(|&i| s.tracked.contains(3 + i))
                .map(|i| wrap(r[ch::ROLL_REF + i] - r[ch::ROLL + i]).abs())
                .fold(0.0, f64::max),
            Criterion::MaxTilt => (r[ch::ROLL].cos() * r[ch::PITCH].cos())
                .clamp(-1.0, 1.0)
                .acos(),
            Criterion::Landed => f64::NAN,
        }
    }
}

impl fmt::Display for Criterion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}

/// One criterion that did not hold.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// The criterion.
    pub criterion: Criterion,
    /// Its bound (unit of the criterion; NaN for `landed`).
    pub bound: f64,
    /// The worst value seen (NaN for `landed`).
    pub worst: f64,
    /// Time of the worst value, s (the last row's for `landed`).
    pub time: f64,
    /// False when the bound applied to no row of the run (`worst` and
    /// `time` are NaN then).
    pub applied: bool,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.criterion == Criterion::Landed {
            write!(f, "{}: the mission did not end landed", self.criterion)
        } else if !self.applied {
            write!(
                f,
                "{}: never applied: no row with the vehicle {}",
                self.criterion,
                self.criterion.rows()
            )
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
        self.count() == 0
    }

    /// Number of criteria set.
    pub fn count(&self) -> usize {
        Criterion::BOUNDS
            .iter()
            .filter(|c| self.bound(**c).is_some())
            .count()
            + usize::from(self.landed)
    }

    /// The bound of a bound criterion, if set.
    pub fn bound(&self, criterion: Criterion) -> Option<f64> {
        match criterion {
            Criterion::MaxPositionError => self.max_position_error,
            Criterion::MaxAltitudeError => self.max_altitude_error,
            Criterion::MaxAttitudeError => self.max_attitude_error,
            Criterion::MaxTilt => self.max_tilt,
            Criterion::Landed => None,
        }
    }

    /// Checks the criteria on a finished run's log (replaying its rows
    /// through a [`PassCheck`] of `scope`).
    pub fn evaluate(&self, log: &Log, scope: &Scope, termination: &Termination) -> Vec<Failure> {
        let mut check = PassCheck::new(self.clone(), scope.clone());
        for row in log.rows() {
            check.push(row);
        }
        check.finish(termination)
    }
}

/// The pass criteria, checked one row at a time. A diverged run fails on its
/// own (the verdict says so); the bounds are still checked up to the
/// divergence.
#[derive(Clone, Debug)]
pub struct PassCheck {
    criteria: PassCriteria,
    scope: Scope,
    /// Per bound criterion: the worst value and its time.
    worst: [(f64, f64); 4],
    /// Per bound criterion: whether it applied to a row.
    applied: [bool; 4],
    /// The last row's time and phase.
    last: Option<(f64, f64)>,
}

impl PassCheck {
    /// A check of `criteria` over the rows of `scope`, before any row.
    pub fn new(criteria: PassCriteria, scope: Scope) -> Self {
        let start = (0.0, criteria.after);
        Self {
            criteria,
            scope,
            worst: [start; 4],
            applied: [false; 4],
            last: None,
        }
    }

    /// Adds one row (row indices of [`crate::channels`]).
    #[inline]
    pub fn push(&mut self, r: &[f64]) {
        let t = r[T];
        self.last = Some((t, r[PHASE]));
        if t < self.criteria.after || self.criteria.is_empty() {
            return;
        }
        let scope = self.scope.row(ch::core(r));
        for (k, criterion) in Criterion::BOUNDS.into_iter().enumerate() {
            if self.criteria.bound(criterion).is_some() && criterion.applies(&scope) {
                self.applied[k] = true;
                let value = criterion.measure(r, &scope);
                let worst = &mut self.worst[k];
                if value > worst.0 || value.is_nan() {
                    *worst = (value, t);
                }
            }
        }
    }

    /// The criteria that did not hold, in the order of [`Criterion`].
    pub fn finish(&self, termination: &Termination) -> Vec<Failure> {
        let mut failures = Vec::new();
        for (k, criterion) in Criterion::BOUNDS.into_iter().enumerate() {
            let Some(bound) = self.criteria.bound(criterion) else {
                continue;
            };
            let (worst, time) = self.worst[k];
            if !self.applied[k] {
                failures.push(Failure {
                    criterion,
                    bound,
                    worst: f64::NAN,
                    time: f64::NAN,
                    applied: false,
                });
            } else if worst > bound || worst.is_nan() {
                failures.push(Failure {
                    criterion,
                    bound,
                    worst,
                    time,
                    applied: true,
                });
            }
        }
        if self.criteria.landed && !matches!(termination, Termination::Landed) {
            let landed_at_end = self
                .last
                .is_some_and(|(_, phase)| phase == Phase::Landed as u8 as f64);
            if !landed_at_end {
                failures.push(Failure {
                    criterion: Criterion::Landed,
                    bound: f64::NAN,
                    worst: f64::NAN,
                    time: self.last.map_or(0.0, |(t, _)| t),
                    applied: true,
                });
            }
        }
        failures
    }
}

impl Recorder for PassCheck {
    #[inline]
    fn record(&mut self, row: &[f64]) {
        self.push(row);
    }
}

#[cfg(test)]
mod tests {
    //! Each criterion reports its worst value and when; `landed` looks at
    //! how the run ended.

    use super::*;
    use crate::channels::{CORE_COUNT, Layout, X, X_REF, Z, Z_REF};

    /// 1 s at 1 kHz: x drifts from its reference as 0.1 t m, z as 0.05 t².
    fn log() -> Log {
        let mut log = Log::with_capacity(Layout::new(&[]), 1001);
        for k in 0..=1000 {
            let t = k as f64 * 1e-3;
            let mut row = [0.0; CORE_COUNT];
            row[T] = t;
            row[X_REF] = 1.0;
            row[X] = 1.0 - 0.1 * t;
            row[Z_REF] = 2.0;
            row[Z] = 2.0 - 0.05 * t * t;
            row[PHASE] = Phase::Hovering as u8 as f64;
            log.push(&row);
        }
        log
    }

    #[test]
    fn bounds_report_the_worst_value_and_its_time() {
        let criteria = PassCriteria {
            after: 0.5,
            max_position_error: Some(0.08),
            max_altitude_error: Some(0.1),
            ..PassCriteria::default()
        };
        let failures = criteria.evaluate(&log(), &Scope::every_axis(), &Termination::Completed);
        assert_eq!(failures.len(), 1, "{failures:?}");
        let f = &failures[0];
        assert_eq!(f.criterion, Criterion::MaxPositionError);
        // At t = 1: |(0.1, 0, 0.05)| = 0.1118.
        assert!((f.worst - (0.1f64 * 0.1 + 0.05 * 0.05).sqrt()).abs() < 1e-12);
        assert_eq!(f.time, 1.0);
        assert!(
            f.to_string()
                .starts_with("pass.max_position_error: 0.1118 at t = 1.000 s exceeds 0.08")
        );
    }

    #[test]
    fn landed_needs_the_run_to_end_landed() {
        let criteria = PassCriteria {
            landed: true,
            ..PassCriteria::default()
        };
        let failures = criteria.evaluate(&log(), &Scope::every_axis(), &Termination::Completed);
        assert_eq!(failures.len(), 1);
        assert_eq!(failures[0].criterion, Criterion::Landed);
        assert_eq!(failures[0].time, 1.0);
        assert!(
            criteria
                .evaluate(&log(), &Scope::every_axis(), &Termination::Landed)
                .is_empty()
        );
        assert_eq!(criteria.count(), 1);
        assert!(PassCriteria::default().is_empty());
    }
}
