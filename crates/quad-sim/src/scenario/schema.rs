//! The scenario file's schema: one typed struct per TOML table. Every field
//! says its unit; unknown keys are rejected (`deny_unknown_fields`). The
//! commented starter file (`quad init`) is `scenarios/starter.toml`.

use serde::{Deserialize, Serialize};

/// A whole scenario file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name of the run: the output folder `out/<name>/` and the summary.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Duration, step sizes, loop rates, seed.
    #[serde(default)]
    pub sim: Sim,
    /// The plant: a preset and overrides.
    #[serde(default)]
    pub vehicle: Vehicle,
    /// The controller: preset, gains, switching, rates, tilt limit, its own
    /// model of the vehicle.
    #[serde(default)]
    pub controller: ControllerSpec,
    /// Initial state (on the ground at the origin by default).
    #[serde(default)]
    pub initial: Initial,
    /// The mission: segments flown in order (`[[mission]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub mission: Vec<SegmentSpec>,
    /// Wind: mean, gusts, Dryden turbulence.
    #[serde(default)]
    pub wind: WindSpec,
    /// Disturbance forces and torques in time windows (`[[disturbance]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub disturbance: Vec<DisturbanceSpec>,
    /// Sensor noise and bias.
    #[serde(default)]
    pub noise: NoiseSpec,
    /// Which files to write, which channels, decimation.
    #[serde(default)]
    pub output: OutputSpec,
    /// Pass criteria that set the exit code.
    #[serde(default)]
    pub pass: PassSpec,
    /// When a run counts as diverged.
    #[serde(default)]
    pub limits: LimitsSpec,
}

/// `[sim]`: timing and seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sim {
    /// Length of the run, s (> 0). Default 10.
    pub duration: f64,
    /// Plant (RK4) step, s (> 0). Default 0.001 (1 kHz).
    pub plant_dt: f64,
    /// Attitude (inner) loop rate, Hz; must divide the plant rate 1/plant_dt.
    /// Default 1000.
    pub inner_rate: f64,
    /// Position and altitude (outer) loop and guidance rate, Hz; must divide
    /// the inner rate. Default 200.
    pub outer_rate: f64,
    /// Master seed of wind turbulence and sensor noise. Default 0.
    pub seed: u64,
    /// Stop the run once the mission has landed. Default false.
    pub stop_when_landed: bool,
}

impl Default for Sim {
    fn default() -> Self {
        Self {
            duration: 10.0,
            plant_dt: 0.001,
            inner_rate: 1000.0,
            outer_rate: 200.0,
            seed: 0,
            stop_when_landed: false,
        }
    }
}

/// A named parameter set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VehiclePreset {
    /// Table 1 of the paper with b, d of the OS4 (quad-model `Params::paper`).
    #[default]
    Paper,
    /// The OS4 as its own publications give it (Iyy = 0.0075, Jr = 6e-5).
    Os4,
}

/// `[vehicle]`: the plant's parameters: a preset, then any overrides.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// `"paper"` (default) or `"os4"`.
    #[serde(default)]
    pub preset: VehiclePreset,
    /// Mass, kg.
    pub mass: Option<f64>,
    /// Gravity, m/s².
    pub gravity: Option<f64>,
    /// Arm length, m.
    pub arm_length: Option<f64>,
    /// `[Ixx, Iyy, Izz]`, kg·m².
    pub inertia: Option<[f64; 3]>,
    /// Rotor inertia J_r, kg·m².
    pub rotor_inertia: Option<f64>,
    /// Thrust coefficient b, N·s² (thrust b ω² per rotor).
    pub thrust_coefficient: Option<f64>,
    /// Rotor reaction-torque coefficient d, N·m·s² (torque d ω² per rotor
    /// about its axis; not the translational `drag_coefficient`).
    pub torque_coefficient: Option<f64>,
    /// Lowest rotor speed, rad/s.
    pub rotor_speed_min: Option<f64>,
    /// Highest rotor speed, rad/s.
    pub rotor_speed_max: Option<f64>,
    /// Motor time constant, s (0 = ideal).
    pub motor_time_constant: Option<f64>,
    /// Translational drag coefficients `[c_x, c_y, c_z]`, dimensionless.
    pub drag_coefficient: Option<[f64; 3]>,
    /// Drag reference area A_c, m².
    pub drag_area: Option<f64>,
    /// Air density, kg/m³.
    pub air_density: Option<f64>,
    /// Rotor radius, m (ground effect).
    pub rotor_radius: Option<f64>,
    /// Ground-effect thrust gain on or off.
    pub ground_effect: Option<bool>,
    /// Upper bound of the ground-effect gain, ≥ 1.
    pub ground_effect_max_gain: Option<f64>,
}

