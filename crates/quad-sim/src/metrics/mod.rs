//! Performance metrics of a run, computed online from its rows as the run
//! produces them ([`Window`], a [`Recorder`](crate::record::Recorder)), or
//! from a finished [`Log`] by replaying its rows through the same code
//! ([`compute`]): the numbers are the same either way, bit for bit.
//!
//! Every metric is defined once, with the rows it covers, the unit and when
//! it does not apply, in docs/metrics.md (generated from [`DOCS`] and
//! checked by quad-sim's tests). In short:
//!
//! - **Rows**: the analysis window `[t_from, t_end]` (from
//!   [`MetricsConfig::t_from`] to the last row); within it only the rows
//!   with the vehicle airborne count ([`scope`]: not before take-off, not
//!   after touchdown), and for an axis only those where the active
//!   `[[mission]]` entry references it (x and y have no reference under an
//!   attitude set-point; roll and pitch are tracked under a position
//!   set-point, where the position loop makes their references, but not
//!   commanded).
//! - **Tracking** (tracked rows): RMSE and largest |error| of `ref - y`;
//!   the steady-state error, the mean of `ref - y` over the commanded rows
//!   of the last [`MetricsConfig::steady_state_fraction`] (5%) of the
//!   airborne span, when the reference is held there (it moves by less
//!   than the smallest step).
//! - **Step response**: the step is the last jump of a commanded reference
//!   of at least [`scope::STEP_MIN_POSITION`] (1 cm) or
//!   [`scope::STEP_MIN_ANGLE`] (1°), standing out by
//!   [`MetricsConfig::step_jump_ratio`] (10) from the changes just before
//!   and after it (see `step.rs`), so a smoothly moving reference (a ramp, a
//!   circle, a polynomial trajectory) has none. From the step at `t_s`: `y0
//!   = y(t_s)`, `r_f` = the last commanded reference, `Δ = r_f - y0`. Rise
//!   time (10% → 90% of Δ), overshoot (% of |Δ|), settling time (2% band)
//!   follow the usual definitions, over the commanded rows, with crossing
//!   times interpolated linearly between rows.
//!
//! What does not apply is `None` (`null` in summary.json, `-` in the CLI's
//! table, an empty field in a sweep's runs.csv, `None` in Python).
//!
//! Angle errors (roll, pitch, yaw) are wrapped to (-π, π], so a yaw of
//! `π - 0.01` tracking a reference of `-π + 0.01` has an error of 0.02 rad.
//!
//! Global metrics (airborne rows): largest tilt, largest distance to the
//! position reference (where x, y and z are commanded), RMS and total
//! variation ("chattering") of the inputs u1..u4, and the fraction of rows
//! whose controller status has a saturation bit set.

mod docs;
pub mod scope;
mod step;
#[cfg(test)]
mod tests;
mod window;

use std::f64::consts::{PI, TAU};

use serde::{Deserialize, Deserializer, Serialize};

use crate::channels::{
    PITCH, PITCH_REF, ROLL, ROLL_REF, X, X_REF, Y, Y_REF, YAW, YAW_REF, Z, Z_REF,
};
use crate::log::Log;
pub use docs::{DOCS, MetricDoc, table as docs_table};
pub use scope::{AxisSet, EntryScope, RowScope, Scope};
pub use window::Window;

/// Settings of [`compute`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricsConfig {
    /// Start of the analysis window, s of sim time; `None` for the first row.
    /// The window ends at the last row.
    pub t_from: Option<f64>,
    /// Bits of the `status` channel (a bit set stored as f64) that mean "the
    /// controller saturated"; by default quad-control's
    /// [`Status::SATURATED`](quad_control::Status::SATURATED) (thrust or
    /// rotor saturated).
    pub saturated_mask: u32,
    /// Fraction of the window, at its end, over which the steady-state error
    /// is averaged (dimensionless, (0, 1]); 0.05 by default. At least one row
    /// is used.
    pub steady_state_fraction: f64,
    /// Half-width of the settling band, as a fraction of |Δ|
    /// (dimensionless); 0.02 (2%) by default.
    pub settling_band: f64,
    /// A change of the reference is a jump when it exceeds this many times
    /// the changes of the rows just before and after it (dimensionless); 10
    /// by default.
    pub step_jump_ratio: f64,
    /// Which rows and axes count: the mission's ([`Scope::of_mission`]), or
    /// every axis whenever airborne ([`Scope::every_axis`], the default).
    #[serde(skip)]
    pub scope: Scope,
}

