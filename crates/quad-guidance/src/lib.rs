//! Guidance: take-off, hover, waypoints, trajectories, landing.
//!
//! On-board mission logic that produces a flight controller's reference
//! ([`Setpoint`](quad_control::Setpoint)) each update, for any controller
//! behind quad-control's `FlightController`: no heap, no panics, generic
//! over `f32`/`f64`. Build a [`Mission`] of [`Segment`]s, wrap it in a
//! [`Guidance`] and call [`Guidance::update`] once per control period.
//!
//! ```
//! use quad_guidance::{Guidance, Land, Mission, Segment, TakeOff};
//! use quad_control::Measurement;
//!
//! let mut mission = Mission::<f64>::new();
//! mission.push(Segment::TakeOff(TakeOff::to(1.0))).unwrap();
//! mission.push(Segment::Hover { duration: 2.0 }).unwrap();
//! mission.push(Segment::Land(Land::default())).unwrap();
//! let mut guidance = Guidance::new(mission);
//! let out = guidance.update(0.0, &Measurement::default());
//! assert_eq!(out.segment, Some(0));
//! ```
//!
//! Frames and units are those of ARCHITECTURE.md: world frame z up, the
//! ground at `z = 0`, SI units, yaw in radians wrapped into (-π, π].
//!
//! - [`trajectory`](Trajectory): circle, helix and figure-eight in closed
//!   form with analytic derivatives, fixed or velocity-facing yaw;
//! - [`MinJerkMove`]: waypoint moves, at rest at both ends;
//! - [`TakeOffRun`] / [`LandRun`] over [`AdaptiveAltitude`]: the paper's
//!   take-off and landing that adapt z_d to the vehicle (section 3-2-2);
//! - [`Mission`] / [`Guidance`]: the segment sequence and its state machine.

#![cfg_attr(not(any(test, feature = "std")), no_std)]

mod altitude;
mod landing;
mod mission;
mod profile;
mod runner;
mod takeoff;
mod trajectory;
mod waypoints;

#[cfg(test)]
mod tests;

pub use altitude::{AdaptiveAltitude, AltitudeLimits, Lead};
pub use landing::{Land, LandRun, LandStatus};
pub use mission::{DEFAULT_CAPACITY, Mission, MissionError, Segment};
pub use profile::{ScaledTime, TimeScaling, min_jerk, wrap_angle};
pub use runner::{DEFAULT_GROUND_HEIGHT, Guidance, GuidanceOutput, Phase};
pub use takeoff::{TakeOff, TakeOffRun};
pub use trajectory::{Circle, Helix, Lemniscate, PathSample, Trajectory, YawPolicy};
pub use waypoints::{MinJerkMove, MotionLimits, Waypoint};