/// A named controller configuration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerPreset {
    /// Table 2 gains, sign switching, no feed-forward (quad-smc `Config::paper`).
    Paper,
    /// Tuned gains that meet the paper's settling claims, boundary layers,
    /// feed-forward (quad-smc `Config::tuned`).
    #[default]
    Tuned,
}

/// `[controller]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// `"tuned"` (default) or `"paper"`.
    #[serde(default)]
    pub preset: ControllerPreset,
    /// Use the reference's derivatives (true) or the paper's `ẋ_d = 0` (false).
    pub feedforward: Option<bool>,
    /// Largest tilt the position loop may command, rad, in (0, π/2).
    pub tilt_max: Option<f64>,
    /// Time constant of the filtered derivative of φ_d, θ_d, s; 0 = raw
    /// difference; absent = preset. Use `attitude_reference_derivative =
    /// "zero"` for the paper's choice.
    pub attitude_reference_time_constant: Option<f64>,
    /// `"zero"` (the paper) or `"filtered"`.
    pub attitude_reference_derivative: Option<ReferenceDerivativeKind>,
    /// Gain overrides per loop.
    #[serde(default)]
    pub gains: GainsSpec,
    /// Switching function per loop.
    #[serde(default)]
    pub switching: SwitchingSpecs,
    /// The controller's own model of the vehicle: the plant's parameters
    /// unless overridden here (that is how model uncertainty is studied).
    #[serde(default)]
    pub model: ControllerModel,
}

/// Source of the attitude-reference derivative in position mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceDerivativeKind {
    /// Zero (the paper).
    Zero,
    /// Filtered finite difference.
    Filtered,
}

/// `[controller.gains]`: per-loop overrides of the preset's gains.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    /// Roll loop (Table 2: k1, k2).
    #[serde(default)]
    pub roll: AxisGainsSpec,
    /// Pitch loop (k3, k4).
    #[serde(default)]
    pub pitch: AxisGainsSpec,
    /// Yaw loop (k5, k6).
    #[serde(default)]
    pub yaw: AxisGainsSpec,
    /// Altitude loop (k7, k8).
    #[serde(default)]
    pub z: AxisGainsSpec,
    /// x loop (k9, k10).
    #[serde(default)]
    pub x: AxisGainsSpec,
    /// y loop (k11, k12).
    #[serde(default)]
    pub y: AxisGainsSpec,
}

/// Gains of one loop; absent fields keep the preset's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisGainsSpec {
    /// Sliding-surface slope λ, 1/s (Table 2's odd k).
    pub slope: Option<f64>,
    /// Linear reaching gain κ, 1/s (Table 2's even k).
    pub linear: Option<f64>,
    /// Switching gain η, in the unit of ṡ (rad/s² or m/s²).
    pub switching: Option<f64>,
}

/// `[controller.switching]`: switching function per loop group.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwitchingSpecs {
    /// Roll, pitch and yaw.
    pub attitude: Option<SwitchingSpec>,
    /// Altitude.
    pub altitude: Option<SwitchingSpec>,
    /// x and y.
    pub position: Option<SwitchingSpec>,
}

