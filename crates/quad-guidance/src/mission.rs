//! A mission: a fixed-capacity sequence of validated segments.

use core::fmt;

use super::landing::Land;
use super::takeoff::TakeOff;
use super::trajectory::{Trajectory, YawPolicy};
use super::waypoints::{MotionLimits, Waypoint};
use quad_control::Real;

/// Default capacity of a [`Mission`], segments.
pub const DEFAULT_CAPACITY: usize = 16;

/// One step of a mission.
///
/// Every segment starts from the reference the previous one left (position
/// and yaw), except [`Segment::TakeOff`], which starts from the measured
/// state, and segments after [`Segment::Idle`] or [`Segment::Land`] (motors
/// off), which start from the measured position and yaw. The moving segments
/// (`GoTo`, `Trajectory` with a non-zero ramp) start and end at rest, so
/// position *and* velocity are continuous across their boundaries; the steps
/// jump on purpose.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Segment<T> {
    /// Motors off (`Setpoint::MotorsOff`) for `duration` s (> 0). Meant for
    /// the ground: it cuts the motors wherever the vehicle is.
    Idle {
        /// Time with the motors off, s (> 0).
        duration: T,
    },
    /// Autonomous take-off from the measured state; ends when the vehicle has
    /// settled at the take-off altitude (see [`TakeOff`]).
    TakeOff(TakeOff<T>),
    /// Hold the current reference position and yaw for `duration` s.
    Hover {
        /// Hold time, s (> 0).
        duration: T,
    },
    /// Fly a minimum-jerk straight line to `waypoint` within `limits`, then
    /// hold there for `dwell` s. A waypoint sequence is one `GoTo` per
    /// waypoint ([`Mission::push_waypoints`]).
    GoTo {
        /// Where to go, m, and the yaw to turn to, rad.
        waypoint: Waypoint<T>,
        /// Speed, acceleration and yaw-rate limits of the move.
        limits: MotionLimits<T>,
        /// Hold time at the waypoint, s (≥ 0).
        dwell: T,
    },
    /// A minimum-jerk approach (within `approach`) from the current
    /// reference to the trajectory's start, then `duration` s along the
    /// trajectory, time-scaled to start and end at rest over `ramp_time` s
    /// (see [`TimeScaling`](super::TimeScaling)).
    Trajectory {
        /// The closed-form path.
        trajectory: Trajectory<T>,
        /// Yaw along it.
        yaw: YawPolicy<T>,
        /// Time on the trajectory, ramps included, s (> 0).
        duration: T,
        /// Speed-up and slow-down time at each end, s (≥ 0, at most
        /// `duration / 2`; 0 starts and stops abruptly, with a velocity jump).
        ramp_time: T,
        /// Limits of the approach move to the trajectory's start.
        approach: MotionLimits<T>,
    },
    /// Inner-loop step (the paper's Figs. 3-4): `Setpoint::Attitude` with
    /// these set-points and zero derivatives for `duration` s.
    AttitudeStep {
        /// Euler angles `[φ_d, θ_d, ψ_d]`, rad (finite; keep |φ|, |θ| small,
        /// e.g. ≤ 0.3 rad, as the position loop is bypassed).
        attitude: [T; 3],
        /// Altitude z_d, m (finite).
        z: T,
        /// Hold time, s (> 0).
        duration: T,
    },
    /// Outer-loop step (the paper's Figs. 5-6): `Setpoint::Position` at
    /// `position` with zero derivatives for `duration` s.
    PositionStep {
        /// Position `[x_d, y_d, z_d]`, m (finite).
        position: [T; 3],
        /// Yaw ψ_d, rad (finite).
        yaw: T,
        /// Hold time, s (> 0).
        duration: T,
    },
    /// Autonomous landing below the current reference; ends at touchdown with
    /// the motors cut (see [`Land`]).
    Land(Land<T>),
}