impl Default for MetricsConfig {
    fn default() -> Self {
        Self {
            t_from: None,
            saturated_mask: quad_control::Status::SATURATED,
            steady_state_fraction: 0.05,
            settling_band: 0.02,
            step_jump_ratio: 10.0,
            scope: Scope::every_axis(),
        }
    }
}

/// Why no metrics could be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MetricsError {
    /// Fewer than two rows lie in the analysis window.
    #[error(
        "the analysis window from t = {t_from} s holds {rows} row(s) of the log, at least 2 are needed; \
         lower `t_from` or run longer"
    )]
    WindowTooShort {
        /// Start of the window, s (the first row's time when not set).
        t_from: f64,
        /// Rows in the window.
        rows: usize,
    },
    /// The samples the end of the run decides (the steady-state tail, the
    /// last step's response) did not fit in memory.
    #[error("out of memory: the samples of the metrics window ({rows} rows) could not be kept")]
    OutOfMemory {
        /// Rows in the window.
        rows: usize,
    },
}

/// Metrics of a run. Serializes to JSON with snake_case names; `None` as
/// `null`. Times in s, positions in m, angles in rad.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Time of the first row of the analysis window, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub t_from: f64,
    /// Time of the last row, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub t_end: f64,
    /// `t_end - t_from`, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub duration: f64,
    /// Rows in the window.
    pub samples: usize,
    /// Rows of the window with the vehicle airborne (`z` above the ground
    /// contact tolerance): the rows every other metric covers.
    pub airborne_samples: usize,
    /// Time airborne in the window, s: the sum of the spans of consecutive
    /// airborne rows.
    #[serde(deserialize_with = "nan_if_null")]
    pub airborne_duration: f64,
    /// Per-axis metrics.
    pub axes: Axes,
    /// Largest tilt over the airborne rows, the angle between body z and
    /// world z, `acos(cos φ cos θ)`, rad; `None` without airborne rows.
    pub max_tilt: Option<f64>,
    /// RMS of each input over the airborne rows: u1 in N, u2..u4 in N·m;
    /// `None` without airborne rows.
    pub control_effort_rms: Option<Inputs>,
    /// Chattering: total variation of each input between consecutive
    /// airborne rows per second airborne, `Σ |u[k+1] - u[k]| /
    /// airborne_duration`: u1 in N/s, u2..u4 in N·m/s; `None` without
    /// airborne time.
    pub chattering: Option<Inputs>,
    /// Fraction of the airborne rows whose status has a bit of
    /// [`MetricsConfig::saturated_mask`] set, in [0, 1]; `None` without
    /// airborne rows.
    pub saturated_fraction: Option<f64>,
    /// Largest distance between the position and its reference
    /// ([`position_error`]) over the airborne rows that command x, y and z,
    /// m; NaN without such rows or when any row's is. Not written to
    /// `summary.json` (whose keys are stable); the sweep's
    /// `position_max_error` column.
    #[serde(skip, default = "nan")]
    pub position_max_error: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// Metrics of the six axes, keyed `x`, `y`, `z`, `roll`, `pitch`, `yaw`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axes {
    /// Position x, m.
    pub x: AxisMetrics,
    /// Position y, m.
    pub y: AxisMetrics,
    /// Altitude z, m.
    pub z: AxisMetrics,
    /// Roll φ, rad.
    pub roll: AxisMetrics,
    /// Pitch θ, rad.
    pub pitch: AxisMetrics,
    /// Yaw ψ, rad.
    pub yaw: AxisMetrics,
}

impl Axes {
    /// The axes with their names, in the order x, y, z, roll, pitch, yaw.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, &AxisMetrics)> {
        [
            ("x", &self.x),
            ("y", &self.y),
            ("z", &self.z),
            ("roll", &self.roll),
            ("pitch", &self.pitch),
            ("yaw", &self.yaw),
        ]
        .into_iter()
    }
}

/// Metrics of one axis (the units of the axis: m for x, y, z; rad for roll,
/// pitch, yaw). `None` where a metric does not apply.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisMetrics {
    /// Rows that track the axis: airborne, with a reference for it.
    pub samples: usize,
    /// Root mean square of the error `ref - y` over the tracked rows;
    /// `None` without any.
    pub rmse: Option<f64>,
    /// Largest |ref - y| over the tracked rows; `None` without any.
    pub max_abs_error: Option<f64>,
    /// Mean of `ref - y` over the commanded rows of the last
    /// [`MetricsConfig::steady_state_fraction`] of the airborne span,
    /// signed (positive when y stays below the reference); `None` when no
    /// row there commands the axis or its reference moves there by the
    /// smallest step or more.
    pub steady_state_error: Option<f64>,
    /// The response to the last step of the reference; `None` without a
    /// step of at least [`scope::STEP_MIN_POSITION`] or
    /// [`scope::STEP_MIN_ANGLE`].
    pub step: Option<StepMetrics>,
}

