//! The guidance state machine: runs a [`Mission`] segment by segment and
//! produces the controller's reference each update.

use super::landing::{LandRun, LandStatus};
use super::mission::{DEFAULT_CAPACITY, Mission, MissionError, Segment, check_finite};
use super::profile::{TimeScaling, wrap_angle};
use super::takeoff::TakeOffRun;
use super::trajectory::{Trajectory, YawPolicy};
use super::waypoints::MinJerkMove;
use quad_control::{AttitudeReference, PositionReference};
use quad_control::{Measurement, Real, Setpoint};

/// Default height below which the vehicle counts as on the ground, m
/// (0.05 m: the centre of gravity rests at `z = 0` in quad-model, plus
/// margin for sensor noise).
pub const DEFAULT_GROUND_HEIGHT: f64 = 0.05;

/// What the guidance is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Motors off before take-off ([`Segment::Idle`]).
    Idle,
    /// Climbing ([`Segment::TakeOff`]).
    TakingOff,
    /// Holding a point ([`Segment::Hover`], the dwell of [`Segment::GoTo`]).
    Hovering,
    /// Moving along a waypoint move or a trajectory.
    Tracking,
    /// Holding a step set-point ([`Segment::AttitudeStep`],
    /// [`Segment::PositionStep`]).
    Step,
    /// Descending ([`Segment::Land`]).
    Landing,
    /// Touched down, motors off, and the mission is over.
    Landed,
    /// The mission is over and the last reference is held.
    Done,
}

/// One update's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidanceOutput<T> {
    /// The reference for the controller.
    pub setpoint: Setpoint<T>,
    /// Index of the active segment; `None` once the mission is complete.
    pub segment: Option<usize>,
    /// What the guidance is doing.
    pub phase: Phase,
    /// The measured altitude is at most the ground height (see
    /// [`Guidance::with_ground_height`]).
    pub on_ground: bool,
    /// Touchdown was detected by the last landing and the motors are off
    /// (cleared when the next flying segment starts).
    pub touchdown: bool,
    /// Every segment has finished.
    pub complete: bool,
    /// This update's time or measurement was not finite, so the previous
    /// output is repeated and nothing advanced.
    pub held: bool,
}

/// Where the previous segment left the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Carry<T> {
    position: [T; 3],
    yaw: T,
}

impl<T: Real> Carry<T> {
    fn reference(&self) -> PositionReference<T> {
        PositionReference {
            position: self.position,
            yaw: self.yaw,
            ..Default::default()
        }
    }
}

/// Runtime state of the active segment.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Active<T> {
    Pending,
    Timed {
        t0: T,
    },
    Hover {
        t0: T,
        hold: Carry<T>,
    },
    GoTo {
        t0: T,
        path: MinJerkMove<T>,
    },
    Trajectory {
        t0: T,
        approach: MinJerkMove<T>,
        scaling: TimeScaling<T>,
        kept_yaw: T,
    },
    TakeOff(TakeOffRun<T>),
    Land(LandRun<T>),
}

enum Outcome<T> {
    Running(Setpoint<T>, Phase),
    Finished {
        /// When the segment ended, s; `None` for "this update".
        end_time: Option<T>,
        /// Where the next segment starts; `None` for "the measured state".
        carry: Option<Carry<T>>,
        /// What to hold if the mission ends here.
        hold: Setpoint<T>,
    },
}

/// The guidance state machine. Build a [`Mission`], then call
/// [`update`](Guidance::update) once per control period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guidance<T, const N: usize = DEFAULT_CAPACITY> {
    mission: Mission<T, N>,
    index: usize,
    active: Active<T>,
    next_start: Option<T>,
    carry: Option<Carry<T>>,
    hold: Setpoint<T>,
    t_prev: Option<T>,
    landed: bool,
    ground_height: T,
    last: GuidanceOutput<T>,
}

impl<T: Real, const N: usize> Guidance<T, N> {
    /// Guidance that flies `mission` from its first segment. Before the first
    /// update (and for an empty mission) the output is `MotorsOff`.
    pub fn new(mission: Mission<T, N>) -> Self {
        let empty = mission.is_empty();
        Self {
            mission,
            index: 0,
            active: Active::Pending,
            next_start: None,
            carry: None,
            hold: Setpoint::MotorsOff,
            t_prev: None,
            landed: false,
            ground_height: T::lit(DEFAULT_GROUND_HEIGHT),
            last: GuidanceOutput {
                setpoint: Setpoint::MotorsOff,
                segment: if empty { None } else { Some(0) },
                phase: if empty { Phase::Done } else { Phase::Idle },
                on_ground: true,
                touchdown: false,
                complete: empty,
                held: false,
            },
        }
    }

