//! Why a run stopped, and the limits that declare it diverged.

use core::fmt;

use serde::{Deserialize, Serialize};

use crate::text::Short;

/// Bounds beyond which a run is declared diverged and stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergenceLimits {
    /// Largest tilt (angle between body z and world z), rad. Default 80°: a
    /// controller that lets the vehicle tilt further has lost it.
    pub max_tilt: f64,
    /// Largest distance between the vehicle and its position reference, m.
    /// Default 50.
    pub max_position_error: f64,
    /// Largest speed, m/s. Default 50.
    pub max_speed: f64,
    /// Largest body rate magnitude, rad/s. Default 50 (about 8 turns per second).
    pub max_body_rate: f64,
}

impl Default for DivergenceLimits {
    fn default() -> Self {
        Self {
            max_tilt: 80f64.to_radians(),
            max_position_error: 50.0,
            max_speed: 50.0,
            max_body_rate: 50.0,
        }
    }
}

/// What went wrong in a diverged run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Divergence {
    /// A state component became NaN or infinite.
    NonFinite,
    /// The tilt exceeded the limit (rad): the vehicle flipped.
    Flip {
        /// Tilt reached, rad.
        tilt: f64,
    },
    /// The vehicle ran away from its reference.
    Runaway {
        /// Distance to the reference, m.
        distance: f64,
    },
    /// The speed exceeded the limit.
    Overspeed {
        /// Speed reached, m/s.
        speed: f64,
    },
    /// The body rate exceeded the limit.
    Spin {
        /// Body rate magnitude reached, rad/s.
        rate: f64,
    },
}

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Termination {
    /// The scenario's duration elapsed.
    Completed,
    /// The mission ended with the vehicle landed and the run was told to
    /// stop then.
    Landed,
    /// The run diverged at time `time` (s) and was stopped.
    Diverged {
        /// Time of detection, s.
        time: f64,
        /// What diverged.
        divergence: Divergence,
    },
}

/// How a run ended, without the details: `summary.json`'s
/// `termination.reason`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TerminationKind {
    /// The scenario's duration elapsed.
    Completed,
    /// The mission ended landed and the run stopped then.
    Landed,
    /// The run diverged.
    Diverged,
}

impl TerminationKind {
    /// Every kind, in declaration order.
    pub const ALL: [Self; 3] = [Self::Completed, Self::Landed, Self::Diverged];

    /// The machine-readable name: `completed`, `landed`, `diverged`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Landed => "landed",
            Self::Diverged => "diverged",
        }
    }
}

impl fmt::Display for TerminationKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Termination {
    /// The kind of ending.
    pub fn kind(&self) -> TerminationKind {
        match self {
            Termination::Completed => TerminationKind::Completed,
            Termination::Landed => TerminationKind::Landed,
            Termination::Diverged { .. } => TerminationKind::Diverged,
        }
    }

    /// True for a run that diverged.
    pub fn is_diverged(&self) -> bool {
        matches!(self, Termination::Diverged { .. })
    }
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Divergence::NonFinite => write!(f, "the state became non-finite (NaN or infinite)"),
            Divergence::Flip { tilt } => {
                write!(
                    f,
                    "the vehicle flipped (tilt {:.1} deg)",
                    Short(tilt.to_degrees())
                )
            }
            Divergence::Runaway { distance } => {
                write!(
                    f,
                    "the vehicle ran away from its reference ({:.1} m)",
                    Short(*distance)
                )
            }
            Divergence::Overspeed { speed } => {
                write!(f, "the speed exceeded its limit ({:.1} m/s)", Short(*speed))
            }
            Divergence::Spin { rate } => {
                write!(
                    f,
                    "the body rate exceeded its limit ({:.1} rad/s)",
                    Short(*rate)
                )
            }
        }
    }
}

impl fmt::Display for Termination {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Termination::Completed => write!(f, "completed: the scenario's duration elapsed"),
            Termination::Landed => write!(f, "landed: the mission ended on the ground"),
            Termination::Diverged { time, divergence } => {
                write!(f, "diverged at t = {:.3} s: {divergence}", Short(*time))
            }
        }
    }
}
