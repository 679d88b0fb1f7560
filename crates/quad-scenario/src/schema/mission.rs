//! `[[mission]]`: the segments flown in order, one struct per kind, chosen
//! by the segment's `type`. Each kind accepts its own keys only; units are
//! on every field.

use schemars::JsonSchema;
use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize};

/// One `[[mission]]` segment.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum SegmentSpec {
    /// Motors off.
    Idle(IdleSpec),
    /// Autonomous take-off.
    Takeoff(TakeoffSpec),
    /// Hold the current reference.
    Hover(HoverSpec),
    /// Fly through points in turn.
    Waypoints(WaypointsSpec),
    /// A closed-form trajectory.
    Trajectory(TrajectorySpec),
    /// Inner-loop set-points.
    AttitudeStep(AttitudeStepSpec),
    /// Outer-loop set-point.
    PositionStep(PositionStepSpec),
    /// Autonomous landing.
    Land(LandSpec),
}

/// The kinds of segment: the values of `type`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    /// [`IdleSpec`].
    Idle,
    /// [`TakeoffSpec`].
    Takeoff,
    /// [`HoverSpec`].
    Hover,
    /// [`WaypointsSpec`].
    Waypoints,
    /// [`TrajectorySpec`].
    Trajectory,
    /// [`AttitudeStepSpec`].
    AttitudeStep,
    /// [`PositionStepSpec`].
    PositionStep,
    /// [`LandSpec`].
    Land,
}

impl SegmentKind {
    /// Every kind, in declaration order.
    pub const ALL: [SegmentKind; 8] = [
        Self::Idle,
        Self::Takeoff,
        Self::Hover,
        Self::Waypoints,
        Self::Trajectory,
        Self::AttitudeStep,
        Self::PositionStep,
        Self::Land,
    ];

    /// The `type` value: `"idle"`, `"takeoff"`, ...
    pub fn name(self) -> &'static str {
        match self {
            Self::Idle => "idle",
            Self::Takeoff => "takeoff",
            Self::Hover => "hover",
            Self::Waypoints => "waypoints",
            Self::Trajectory => "trajectory",
            Self::AttitudeStep => "attitude_step",
            Self::PositionStep => "position_step",
            Self::Land => "land",
        }
    }

    /// Deserializes the segment of this kind (its keys but `type`).
    ///
    /// # Errors
    ///
    /// The deserializer's: an unknown key (for this kind), a missing or
    /// mistyped value.
    pub fn deserialize<'de, D: Deserializer<'de>>(self, d: D) -> Result<SegmentSpec, D::Error> {
        Ok(match self {
            Self::Idle => SegmentSpec::Idle(IdleSpec::deserialize(d)?),
            Self::Takeoff => SegmentSpec::Takeoff(TakeoffSpec::deserialize(d)?),
            Self::Hover => SegmentSpec::Hover(HoverSpec::deserialize(d)?),
            Self::Waypoints => SegmentSpec::Waypoints(WaypointsSpec::deserialize(d)?),
            Self::Trajectory => SegmentSpec::Trajectory(TrajectorySpec::deserialize(d)?),
            Self::AttitudeStep => SegmentSpec::AttitudeStep(AttitudeStepSpec::deserialize(d)?),
            Self::PositionStep => SegmentSpec::PositionStep(PositionStepSpec::deserialize(d)?),
            Self::Land => SegmentSpec::Land(LandSpec::deserialize(d)?),
        })
    }
}

impl SegmentSpec {
    /// The segment's kind.
    pub fn kind(&self) -> SegmentKind {
        match self {
            Self::Idle(_) => SegmentKind::Idle,
            Self::Takeoff(_) => SegmentKind::Takeoff,
            Self::Hover(_) => SegmentKind::Hover,
            Self::Waypoints(_) => SegmentKind::Waypoints,
            Self::Trajectory(_) => SegmentKind::Trajectory,
            Self::AttitudeStep(_) => SegmentKind::AttitudeStep,
            Self::PositionStep(_) => SegmentKind::PositionStep,
            Self::Land(_) => SegmentKind::Land,
        }
    }
}

/// `type = "idle"`: motors off for `duration`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct IdleSpec {
    /// How long, s (> 0).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub duration: f64,
}

/// `type = "hover"`: hold the current reference for `duration`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HoverSpec {
    /// How long, s (> 0).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub duration: f64,
}

/// `type = "takeoff"`: autonomous take-off to `altitude` (the paper's
/// section 3-2-2), done once within `tolerance` for `settle_time`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TakeoffSpec {
    /// Target altitude, m (≥ 0: the ground is z = 0).
    #[schemars(range(min = 0))]
    pub altitude: f64,
    /// Largest climb rate, m/s (> 0); default 0.5.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub climb_rate: Option<f64>,
    /// Largest acceleration of the profile, m/s² (> 0); default 1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub acceleration: Option<f64>,
    /// Most the reference may lead the vehicle, m (> 0); default 0.3.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_lead: Option<f64>,
    /// Altitude tolerance that ends the take-off, m (> 0); default 0.05.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub tolerance: Option<f64>,
    /// Time within tolerance that ends the take-off, s (≥ 0); default 0.5.
    #[schemars(range(min = 0))]
    pub settle_time: Option<f64>,
}