/// The kinds of switching function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwitchingKind {
    /// sign(s), the paper.
    Sign,
    /// sat(s/φ), boundary layer φ.
    Sat,
    /// tanh(s/φ).
    Tanh,
    /// Super-twisting (attitude only).
    SuperTwisting,
}

/// One switching function: `{ kind = "sat", boundary_layer = 0.2 }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwitchingSpec {
    /// `"sign"`, `"sat"`, `"tanh"` or `"super_twisting"`.
    pub kind: SwitchingKind,
    /// Boundary layer φ (sat, tanh), in the unit of s (rad/s or m/s), > 0.
    pub boundary_layer: Option<f64>,
    /// Super-twisting α, (unit of s)^½/s, > 0.
    pub alpha: Option<f64>,
    /// Super-twisting β, unit of s per s², > 0.
    pub beta: Option<f64>,
}

/// `[controller.model]`: the controller's model parameters; each absent
/// field takes the plant's value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerModel {
    /// Mass, kg.
    pub mass: Option<f64>,
    /// Gravity, m/s².
    pub gravity: Option<f64>,
    /// Arm length, m.
    pub arm_length: Option<f64>,
    /// `[Ixx, Iyy, Izz]`, kg·m².
    pub inertia: Option<[f64; 3]>,
    /// Rotor inertia, kg·m².
    pub rotor_inertia: Option<f64>,
    /// Thrust coefficient b, N·s².
    pub thrust_coefficient: Option<f64>,
    /// Rotor reaction-torque coefficient d, N·m·s².
    pub torque_coefficient: Option<f64>,
    /// Lowest rotor speed command, rad/s.
    pub rotor_speed_min: Option<f64>,
    /// Highest rotor speed command, rad/s.
    pub rotor_speed_max: Option<f64>,
}

/// `[initial]`: initial state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// Position `[x, y, z]`, m, world frame (z ≥ 0). Default on the ground at
    /// the origin.
    pub position: [f64; 3],
    /// Velocity `[vx, vy, vz]`, m/s, world frame.
    pub velocity: [f64; 3],
    /// Euler angles `[roll, pitch, yaw]`, rad (Z-Y-X).
    pub attitude: [f64; 3],
    /// Body rates `[p, q, r]`, rad/s.
    pub body_rate: [f64; 3],
    /// Rotor speeds: `"stopped"` (default) or `"hover"` (sqrt(m g / 4 b)).
    pub rotors: InitialRotors,
}

impl Default for Initial {
    fn default() -> Self {
        Self {
            position: [0.0; 3],
            velocity: [0.0; 3],
            attitude: [0.0; 3],
            body_rate: [0.0; 3],
            rotors: InitialRotors::Stopped,
        }
    }
}

/// Initial rotor speeds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialRotors {
    /// All at zero.
    #[default]
    Stopped,
    /// All at the hover speed of the plant.
    Hover,
}

/// The kinds of mission segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    /// Motors off for `duration`.
    Idle,
    /// Autonomous take-off to `altitude`.
    Takeoff,
    /// Hold the current reference for `duration`.
    Hover,
    /// Fly through `points` in turn.
    Waypoints,
    /// A closed-form trajectory: `shape` = circle, helix or lemniscate.
    Trajectory,
    /// Inner-loop set-points (`attitude`, `z`) for `duration`.
    AttitudeStep,
    /// Outer-loop set-point (`position`, `yaw`) for `duration`.
    PositionStep,
    /// Autonomous landing.
    Land,
}

/// The shapes of a trajectory segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Horizontal circle.
    Circle,
    /// Climbing circle.
    Helix,
    /// Figure-eight (lemniscate of Gerono).
    Lemniscate,
}