    /// Sets the height (m, finite) at or below which
    /// [`GuidanceOutput::on_ground`] is reported; default
    /// [`DEFAULT_GROUND_HEIGHT`].
    pub fn with_ground_height(mut self, height: T) -> Result<Self, MissionError> {
        check_finite("ground_height", height)?;
        self.ground_height = height;
        Ok(self)
    }

    /// The mission being flown.
    pub fn mission(&self) -> &Mission<T, N> {
        &self.mission
    }

    /// The output of the last update.
    pub fn last_output(&self) -> GuidanceOutput<T> {
        self.last
    }

    /// Advances to time `t` (s, monotonic; a step back counts as no time
    /// passing) with measurement `meas` and returns the reference.
    ///
    /// Never panics; for finite inputs the output is finite. A non-finite
    /// `t` or measurement repeats the previous output with `held` set.
    pub fn update(&mut self, t: T, meas: &Measurement<T>) -> GuidanceOutput<T> {
        if !t.is_finite() || !meas.is_finite() {
            return GuidanceOutput {
                held: true,
                ..self.last
            };
        }
        let mut dt = match self.t_prev {
            Some(prev) if t > prev => t - prev,
            _ => T::zero(),
        };
        // A step back in time keeps the latest time seen.
        let now = match self.t_prev {
            Some(prev) if prev > t => prev,
            _ => t,
        };
        self.t_prev = Some(now);
        let on_ground = meas.position[2] <= self.ground_height;
        // Each pass either returns or finishes one segment.
        for _ in 0..=N {
            let Some(segment) = self.mission.get(self.index).copied() else {
                break;
            };
            if matches!(self.active, Active::Pending) {
                let t0 = self.next_start.take().unwrap_or(now).fmin(now);
                dt = now - t0;
                self.start(&segment, t0, meas);
            }
            match self.step(&segment, now, dt, meas) {
                Outcome::Running(setpoint, phase) => {
                    return self.emit(setpoint, Some(self.index), phase, on_ground);
                }
                Outcome::Finished {
                    end_time,
                    carry,
                    hold,
                } => {
                    self.carry = carry;
                    self.hold = hold;
                    self.index += 1;
                    self.active = Active::Pending;
                    self.next_start = end_time;
                }
            }
        }
        let phase = if self.landed {
            Phase::Landed
        } else {
            Phase::Done
        };
        self.emit(self.hold, None, phase, on_ground)
    }

    fn emit(
        &mut self,
        setpoint: Setpoint<T>,
        segment: Option<usize>,
        phase: Phase,
        on_ground: bool,
    ) -> GuidanceOutput<T> {
        self.last = GuidanceOutput {
            setpoint,
            segment,
            phase,
            on_ground,
            touchdown: self.landed,
            complete: segment.is_none(),
            held: false,
        };
        self.last
    }

    fn start(&mut self, segment: &Segment<T>, t0: T, meas: &Measurement<T>) {
        let from = self.carry.unwrap_or(Carry {
            position: meas.position,
            yaw: wrap_angle(meas.attitude[2]),
        });
        if !matches!(segment, Segment::Idle { .. }) {
            self.landed = false;
        }
        self.active = match *segment {
            Segment::Idle { .. } | Segment::AttitudeStep { .. } | Segment::PositionStep { .. } => {
                Active::Timed { t0 }
            }
            Segment::Hover { .. } => Active::Hover { t0, hold: from },
            Segment::TakeOff(config) => Active::TakeOff(TakeOffRun::start(config, meas)),
            Segment::GoTo {
                waypoint, limits, ..
            } => Active::GoTo {
                t0,
                path: MinJerkMove::new(
                    from.position,
                    from.yaw,
                    waypoint.position,
                    waypoint.yaw.unwrap_or(from.yaw),
                    &limits,
                ),
            },
            Segment::Trajectory {
                trajectory,
                yaw,
                duration,
                ramp_time,
                approach,
            } => {
                let scaling = TimeScaling::new(duration, ramp_time);
                let first = trajectory.scaled_reference(scaling.sample(T::zero()), yaw, from.yaw);
                Active::Trajectory {
                    t0,
                    approach: MinJerkMove::new(
                        from.position,
                        from.yaw,
                        first.position,
                        first.yaw,
                        &approach,
                    ),
                    scaling,
                    kept_yaw: from.yaw,
                }
            }
            Segment::Land(config) => Active::Land(LandRun::start(config, from.position, from.yaw)),
        };
    }