/// Response to the last step of a reference (units of the axis).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepMetrics {
    /// Time of the step (the row at which the reference jumped), s.
    #[serde(deserialize_with = "nan_if_null")]
    pub t_step: f64,
    /// Measured value at the step, `y0`.
    #[serde(deserialize_with = "nan_if_null")]
    pub initial: f64,
    /// Final reference `r_f` (that of the last row commanding the axis).
    #[serde(deserialize_with = "nan_if_null")]
    pub target: f64,
    /// Step size `Δ = r_f - y0` (wrapped to (-π, π] for angles), signed.
    #[serde(deserialize_with = "nan_if_null")]
    pub amplitude: f64,
    /// Time from reaching 10% to reaching 90% of Δ, s; `None` if 90% is
    /// never reached.
    pub rise_time: Option<f64>,
    /// Largest excursion beyond `r_f` in the direction of Δ, percent of
    /// |Δ|; 0 if y never passes `r_f`.
    #[serde(deserialize_with = "nan_if_null")]
    pub overshoot_percent: f64,
    /// Time from the step until `|r_f - y|` stays within the settling band
    /// (2% of |Δ|) to the end of the window, s; `None` if the last row is
    /// outside the band.
    pub settling_time: Option<f64>,
}

/// One value per input.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Thrust U1 (N based).
    #[serde(deserialize_with = "nan_if_null")]
    pub u1: f64,
    /// Roll torque (N·m based).
    #[serde(deserialize_with = "nan_if_null")]
    pub u2: f64,
    /// Pitch torque (N·m based).
    #[serde(deserialize_with = "nan_if_null")]
    pub u3: f64,
    /// Yaw torque (N·m based).
    #[serde(deserialize_with = "nan_if_null")]
    pub u4: f64,
}

/// serde_json writes NaN as `null`; read it back as NaN.
fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// One axis: its measured and reference row indices, and whether it is an
/// angle (its error wrapped to (-π, π]).
#[derive(Clone, Copy, Debug)]
struct Axis {
    y: usize,
    r: usize,
    angle: bool,
}

impl Axis {
    const fn new(y: usize, r: usize, angle: bool) -> Self {
        Self { y, r, angle }
    }

    /// `ref - y`, wrapped for angles.
    #[inline]
    fn error(self, reference: f64, y: f64) -> f64 {
        let e = reference - y;
        if self.angle { wrap_angle(e) } else { e }
    }
}

/// The six axes, in the order of [`Axes`].
const AXES: [Axis; 6] = [
    Axis::new(X, X_REF, false),
    Axis::new(Y, Y_REF, false),
    Axis::new(Z, Z_REF, false),
    Axis::new(ROLL, ROLL_REF, true),
    Axis::new(PITCH, PITCH_REF, true),
    Axis::new(YAW, YAW_REF, true),
];

/// `a` wrapped to (-π, π], rad.
pub fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let w = a - TAU * ((a + PI) / TAU).floor(); // in [-π, π)
    if w <= -PI { w + TAU } else { w }
}

/// Computes the [`Metrics`] of `log` over the window of `config`, by
/// feeding its rows to a [`Window`] (the online computation, so a log gives
/// the numbers the run computed as it went).
///
/// # Errors
///
/// [`MetricsError::WindowTooShort`] when fewer than two rows lie in the
/// window.
pub fn compute(log: &Log, config: &MetricsConfig) -> Result<Metrics, MetricsError> {
    let mut window = Window::new(config.clone());
    for row in log.rows() {
        window.push(row);
    }
    window.finish()
}

/// Distance between the position and its reference in one logged row, m.
#[inline]
pub fn position_error(row: &[f64]) -> f64 {
    let d = [
        row[X_REF] - row[X],
        row[Y_REF] - row[Y],
        row[Z_REF] - row[Z],
    ];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// Tilt of the body z axis from the world z axis, rad: acos(cos φ cos θ).
///
/// It never exceeds √(φ² + θ²): the tilt is the hypotenuse of the right
/// spherical triangle with legs |φ| and |θ| (cos c = cos a cos b, the
/// spherical law of Pythagoras), and on the unit sphere a right triangle's
/// hypotenuse is at most the Euclidean one (Toponogov's hinge comparison
/// with the plane). [`Window`] uses that bound to skip rows.
pub fn tilt(roll: f64, pitch: f64) -> f64 {
    (roll.cos() * pitch.cos()).clamp(-1.0, 1.0).acos()
}