/// One `[[mission]]` segment. Which keys are allowed depends on `type`; the
/// check names any key that does not belong to it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Segment kind.
    #[serde(rename = "type")]
    pub kind: SegmentKind,
    /// Duration, s (idle, hover, trajectory, attitude_step, position_step).
    pub duration: Option<f64>,
    /// Take-off altitude, m (takeoff); trajectory altitude, m (trajectory).
    pub altitude: Option<f64>,
    /// Largest climb rate, m/s (takeoff); helix climb rate, m/s (trajectory).
    pub climb_rate: Option<f64>,
    /// Largest acceleration of the profile, m/s² (takeoff, land, waypoints,
    /// trajectory approach).
    pub acceleration: Option<f64>,
    /// Most the reference may lead (takeoff) or lag (land) the vehicle, m.
    pub max_lead: Option<f64>,
    /// Altitude tolerance that ends the take-off, m.
    pub tolerance: Option<f64>,
    /// Time within tolerance that ends the take-off, s.
    pub settle_time: Option<f64>,
    /// Largest descent rate, m/s (land).
    pub descent_rate: Option<f64>,
    /// Descent rate near the ground, m/s (land).
    pub final_descent_rate: Option<f64>,
    /// Height below which the final descent rate applies, m (land).
    pub final_height: Option<f64>,
    /// Touchdown: altitude at most this, m (land).
    pub touchdown_height: Option<f64>,
    /// Touchdown: vertical speed at most this, m/s (land).
    pub touchdown_speed: Option<f64>,
    /// Touchdown: both conditions for this long, s (land).
    pub touchdown_time: Option<f64>,
    /// Waypoints `[[x, y, z], ...]`, m (waypoints).
    pub points: Option<Vec<[f64; 3]>>,
    /// Yaw at each waypoint, rad (waypoints; as many as points), or the fixed
    /// yaw of a trajectory or a position step, rad.
    pub yaw: Option<YawSpec>,
    /// Peak speed, m/s (waypoints, trajectory approach).
    pub speed: Option<f64>,
    /// Peak yaw rate, rad/s (waypoints, trajectory approach).
    pub yaw_rate: Option<f64>,
    /// Hold time at each waypoint, s (waypoints).
    pub dwell: Option<f64>,
    /// Trajectory shape (trajectory).
    pub shape: Option<Shape>,
    /// Centre `[x, y]`, m (trajectory).
    pub centre: Option<[f64; 2]>,
    /// Radius (circle, helix) or half width (lemniscate), m (trajectory).
    pub radius: Option<f64>,
    /// Period of one lap, s (trajectory; negative turns clockwise).
    pub period: Option<f64>,
    /// Phase of the start on the path, rad (trajectory).
    pub phase: Option<f64>,
    /// Speed-up and slow-down time at each end, s (trajectory).
    pub ramp_time: Option<f64>,
    /// Attitude set-point `[roll, pitch, yaw]`, rad (attitude_step).
    pub attitude: Option<[f64; 3]>,
    /// Altitude set-point, m (attitude_step).
    pub z: Option<f64>,
    /// Position set-point `[x, y, z]`, m (position_step).
    pub position: Option<[f64; 3]>,
}

/// A yaw: one angle, a list of angles (one per waypoint), or `"velocity"`
/// (a trajectory's nose along its velocity).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum YawPolicyKind {
    /// Nose along the horizontal velocity.
    Velocity,
    /// Keep the yaw of the previous segment.
    Keep,
}

/// `[wind]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSpec {
    /// Mean wind `[x, y, z]`, m/s, world frame.
    #[serde(default)]
    pub mean: [f64; 3],
    /// Discrete 1 - cos gusts (`[[wind.gust]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gust: Vec<GustSpec>,
    /// Dryden turbulence (`[wind.dryden]`); absent = none.
    pub dryden: Option<DrydenSpec>,
}

/// One `[[wind.gust]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustSpec {
    /// Start time, s.
    pub start: f64,
    /// Duration, s (> 0).
    pub duration: f64,
    /// Peak velocity `[x, y, z]`, m/s, world frame.
    pub peak: [f64; 3],
}