/// `type = "land"`: autonomous landing, touchdown detection, motors off.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LandSpec {
    /// Largest descent rate, m/s (> 0); default 0.5.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub descent_rate: Option<f64>,
    /// Descent rate near the ground, m/s (> 0, at most `descent_rate`);
    /// default 0.2.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub final_descent_rate: Option<f64>,
    /// Height below which the final descent rate applies, m (≥ 0); default
    /// 0.5.
    #[schemars(range(min = 0))]
    pub final_height: Option<f64>,
    /// Largest acceleration of the profile, m/s² (> 0); default 1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub acceleration: Option<f64>,
    /// Most the reference may lag the vehicle, m (> 0); default 0.3.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_lead: Option<f64>,
    /// Touchdown: altitude at most this, m (≥ 0); default 0.05.
    #[schemars(range(min = 0))]
    pub touchdown_height: Option<f64>,
    /// Touchdown: vertical speed at most this, m/s (> 0); default 0.1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub touchdown_speed: Option<f64>,
    /// Touchdown: both conditions for this long, s (≥ 0); default 0.5.
    #[schemars(range(min = 0))]
    pub touchdown_time: Option<f64>,
}

/// `type = "waypoints"`: fly through `points` in turn, at rest at each
/// (minimum-jerk moves).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSpec {
    /// `[[x, y, z], ...]`, m, world frame (at least one; each z ≥ 0).
    #[schemars(length(min = 1))]
    pub points: Vec<[f64; 3]>,
    /// Yaw at the points, rad: one angle for all, one per point, or `"keep"`
    /// (default: the previous segment's).
    pub yaw: Option<YawSpec>,
    /// Peak speed, m/s (> 0); default 1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub speed: Option<f64>,
    /// Peak acceleration, m/s² (> 0); default 1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub acceleration: Option<f64>,
    /// Peak yaw rate, rad/s (> 0); default 1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub yaw_rate: Option<f64>,
    /// Hold time at each point, s (≥ 0); default 0.
    #[schemars(range(min = 0))]
    pub dwell: Option<f64>,
}

/// `type = "trajectory"`: a closed-form path (circle, helix or
/// figure-eight), approached by a minimum-jerk move and entered with a
/// speed ramp.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// The path's shape.
    pub shape: Shape,
    /// Centre `[x, y]`, m; default the origin.
    pub centre: Option<[f64; 2]>,
    /// Altitude, m (the helix's start; ≥ 0).
    #[schemars(range(min = 0))]
    pub altitude: f64,
    /// Radius (circle, helix) or half width (lemniscate), m (> 0).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub radius: f64,
    /// Period of one lap, s (non-zero; negative turns clockwise).
    pub period: f64,
    /// Phase of the start on the path, rad; default 0.
    pub phase: Option<f64>,
    /// Climb rate of a helix, m/s (required for, and only for, `"helix"`).
    pub climb_rate: Option<f64>,
    /// How long the path is flown, s (> 0).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub duration: f64,
    /// Speed-up and slow-down time at each end, s (≥ 0); default
    /// min(duration / 4, 2).
    #[schemars(range(min = 0))]
    pub ramp_time: Option<f64>,
    /// Yaw: one angle (rad), `"velocity"` (nose along the path) or
    /// `"keep"` (default).
    pub yaw: Option<YawSpec>,
    /// Peak speed of the approach, m/s (> 0); default 1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub speed: Option<f64>,
    /// Peak acceleration of the approach, m/s² (> 0); default 1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub acceleration: Option<f64>,
    /// Peak yaw rate of the approach, rad/s (> 0); default 1.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub yaw_rate: Option<f64>,
}

/// The shapes of a trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Horizontal circle.
    Circle,
    /// Climbing circle.
    Helix,
    /// Figure-eight (lemniscate of Gerono).
    Lemniscate,
}

/// `type = "attitude_step"`: inner-loop set-points for `duration` (the
/// paper's Figs. 3 and 4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AttitudeStepSpec {
    /// `[roll, pitch, yaw]`, rad (Z-Y-X).
    pub attitude: [f64; 3],
    /// Altitude, m (≥ 0).
    #[schemars(range(min = 0))]
    pub z: f64,
    /// How long, s (> 0).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub duration: f64,
}

/// `type = "position_step"`: an outer-loop set-point for `duration` (the
/// paper's Figs. 5 and 6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PositionStepSpec {
    /// `[x, y, z]`, m, world frame (z ≥ 0).
    pub position: [f64; 3],
    /// Yaw, rad; default 0.
    pub yaw: Option<f64>,
    /// How long, s (> 0).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub duration: f64,
}

/// A yaw: one angle, a list of angles (one per waypoint), or a policy
/// (`"velocity"`: a trajectory's nose along its velocity; `"keep"`: the
/// previous segment's yaw).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum YawSpec {
    /// One yaw, rad.
    Angle(f64),
    /// One yaw per waypoint, rad.
    List(Vec<f64>),
    /// `"velocity"` or `"keep"`.
    Policy(YawPolicyKind),
}

/// Named yaw policies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum YawPolicyKind {
    /// Nose along the horizontal velocity.
    Velocity,
    /// Keep the yaw of the previous segment.
    Keep,
}

impl<'de> Deserialize<'de> for YawSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct YawVisitor;
        impl<'de> Visitor<'de> for YawVisitor {
            type Value = YawSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(r#"an angle in rad, a list of angles, "velocity" or "keep""#)
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<YawSpec, E> {
                Ok(YawSpec::Angle(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<YawSpec, E> {
                Ok(YawSpec::Angle(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<YawSpec, E> {
                Ok(YawSpec::Angle(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<YawSpec, E> {
                YawPolicyKind::deserialize(de::value::StrDeserializer::<E>::new(v))
                    .map(YawSpec::Policy)
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<YawSpec, A::Error> {
                let mut angles = Vec::new();
                while let Some(a) = seq.next_element::<f64>()? {
                    angles.push(a);
                }
                Ok(YawSpec::List(angles))
            }
        }
        d.deserialize_any(YawVisitor)
    }
}
