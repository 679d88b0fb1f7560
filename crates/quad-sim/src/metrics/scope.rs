//! Which rows each metric covers: a row counts only while the vehicle is
//! airborne, and an axis only while the active `[[mission]]` entry gives it
//! a reference (docs/metrics.md, "Phases").
//!
//! Read from the row itself (its `z`, `phase` and `segment` channels) and
//! the kind of each mission entry, so a stored log (an unpickled
//! `quadsim.Result`) is scoped exactly as the run was; nothing is added to
//! the files.

use quad_control::Setpoint;
use quad_guidance::{Phase, Segment};

use crate::channels::{CORE_COUNT, PHASE, SEGMENT, Z};

/// Height above which a row counts as airborne, m: quad-model's ground
/// contact tolerance (1 nm). The plant rests at exactly `z = 0` on the
/// ground (before take-off, after touchdown), so any row above it flies.
pub const AIRBORNE_ABOVE: f64 = quad_model::ground::GROUND_TOLERANCE;

/// Smallest jump of a position reference (x, y, z) that is a step, m (1 cm).
pub const STEP_MIN_POSITION: f64 = 0.01;

/// Smallest jump of an angle reference (roll, pitch, yaw) that is a step,
/// rad (1°).
pub const STEP_MIN_ANGLE: f64 = std::f64::consts::PI / 180.0;

/// A set of the six axes x, y, z, roll, pitch, yaw (bit `k` for axis `k`,
/// in the order of [`super::Axes`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AxisSet(u8);

impl AxisSet {
    /// No axis.
    pub const NONE: AxisSet = AxisSet(0);
    /// Every axis.
    pub const ALL: AxisSet = AxisSet(0b11_1111);
    /// x, y, z and yaw: what a position set-point references.
    pub const POSITION: AxisSet = AxisSet(0b10_0111);
    /// z, roll, pitch and yaw: what an attitude set-point references.
    pub const ATTITUDE: AxisSet = AxisSet(0b11_1100);

    /// Whether axis `k` (0..6) is in the set.
    #[inline]
    pub fn contains(self, k: usize) -> bool {
        self.0 & (1 << k) != 0
    }

    /// The bits, axis `k` at bit `k`.
    #[inline]
    pub fn bits(self) -> u8 {
        self.0
    }
}

/// What one `[[mission]]` entry references.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EntryScope {
    /// Axes whose error counts in the tracking metrics (RMSE, largest
    /// error): those with a reference from the mission, and roll and pitch
    /// under a position set-point (the references the position loop makes
    /// for the attitude loop).
    pub tracked: AxisSet,
    /// Axes whose reference the mission sets (steps, steady state): x, y,
    /// z, yaw under a position set-point; z, roll, pitch, yaw under an
    /// attitude one.
    pub commanded: AxisSet,
}

impl EntryScope {
    /// Motors off: nothing referenced.
    pub const NONE: EntryScope = EntryScope {
        tracked: AxisSet::NONE,
        commanded: AxisSet::NONE,
    };
    /// Every axis tracked and commanded (a log without a mission).
    pub const ALL: EntryScope = EntryScope {
        tracked: AxisSet::ALL,
        commanded: AxisSet::ALL,
    };
    /// A position set-point (take-off, hover, waypoints, trajectory,
    /// position step, landing).
    pub const POSITION: EntryScope = EntryScope {
        tracked: AxisSet::ALL,
        commanded: AxisSet::POSITION,
    };
    /// An attitude set-point (attitude step).
    pub const ATTITUDE: EntryScope = EntryScope {
        tracked: AxisSet::ATTITUDE,
        commanded: AxisSet::ATTITUDE,
    };

    /// The scope of the set-points a guidance segment gives.
    pub fn of_segment<T>(segment: &Segment<T>) -> Self {
        match segment {
            Segment::Idle { .. } => EntryScope::NONE,
            Segment::AttitudeStep { .. } => EntryScope::ATTITUDE,
            // NOTE: every kind by name (no `_` arm): a new kind does not
            // compile until it says which axes its rows count for.
            Segment::TakeOff(_)
            | Segment::Hover { .. }
            | Segment::GoTo { .. }
            | Segment::Trajectory { .. }
            | Segment::PositionStep { .. }
            | Segment::Land(_) => EntryScope::POSITION,
        }
    }

