//! The three tasks: where the reference is at each time, and where an
//! episode starts.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::{UnitQuaternion, Vector3};
use quad_guidance::{Circle, Lemniscate, Trajectory as Path};
use quad_model::State;

use super::config::{EnvConfig, Trajectory};
use quad_sim::sampling::Stream;

/// What the policy is asked to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    /// Reach and hold the target from a randomized initial state
    /// (`quadsim/Hover-v0`).
    Hover,
    /// Follow a closed-form trajectory (circle or figure-eight) around the
    /// target, starting near it at a random phase (`quadsim/Track-v0`).
    Track,
    /// Recover from a random attitude (up to upside down), velocity and
    /// body rates, and hold the target (`quadsim/Recover-v0`, the
    /// throw-and-catch task).
    Recover,
}

impl Task {
    /// Its name: `"hover"`, `"track"` or `"recover"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Hover => "hover",
            Self::Track => "track",
            Self::Recover => "recover",
        }
    }

    /// The task called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "hover" => Some(Self::Hover),
            "track" => Some(Self::Track),
            "recover" => Some(Self::Recover),
            _ => None,
        }
    }
}

/// The reference of one episode: a fixed point, or a trajectory at a phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Reference {
    Point(Vector3<f64>),
    Path(Path<f64>),
}

impl Reference {
    /// The reference for an episode of `config` (`stream` draws the phase).
    pub(crate) fn draw(config: &EnvConfig, stream: &mut Stream) -> Self {
        let c = config.target;
        match config.task {
            Task::Hover | Task::Recover => Self::Point(Vector3::from(c)),
            Task::Track => {
                let phase = stream.unit() * TAU;
                Self::Path(match config.trajectory {
                    Trajectory::Circle { radius, period } => Path::Circle(Circle::with_period(
                        [c[0], c[1]],
                        c[2],
                        radius,
                        period,
                        phase,
                    )),
                    Trajectory::Lemniscate { radius, period } => Path::Lemniscate(Lemniscate {
                        centre: [c[0], c[1]],
                        altitude: c[2],
                        half_width: radius,
                        angular_rate: TAU / period,
                        phase,
                    }),
                })
            }
        }
    }

    /// Position (m) and velocity (m/s) of the reference at episode time `t`
    /// (s), world frame.
    #[inline]
    pub(crate) fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Self::Point(p) => (*p, Vector3::zeros()),
            Self::Path(path) => {
                let s = path.sample(t);
                (Vector3::from(s.position), Vector3::from(s.velocity))
            }
        }
    }
}

/// Uniform in [-h, h].
fn spread(stream: &mut Stream, h: f64) -> f64 {
    (2.0 * stream.unit() - 1.0) * h
}

/// An initial state around the reference at t = 0: position, velocity,
/// roll, pitch, yaw and body rates uniform within the spread (z at least
/// 0.2 m), rotors at `rotor_speed` (rad/s).
pub(crate) fn initial_state(
    config: &EnvConfig,
    reference: &Reference,
    rotor_speed: f64,
    stream: &mut Stream,
) -> State {
    let s = &config.spread;
    let (p, v) = reference.at(0.0);
    let mut position = p;
    for i in 0..3 {
        position[i] += spread(stream, s.position);
    }
    position.z = position.z.max(0.2);
    let mut velocity = v;
    for i in 0..3 {
        velocity[i] += spread(stream, s.velocity);
    }
    let roll = spread(stream, s.tilt);
    let pitch = spread(stream, s.tilt.min(FRAC_PI_2));
    let yaw = spread(stream, s.yaw);
    let mut body_rate = Vector3::zeros();
    for i in 0..3 {
        body_rate[i] = spread(stream, s.body_rate);
    }
    State {
        position,
        velocity,
        attitude: UnitQuaternion::from_euler_angles(roll, pitch, yaw),
        body_rate,
        rotor_speed: [rotor_speed; 4],
    }
}