impl<T: Real> Segment<T> {
    /// Checks every parameter; the error names the first invalid field.
    pub fn validate(&self) -> Result<(), MissionError> {
        match self {
            Segment::Idle { duration } => check_positive("Idle.duration", *duration),
            Segment::TakeOff(t) => t.validate(),
            Segment::Hover { duration } => check_positive("Hover.duration", *duration),
            Segment::GoTo {
                waypoint,
                limits,
                dwell,
            } => {
                waypoint.validate()?;
                limits.validate([
                    "GoTo.limits.speed",
                    "GoTo.limits.acceleration",
                    "GoTo.limits.yaw_rate",
                ])?;
                check_non_negative("GoTo.dwell", *dwell)
            }
            Segment::Trajectory {
                trajectory,
                yaw,
                duration,
                ramp_time,
                approach,
            } => {
                trajectory.validate()?;
                if let YawPolicy::Fixed(psi) = yaw {
                    check_finite("Trajectory.yaw", *psi)?;
                }
                check_positive("Trajectory.duration", *duration)?;
                check_non_negative("Trajectory.ramp_time", *ramp_time)?;
                if *ramp_time > *duration / T::lit(2.0) {
                    return Err(MissionError::InvalidParameter {
                        field: "Trajectory.ramp_time",
                        value: ramp_time.to_f64_lossy(),
                        requirement: "must be at most half of `Trajectory.duration`",
                    });
                }
                approach.validate([
                    "Trajectory.approach.speed",
                    "Trajectory.approach.acceleration",
                    "Trajectory.approach.yaw_rate",
                ])
            }
            Segment::AttitudeStep {
                attitude,
                z,
                duration,
            } => {
                check_finite("AttitudeStep.attitude[0]", attitude[0])?;
                check_finite("AttitudeStep.attitude[1]", attitude[1])?;
                check_finite("AttitudeStep.attitude[2]", attitude[2])?;
                check_finite("AttitudeStep.z", *z)?;
                check_positive("AttitudeStep.duration", *duration)
            }
            Segment::PositionStep {
                position,
                yaw,
                duration,
            } => {
                check_finite("PositionStep.position[0]", position[0])?;
                check_finite("PositionStep.position[1]", position[1])?;
                check_finite("PositionStep.position[2]", position[2])?;
                check_finite("PositionStep.yaw", *yaw)?;
                check_positive("PositionStep.duration", *duration)
            }
            Segment::Land(l) => l.validate(),
        }
    }
}

/// Why a segment could not be added to a [`Mission`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum MissionError {
    /// The mission already holds `capacity` segments.
    Full {
        /// Capacity of the mission, segments.
        capacity: usize,
    },
    /// A parameter is out of its domain.
    InvalidParameter {
        /// Segment and field, e.g. `"TakeOff.climb_rate"`.
        field: &'static str,
        /// The offending value (as `f64`).
        value: f64,
        /// What it must be, e.g. `"must be positive"`.
        requirement: &'static str,
    },
}

impl MissionError {
    /// The invalid field, if the error is about a parameter.
    pub fn field(&self) -> Option<&'static str> {
        match self {
            MissionError::InvalidParameter { field, .. } => Some(field),
            MissionError::Full { .. } => None,
        }
    }
}

impl fmt::Display for MissionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MissionError::Full { capacity } => write!(
                f,
                "mission is full ({capacity} segments); use a larger capacity `Mission<T, N>`"
            ),
            MissionError::InvalidParameter {
                field,
                value,
                requirement,
            } => write!(f, "parameter `{field}` {requirement}, got {value}"),
        }
    }
}

impl core::error::Error for MissionError {}

pub(crate) fn check_finite<T: Real>(field: &'static str, v: T) -> Result<(), MissionError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(MissionError::InvalidParameter {
            field,
            value: v.to_f64_lossy(),
            requirement: "must be finite",
        })
    }
}

pub(crate) fn check_positive<T: Real>(field: &'static str, v: T) -> Result<(), MissionError> {
    check_finite(field, v)?;
    if v > T::zero() {
        Ok(())
    } else {
        Err(MissionError::InvalidParameter {
            field,
            value: v.to_f64_lossy(),
            requirement: "must be positive",
        })
    }
}

pub(crate) fn check_non_negative<T: Real>(field: &'static str, v: T) -> Result<(), MissionError> {
    check_finite(field, v)?;
    if v >= T::zero() {
        Ok(())
    } else {
        Err(MissionError::InvalidParameter {
            field,
            value: v.to_f64_lossy(),
            requirement: "must be non-negative",
        })
    }
}

/// A sequence of at most `N` validated segments, stored inline (no heap).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mission<T, const N: usize = DEFAULT_CAPACITY> {
    segments: [Option<Segment<T>>; N],
    len: usize,
}

impl<T: Real, const N: usize> Default for Mission<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> Mission<T, N> {
    /// An empty mission.
    pub fn new() -> Self {
        Self {
            segments: [None; N],
            len: 0,
        }
    }