/// `[wind.dryden]`: either explicit `sigma` and `length_scale`, or the
/// MIL-F-8785C low-altitude model from `wind_speed_20ft` and `altitude`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrydenSpec {
    /// Standard deviation per world axis `[σx, σy, σz]`, m/s.
    pub sigma: Option<[f64; 3]>,
    /// Length scale per world axis `[Lx, Ly, Lz]`, m.
    pub length_scale: Option<[f64; 3]>,
    /// Wind speed at 20 ft (6.1 m), m/s (MIL-F-8785C form).
    pub wind_speed_20ft: Option<f64>,
    /// Altitude for the MIL-F-8785C scales, m.
    pub altitude: Option<f64>,
    /// Airspeed V that turns length scales into time scales, m/s (> 0);
    /// default the mean wind speed, at least 1 m/s.
    pub airspeed: Option<f64>,
}

/// One `[[disturbance]]` window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Start time, s.
    pub start: f64,
    /// End time, s (> start).
    pub end: f64,
    /// Force `[x, y, z]`, N, world frame.
    #[serde(default)]
    pub force: [f64; 3],
    /// Torque `[x, y, z]`, N·m, body frame.
    #[serde(default)]
    pub torque: [f64; 3],
}

/// `[noise]`: per sensor channel.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Position, m.
    #[serde(default)]
    pub position: ChannelNoise,
    /// Velocity, m/s.
    #[serde(default)]
    pub velocity: ChannelNoise,
    /// Euler angles, rad.
    #[serde(default)]
    pub attitude: ChannelNoise,
    /// Body rates, rad/s.
    #[serde(default)]
    pub body_rate: ChannelNoise,
}

/// Noise of one channel.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelNoise {
    /// Standard deviation per axis, in the channel's unit (≥ 0).
    #[serde(default)]
    pub sigma: [f64; 3],
    /// Constant bias per axis, in the channel's unit.
    #[serde(default)]
    pub bias: [f64; 3],
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Write `run.csv`. Default true.
    pub csv: bool,
    /// Write `run.mcap`. Default true.
    pub mcap: bool,
    /// Write `summary.json`. Default true.
    pub summary: bool,
    /// Log every n-th plant step (≥ 1). Default 1.
    pub decimation: u32,
    /// Rate of the per-row MCAP topics (`/tf`, `/reference/pose`,
    /// `/quadsim/state`), Hz (> 0). Default 100: smooth in Foxglove, a tenth
    /// of the file of a 1 kHz log. The CSV keeps every logged row.
    pub mcap_rate: f64,
    /// CSV columns to write (default all); `t` is always first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub channels: Option<Vec<String>>,
    /// Start of the window the metrics are computed over, s. Default 0.
    pub metrics_from: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            csv: true,
            mcap: true,
            summary: true,
            decimation: 1,
            mcap_rate: 100.0,
            channels: None,
            metrics_from: 0.0,
        }
    }
}

/// `[pass]`: criteria checked after the run from `after` on; any one
/// failing makes the exit code 1.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PassSpec {
    /// Time from which the criteria apply, s. Default 0.
    #[serde(default)]
    pub after: f64,
    /// Largest distance to the position reference, m.
    pub max_position_error: Option<f64>,
    /// Largest altitude error, m.
    pub max_altitude_error: Option<f64>,
    /// Largest roll, pitch or yaw error, rad.
    pub max_attitude_error: Option<f64>,
    /// Largest tilt, rad.
    pub max_tilt: Option<f64>,
    /// The mission must end landed.
    pub landed: Option<bool>,
}

/// `[limits]`: divergence detection.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Largest tilt before the run is stopped as a flip, rad. Default 80°.
    pub max_tilt: Option<f64>,
    /// Largest distance to the reference, m. Default 50.
    pub max_position_error: Option<f64>,
    /// Largest speed, m/s. Default 50.
    pub max_speed: Option<f64>,
    /// Largest body rate, rad/s. Default 50.
    pub max_body_rate: Option<f64>,
}