    /// The scope of one set-point.
    pub fn of_setpoint<T>(setpoint: &Setpoint<T>) -> Self {
        match setpoint {
            Setpoint::Position(_) => EntryScope::POSITION,
            Setpoint::Attitude(_) => EntryScope::ATTITUDE,
            Setpoint::MotorsOff => EntryScope::NONE,
        }
    }
}

/// The scope of every row of a run: per `[[mission]]` entry (the `segment`
/// channel), what it references.
#[derive(Clone, Debug, PartialEq)]
pub struct Scope {
    entries: Vec<EntryScope>,
    /// For a `segment` with no entry here.
    otherwise: EntryScope,
}

impl Default for Scope {
    /// [`Scope::every_axis`].
    fn default() -> Self {
        Self::every_axis()
    }
}

/// What one row covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowScope {
    /// The vehicle is off the ground (`z >` [`AIRBORNE_ABOVE`]).
    pub airborne: bool,
    /// The axes whose tracking error counts (empty unless airborne).
    pub tracked: AxisSet,
    /// The axes whose reference the mission sets (empty unless airborne).
    pub commanded: AxisSet,
}

impl Scope {
    /// Every axis tracked and commanded whenever the vehicle is airborne
    /// and its motors run: the scope of a log without its mission.
    pub fn every_axis() -> Self {
        Self {
            entries: Vec::new(),
            otherwise: EntryScope::ALL,
        }
    }

    /// The scope of a mission: `entries[s]` is the `[[mission]]` entry of
    /// guidance segment `s` (`Setup::mission_entries`).
    pub fn of_mission<'a, T: 'a>(
        segments: impl IntoIterator<Item = &'a Segment<T>>,
        entries: &[usize],
    ) -> Self {
        let mut scopes = Vec::new();
        for (segment, &entry) in segments.into_iter().zip(entries) {
            if scopes.len() <= entry {
                scopes.resize(entry + 1, EntryScope::NONE);
            }
            scopes[entry] = EntryScope::of_segment(segment);
        }
        Self {
            entries: scopes,
            otherwise: EntryScope::NONE,
        }
    }

    /// The scopes of the entries, in order (empty for
    /// [`Scope::every_axis`]).
    pub fn entries(&self) -> &[EntryScope] {
        &self.entries
    }

    /// Whether some entry of the mission (any, for
    /// [`Scope::every_axis`]) satisfies `f`.
    pub fn any_entry(&self, f: impl Fn(&EntryScope) -> bool) -> bool {
        if self.entries.is_empty() {
            f(&self.otherwise)
        } else {
            self.entries.iter().any(f)
        }
    }

    /// The scope of one row (row indices of [`crate::channels`]): nothing on
    /// the ground, with the motors off (phases `Idle`, `Landed`) or before
    /// the first entry; otherwise the active entry's.
    #[inline]
    pub fn row(&self, r: &[f64; CORE_COUNT]) -> RowScope {
        let airborne = r[Z] > AIRBORNE_ABOVE;
        let phase = r[PHASE];
        let motors_off = phase == Phase::Idle as u8 as f64 || phase == Phase::Landed as u8 as f64;
        let segment = r[SEGMENT];
        let entry = if !airborne || motors_off || segment < 0.0 || segment.is_nan() {
            EntryScope::NONE
        } else {
            *self
                .entries
                .get(segment as usize)
                .unwrap_or(&self.otherwise)
        };
        RowScope {
            airborne,
            tracked: entry.tracked,
            commanded: entry.commanded,
        }
    }
}

/// The smallest step of axis `k` (0..3 position, m; 3..6 angles, rad).
#[inline]
pub fn step_min(k: usize) -> f64 {
    if k < 3 {
        STEP_MIN_POSITION
    } else {
        STEP_MIN_ANGLE
    }
}