    /// Appends a segment after validating it.
    pub fn push(&mut self, segment: Segment<T>) -> Result<(), MissionError> {
        segment.validate()?;
        let slot = self
            .segments
            .get_mut(self.len)
            .ok_or(MissionError::Full { capacity: N })?;
        *slot = Some(segment);
        self.len += 1;
        Ok(())
    }

    /// Appends one [`Segment::GoTo`] per waypoint, all with the same limits
    /// and dwell (s). Either all are added or, on an error, none.
    pub fn push_waypoints(
        &mut self,
        waypoints: &[Waypoint<T>],
        limits: MotionLimits<T>,
        dwell: T,
    ) -> Result<(), MissionError> {
        let goto = |waypoint: &Waypoint<T>| Segment::GoTo {
            waypoint: *waypoint,
            limits,
            dwell,
        };
        for w in waypoints {
            goto(w).validate()?;
        }
        if waypoints.len() > N - self.len {
            return Err(MissionError::Full { capacity: N });
        }
        for w in waypoints {
            self.push(goto(w))?;
        }
        Ok(())
    }

    /// Number of segments.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there are no segments.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Largest number of segments, `N`.
    pub fn capacity(&self) -> usize {
        N
    }

    /// The segment at `index`, if any.
    pub fn get(&self, index: usize) -> Option<&Segment<T>> {
        self.segments.get(index).and_then(Option::as_ref)
    }

    /// The segments in order.
    pub fn iter(&self) -> impl Iterator<Item = &Segment<T>> {
        self.segments
            .iter()
            .take(self.len)
            .filter_map(Option::as_ref)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushing_into_a_full_mission_returns_full() {
        let mut m = Mission::<f64, 2>::new();
        m.push(Segment::Hover { duration: 1.0 }).unwrap();
        m.push(Segment::Hover { duration: 1.0 }).unwrap();
        let e = m.push(Segment::Hover { duration: 1.0 }).unwrap_err();
        assert_eq!(e, MissionError::Full { capacity: 2 });
        assert!(e.to_string().contains("full"));
        assert_eq!(m.len(), 2);
    }

    #[test]
    fn invalid_segment_is_rejected_naming_the_field() {
        let mut m = Mission::<f64>::new();
        let cases = [
            (Segment::Hover { duration: 0.0 }, "Hover.duration"),
            (Segment::Idle { duration: f64::NAN }, "Idle.duration"),
            (
                Segment::TakeOff(TakeOff {
                    climb_rate: -1.0,
                    ..TakeOff::to(1.0)
                }),
                "TakeOff.climb_rate",
            ),
            (
                Segment::TakeOff(TakeOff::to(f64::INFINITY)),
                "TakeOff.altitude",
            ),
            (
                Segment::GoTo {
                    waypoint: Waypoint::at([0.0, f64::NAN, 1.0]),
                    limits: MotionLimits::default(),
                    dwell: 0.0,
                },
                "Waypoint.position[1]",
            ),
            (
                Segment::GoTo {
                    waypoint: Waypoint::at([0.0; 3]),
                    limits: MotionLimits {
                        speed: 0.0,
                        ..MotionLimits::default()
                    },
                    dwell: 0.0,
                },
                "GoTo.limits.speed",
            ),
            (
                Segment::Land(Land {
                    final_descent_rate: 1.0,
                    ..Land::default()
                }),
                "Land.final_descent_rate",
            ),
            (
                Segment::PositionStep {
                    position: [0.0; 3],
                    yaw: 0.0,
                    duration: -1.0,
                },
                "PositionStep.duration",
            ),
        ];
        for (segment, field) in cases {
            let e = m.push(segment).unwrap_err();
            assert_eq!(e.field(), Some(field), "{e}");
            assert!(e.to_string().contains(&format!("`{field}`")), "{e}");
        }
        assert!(m.is_empty());
        let e = Segment::Hover { duration: -2.0 }.validate().unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter `Hover.duration` must be positive, got -2"
        );
    }

    #[test]
    fn push_waypoints_is_all_or_nothing() {
        let mut m = Mission::<f32, 3>::new();
        let w = [Waypoint::at([0.0, 0.0, 1.0]); 4];
        assert_eq!(
            m.push_waypoints(&w, MotionLimits::default(), 0.0),
            Err(MissionError::Full { capacity: 3 })
        );
        assert!(m.is_empty());
        m.push_waypoints(&w[..3], MotionLimits::default(), 0.5)
            .unwrap();
        assert_eq!(m.len(), 3);
        assert_eq!(m.iter().count(), 3);
    }
}