    fn step(&mut self, segment: &Segment<T>, now: T, dt: T, meas: &Measurement<T>) -> Outcome<T> {
        match (segment, &mut self.active) {
            (Segment::Idle { duration }, Active::Timed { t0 }) => {
                timed(*t0, *duration, now, Setpoint::MotorsOff, Phase::Idle, None)
            }
            (
                Segment::AttitudeStep {
                    attitude,
                    z,
                    duration,
                },
                Active::Timed { t0 },
            ) => {
                let setpoint = Setpoint::Attitude(AttitudeReference {
                    attitude: *attitude,
                    z: *z,
                    ..Default::default()
                });
                let carry = Carry {
                    position: [meas.position[0], meas.position[1], *z],
                    yaw: wrap_angle(attitude[2]),
                };
                timed(*t0, *duration, now, setpoint, Phase::Step, Some(carry))
            }
            (
                Segment::PositionStep {
                    position,
                    yaw,
                    duration,
                },
                Active::Timed { t0 },
            ) => {
                let carry = Carry {
                    position: *position,
                    yaw: wrap_angle(*yaw),
                };
                let setpoint = Setpoint::Position(carry.reference());
                timed(*t0, *duration, now, setpoint, Phase::Step, Some(carry))
            }
            (Segment::Hover { duration }, Active::Hover { t0, hold }) => {
                let setpoint = Setpoint::Position(hold.reference());
                timed(*t0, *duration, now, setpoint, Phase::Hovering, Some(*hold))
            }
            (Segment::GoTo { dwell, .. }, Active::GoTo { t0, path }) => {
                let elapsed = now - *t0;
                let end = Carry {
                    position: path.end(),
                    yaw: path.end_yaw(),
                };
                if elapsed < path.duration() {
                    Outcome::Running(Setpoint::Position(path.sample(elapsed)), Phase::Tracking)
                } else if elapsed < path.duration() + *dwell {
                    Outcome::Running(Setpoint::Position(end.reference()), Phase::Hovering)
                } else {
                    Outcome::Finished {
                        end_time: Some(*t0 + path.duration() + *dwell),
                        carry: Some(end),
                        hold: Setpoint::Position(end.reference()),
                    }
                }
            }
            (
                Segment::Trajectory {
                    trajectory, yaw, ..
                },
                Active::Trajectory {
                    t0,
                    approach,
                    scaling,
                    kept_yaw,
                },
            ) => track(trajectory, *yaw, *t0, approach, scaling, *kept_yaw, now),
            (Segment::TakeOff(_), Active::TakeOff(run)) => {
                let (reference, done) = run.step(dt, meas);
                if done {
                    let carry = Carry {
                        position: reference.position,
                        yaw: reference.yaw,
                    };
                    Outcome::Finished {
                        end_time: None,
                        carry: Some(carry),
                        hold: Setpoint::Position(carry.reference()),
                    }
                } else {
                    Outcome::Running(Setpoint::Position(reference), Phase::TakingOff)
                }
            }
            (Segment::Land(_), Active::Land(run)) => match run.step(dt, meas) {
                LandStatus::Descending(reference) => {
                    Outcome::Running(Setpoint::Position(reference), Phase::Landing)
                }
                LandStatus::Touchdown => {
                    self.landed = true;
                    Outcome::Finished {
                        end_time: None,
                        carry: None,
                        hold: Setpoint::MotorsOff,
                    }
                }
            },
            // The state always matches the segment it was started for; if it
            // ever did not, end the segment rather than panic.
            _ => Outcome::Finished {
                end_time: None,
                carry: self.carry,
                hold: self.hold,
            },
        }
    }
}

/// A segment that holds `setpoint` from `t0` for `duration` s.
fn timed<T: Real>(
    t0: T,
    duration: T,
    now: T,
    setpoint: Setpoint<T>,
    phase: Phase,
    carry: Option<Carry<T>>,
) -> Outcome<T> {
    if now - t0 < duration {
        Outcome::Running(setpoint, phase)
    } else {
        Outcome::Finished {
            end_time: Some(t0 + duration),
            carry,
            hold: setpoint,
        }
    }
}

/// The approach move, then the time-scaled trajectory.
fn track<T: Real>(
    trajectory: &Trajectory<T>,
    yaw: YawPolicy<T>,
    t0: T,
    approach: &MinJerkMove<T>,
    scaling: &TimeScaling<T>,
    kept_yaw: T,
    now: T,
) -> Outcome<T> {
    let elapsed = now - t0;
    if elapsed < approach.duration() {
        return Outcome::Running(
            Setpoint::Position(approach.sample(elapsed)),
            Phase::Tracking,
        );
    }
    let on_path = elapsed - approach.duration();
    if on_path < scaling.duration() {
        let reference = trajectory.scaled_reference(scaling.sample(on_path), yaw, kept_yaw);
        return Outcome::Running(Setpoint::Position(reference), Phase::Tracking);
    }
    let end = trajectory.scaled_reference(scaling.sample(scaling.duration()), yaw, kept_yaw);
    let carry = Carry {
        position: end.position,
        yaw: end.yaw,
    };
    Outcome::Finished {
        end_time: Some(t0 + approach.duration() + scaling.duration()),
        carry: Some(carry),
        hold: Setpoint::Position(carry.reference()),
    }
}
