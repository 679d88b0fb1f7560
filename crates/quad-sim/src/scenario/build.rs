//! From the parsed [`Scenario`] to a validated [`Setup`]: every physically or
//! logically invalid value is reported with its TOML key, the value and what
//! is allowed.

use nalgebra::Vector3;
use quad_control::ModelParams;
use quad_guidance::{
    Circle, Helix, Land, Lemniscate, MissionError, MotionLimits, Segment, TakeOff, Trajectory,
    Waypoint, YawPolicy,
};
use quad_model::sensors::{Noise, SensorConfig};
use quad_model::wind::{DrydenConfig, Gust, Gusts, WindConfig};
use quad_model::{Params, State};
use quad_smc::{Config, ReferenceDerivative, Switching};

use super::error::ScenarioError;
use super::schema::*;
use crate::channels::Layout;
use crate::controller::ControllerConfig;
use crate::disturbance::Disturbance;
use crate::evaluation::EvaluationPlan;
use crate::output::{Format, Formats};
use crate::pass::PassCriteria;
use crate::setup::{MISSION_CAPACITY, RunMission, Setup, Timing};
use crate::termination::DivergenceLimits;

/// A scenario turned into what the runner and the writers need.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The run itself.
    pub setup: Setup,
    /// What to write.
    pub output: OutputPlan,
    /// What must hold for the run to pass.
    pub pass: PassCriteria,
}

impl Plan {
    /// What the run's evaluation needs: the metrics window and the pass
    /// criteria.
    pub fn evaluation(&self) -> EvaluationPlan {
        EvaluationPlan {
            metrics_from: self.output.metrics_from,
            pass: self.pass.clone(),
        }
    }
}

/// Which files and columns to write.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputPlan {
    /// The files to write (`[output]`'s `csv`, `mcap`, `summary` flags).
    pub formats: Formats,
    /// CSV columns: row indices of the run's layout (see
    /// [`crate::channels`]), in order.
    pub columns: Vec<usize>,
    /// Start of the metrics window, s.
    pub metrics_from: f64,
    /// Log rows per message on the per-row MCAP topics (≥ 1).
    pub mcap_decimation: usize,
}

/// Most rows a run may log (about 3.9 GB of f64).
pub const MAX_LOG_ROWS: f64 = 1e7;

struct Ctx<'a> {
    origin: &'a str,
}

impl Ctx<'_> {
    fn invalid(
        &self,
        key: impl Into<String>,
        value: impl ToString,
        allowed: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin.to_string(),
            key: key.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    fn positive(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(key, v, "must be a positive, finite number"))
        }
    }

    fn non_negative(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(key, v, "must be a finite number ≥ 0"))
        }
    }

    fn finite(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(key, v, "must be a finite number"))
        }
    }

    fn finite3(&self, key: &str, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{key}[{i}]"), *x)?;
        }
        Ok(Vector3::from(v))
    }
}

/// Maps a library field name (`inertia.x`) to its TOML form (`inertia[0]`).
fn toml_field(field: &str) -> String {
    field
        .replace(".x", "[0]")
        .replace(".y", "[1]")
        .replace(".z", "[2]")
}

impl Scenario {
    /// Validates the scenario and builds the run. `origin` names the file in
    /// errors.
    pub fn plan(&self, origin: &str) -> Result<Plan, ScenarioError> {
        let cx = Ctx { origin };
        if self.name.trim().is_empty() {
            return Err(cx.invalid(
                "name",
                "\"\"",
                "must be a non-empty name (it names the output folder)",
            ));
        }
        if self.name.contains(['/', '\\']) || self.name == "." || self.name == ".." {
            return Err(cx.invalid(
                "name",
                format!("{:?}", self.name),
                "must not contain path separators",
            ));
        }
        let timing = self.timing(&cx)?;
        let plant = self.vehicle(&cx)?;
        let controller = ControllerConfig::Smc(self.controller_config(&cx, &plant)?);
        let initial = self.initial_state(&cx, &plant)?;
        let mission = self.mission(&cx)?;
        let wind = self.wind_config(&cx)?;
        let sensors = self.sensor_config(&cx)?;
        let disturbances = self.disturbances(&cx)?;
        let limits = self.divergence_limits(&cx)?;
        let pass = self.pass_criteria(&cx)?;
        let output = self.output_plan(&cx, &controller)?;
        let setup = Setup {
            name: self.name.clone(),
            seed: self.sim.seed,
            timing,
            plant,
            initial,
            controller,
            mission,
            wind,
            sensors,
            disturbances,
            limits,
            stop_when_landed: self.sim.stop_when_landed,
        };
        Ok(Plan {
            setup,
            output,
            pass,
        })
    }

    fn timing(&self, cx: &Ctx) -> Result<Timing, ScenarioError> {
        let s = &self.sim;
        let duration = cx.positive("sim.duration", s.duration)?;
        let dt = cx.positive("sim.plant_dt", s.plant_dt)?;
        if dt > 0.05 {
            return Err(cx.invalid(
                "sim.plant_dt",
                dt,
                "must be at most 0.05 s (20 Hz): RK4 on the attitude dynamics needs small steps",
            ));
        }
        if duration / dt > 1e9 {
            return Err(cx.invalid(
                "sim.duration",
                duration,
                "gives more than 1e9 plant steps; shorten it or raise sim.plant_dt",
            ));
        }
        let plant_rate = 1.0 / dt;
        let inner = cx.positive("sim.inner_rate", s.inner_rate)?;
        let outer = cx.positive("sim.outer_rate", s.outer_rate)?;
        let divides = |key: &str,
                       rate: f64,
                       base: f64,
                       base_name: &str|
         -> Result<u32, ScenarioError> {
            let ratio = base / rate;
            let n = ratio.round();
            if n < 1.0 || (ratio - n).abs() > 1e-6 * ratio {
                return Err(cx.invalid(
                    key,
                    format!("{rate} Hz"),
                    format!(
                        "must divide the {base_name} ({base} Hz): {base}/n Hz for a whole n, e.g. {}, {}, {}",
                        base,
                        base / 2.0,
                        base / 5.0
                    ),
                ));
            }
            Ok(n as u32)
        };
        let inner_every = divides(
            "sim.inner_rate",
            inner,
            plant_rate,
            "plant rate 1/sim.plant_dt",
        )?;
        let outer_every = divides(
            "sim.outer_rate",
            outer,
            plant_rate / f64::from(inner_every),
            "inner rate sim.inner_rate",
        )?;
        if self.output.decimation == 0 {
            return Err(cx.invalid(
                "output.decimation",
                0,
                "must be at least 1 (log every n-th plant step)",
            ));
        }
        // NOTE: at least two logged rows (t = 0 and one more), or there is
        // nothing to compute metrics over.
        let decimation = f64::from(self.output.decimation);
        let rows = duration / (dt * decimation);
        if rows > MAX_LOG_ROWS {
            return Err(cx.invalid(
                "sim.duration",
                format!("{duration} s"),
                format!(
                    "logs {rows:.3e} rows of at least {} bytes; at most {MAX_LOG_ROWS:e} fit the log: raise output.decimation",
                    8 * crate::channels::CORE_COUNT
                ),
            ));
        }
        if (duration / dt).round() < decimation {
            return Err(cx.invalid(
                "sim.duration",
                duration,
                format!(
                    "must be at least one logged step, sim.plant_dt x output.decimation = {} s",
                    dt * decimation
                ),
            ));
        }
        Ok(Timing {
            duration,
            plant_dt: dt,
            inner_every,
            outer_every,
            log_every: self.output.decimation,
        })
    }

    fn vehicle(&self, cx: &Ctx) -> Result<Params, ScenarioError> {
        let v = &self.vehicle;
        let mut p = match v.preset {
            VehiclePreset::Paper => Params::paper(),
            VehiclePreset::Os4 => Params::os4(),
        };
        macro_rules! set {
            ($($field:ident),*) => { $( if let Some(x) = v.$field { p.$field = x.into(); } )* };
        }
        set!(
            mass,
            gravity,
            arm_length,
            rotor_inertia,
            thrust_coefficient,
            torque_coefficient,
            rotor_speed_min,
            rotor_speed_max,
            motor_time_constant,
            drag_area,
            air_density,
            rotor_radius,
            ground_effect,
            ground_effect_max_gain
        );
        if let Some(i) = v.inertia {
            p.inertia = Vector3::from(i);
        }
        if let Some(c) = v.drag_coefficient {
            p.drag_coefficient = Vector3::from(c);
        }
        p.validate().map_err(|e| {
            let (field, value) = match e {
                quad_model::ParamError::NotFinite { field, value }
                | quad_model::ParamError::OutOfRange { field, value, .. }
                | quad_model::ParamError::Inconsistent { field, value, .. } => (field, value),
                _ => ("", f64::NAN),
            };
            cx.invalid(
                format!("vehicle.{}", toml_field(field)),
                value,
                e.to_string(),
            )
        })?;
        Ok(p)
    }

    fn controller_config(&self, cx: &Ctx, plant: &Params) -> Result<Config<f64>, ScenarioError> {
        let c = &self.controller;
        let mut config = match c.preset {
            ControllerPreset::Paper => Config::paper(),
            ControllerPreset::Tuned => Config::tuned(),
        };
        if let Some(f) = c.feedforward {
            config.feedforward = f;
        }
        if let Some(t) = c.tilt_max {
            config.tilt_max = t;
        }
        match (
            c.attitude_reference_derivative,
            c.attitude_reference_time_constant,
        ) {
            (Some(ReferenceDerivativeKind::Zero), Some(_)) => {
                return Err(cx.invalid(
                    "controller.attitude_reference_time_constant",
                    "",
                    "is only used with attitude_reference_derivative = \"filtered\"",
                ));
            }
            (Some(ReferenceDerivativeKind::Zero), None) => {
                config.attitude_reference_derivative = ReferenceDerivative::Zero;
            }
            (Some(ReferenceDerivativeKind::Filtered), tc) | (None, tc @ Some(_)) => {
                let time_constant = tc.unwrap_or(0.02);
                cx.non_negative("controller.attitude_reference_time_constant", time_constant)?;
                config.attitude_reference_derivative =
                    ReferenceDerivative::Filtered { time_constant };
            }
            (None, None) => {}
        }
        let g = &c.gains;
        for (name, spec, axis) in [
            ("roll", &g.roll, &mut config.gains.roll),
            ("pitch", &g.pitch, &mut config.gains.pitch),
            ("yaw", &g.yaw, &mut config.gains.yaw),
            ("z", &g.z, &mut config.gains.z),
            ("x", &g.x, &mut config.gains.x),
            ("y", &g.y, &mut config.gains.y),
        ] {
            let _ = name;
            if let Some(v) = spec.slope {
                axis.slope = v;
            }
            if let Some(v) = spec.linear {
                axis.linear = v;
            }
            if let Some(v) = spec.switching {
                axis.switching = v;
            }
        }
        let sw = &c.switching;
        for (key, spec, slot) in [
            (
                "controller.switching.attitude",
                &sw.attitude,
                &mut config.switching.attitude,
            ),
            (
                "controller.switching.altitude",
                &sw.altitude,
                &mut config.switching.altitude,
            ),
            (
                "controller.switching.position",
                &sw.position,
                &mut config.switching.position,
            ),
        ] {
            if let Some(spec) = spec {
                *slot = switching(cx, key, spec)?;
            }
        }
        let m = &c.model;
        let inertia = m
            .inertia
            .unwrap_or([plant.inertia.x, plant.inertia.y, plant.inertia.z]);
        config.model = ModelParams {
            mass: m.mass.unwrap_or(plant.mass),
            gravity: m.gravity.unwrap_or(plant.gravity),
            arm_length: m.arm_length.unwrap_or(plant.arm_length),
            ixx: inertia[0],
            iyy: inertia[1],
            izz: inertia[2],
            rotor_inertia: m.rotor_inertia.unwrap_or(plant.rotor_inertia),
            thrust_coefficient: m.thrust_coefficient.unwrap_or(plant.thrust_coefficient),
            torque_coefficient: m.torque_coefficient.unwrap_or(plant.torque_coefficient),
            rotor_speed_min: m.rotor_speed_min.unwrap_or(plant.rotor_speed_min),
            rotor_speed_max: m.rotor_speed_max.unwrap_or(plant.rotor_speed_max),
        };
        config.validate().map_err(|e| {
            use quad_smc::ConfigError as E;
            let (key, value) = match e {
                E::Model(m) => (
                    map_model_field(&format!("model.{}", m.field())),
                    match m {
                        quad_control::ModelError::CannotHover { max_thrust, .. } => {
                            format!("(max thrust {max_thrust:.3} N)")
                        }
                        _ => m.value().to_string(),
                    },
                ),
                E::NotPositive { field, value } | E::Negative { field, value } => {
                    (map_model_field(field), value.to_string())
                }
                E::OutOfRange { field, value, .. } => (map_model_field(field), value.to_string()),
                E::GainNotPositive { axis, gain, value }
                | E::GainTooLarge { axis, gain, value } => {
                    (format!("controller.gains.{axis}.{gain}"), value.to_string())
                }
                E::SuperTwistingNotAllowed { field } => {
                    (format!("controller.{field}"), "\"super_twisting\"".into())
                }
                _ => ("controller".into(), String::new()),
            };
            cx.invalid(key, value, e.to_string())
        })?;
        Ok(config)
    }

    fn initial_state(&self, cx: &Ctx, plant: &Params) -> Result<State, ScenarioError> {
        let i = &self.initial;
        let position = cx.finite3("initial.position", i.position)?;
        if position.z < 0.0 {
            return Err(cx.invalid(
                "initial.position[2]",
                position.z,
                "must be ≥ 0: the ground is z = 0 and z points up",
            ));
        }
        let velocity = cx.finite3("initial.velocity", i.velocity)?;
        let a = cx.finite3("initial.attitude", i.attitude)?;
        let body_rate = cx.finite3("initial.body_rate", i.body_rate)?;
        let mut state = State::at_rest(position).with_euler(a.x, a.y, a.z);
        state.velocity = velocity;
        state.body_rate = body_rate;
        if i.rotors == InitialRotors::Hover {
            let w = plant.hover_rotor_speed();
            state.rotor_speed = [w; 4];
        }
        Ok(state)
    }

    fn mission(&self, cx: &Ctx) -> Result<RunMission, ScenarioError> {
        let mut mission = RunMission::new();
        for (i, spec) in self.mission.iter().enumerate() {
            let key = |field: &str| format!("mission[{i}].{field}");
            check_keys(cx, i, spec)?;
            let req = |name: &str, v: Option<f64>| -> Result<f64, ScenarioError> {
                v.ok_or_else(|| {
                    cx.invalid(
                        key(name),
                        "missing",
                        format!("is required for a `{}` segment", kind_name(spec.kind)),
                    )
                })
            };
            let limits = || {
                let d = MotionLimits::<f64>::default();
                MotionLimits {
                    max_speed: spec.speed.unwrap_or(d.max_speed),
                    max_acceleration: spec.acceleration.unwrap_or(d.max_acceleration),
                    max_yaw_rate: spec.yaw_rate.unwrap_or(d.max_yaw_rate),
                }
            };
            let push =
                |mission: &mut RunMission, segment: Segment<f64>| -> Result<(), ScenarioError> {
                    mission.push(segment).map_err(|e| mission_error(cx, i, e))
                };
            match spec.kind {
                SegmentKind::Idle => push(
                    &mut mission,
                    Segment::Idle {
                        duration: req("duration", spec.duration)?,
                    },
                )?,
                SegmentKind::Hover => push(
                    &mut mission,
                    Segment::Hover {
                        duration: req("duration", spec.duration)?,
                    },
                )?,
                SegmentKind::Takeoff => {
                    let mut t = TakeOff::to(req("altitude", spec.altitude)?);
                    if let Some(v) = spec.climb_rate {
                        t.climb_rate = v;
                    }
                    if let Some(v) = spec.acceleration {
                        t.acceleration = v;
                    }
                    if let Some(v) = spec.max_lead {
                        t.max_lead = v;
                    }
                    if let Some(v) = spec.tolerance {
                        t.tolerance = v;
                    }
                    if let Some(v) = spec.settle_time {
                        t.settle_time = v;
                    }
                    push(&mut mission, Segment::TakeOff(t))?;
                }
                SegmentKind::Land => {
                    let mut l = Land::default();
                    macro_rules! set { ($($f:ident),*) => { $( if let Some(v) = spec.$f { l.$f = v; } )* }; }
                    set!(
                        descent_rate,
                        final_descent_rate,
                        final_height,
                        acceleration,
                        touchdown_height,
                        touchdown_speed,
                        touchdown_time
                    );
                    if let Some(v) = spec.max_lead {
                        l.max_lag = v;
                    }
                    push(&mut mission, Segment::Land(l))?;
                }
                SegmentKind::Waypoints => {
                    let points = spec.points.as_ref().ok_or_else(|| {
                        cx.invalid(
                            key("points"),
                            "missing",
                            "is required for a `waypoints` segment: [[x, y, z], ...] in m",
                        )
                    })?;
                    if points.is_empty() {
                        return Err(cx.invalid(
                            key("points"),
                            "[]",
                            "must list at least one [x, y, z] point",
                        ));
                    }
                    let yaws: Vec<Option<f64>> = match &spec.yaw {
                        None | Some(YawSpec::Policy(YawPolicyKind::Keep)) => {
                            vec![None; points.len()]
                        }
                        Some(YawSpec::Angle(a)) => vec![Some(*a); points.len()],
                        Some(YawSpec::List(l)) if l.len() == points.len() => {
                            l.iter().map(|a| Some(*a)).collect()
                        }
                        Some(YawSpec::List(l)) => {
                            return Err(cx.invalid(
                                key("yaw"),
                                format!("{} angles", l.len()),
                                format!(
                                    "must give one yaw per point ({} points), or one angle for all",
                                    points.len()
                                ),
                            ));
                        }
                        Some(YawSpec::Policy(YawPolicyKind::Velocity)) => {
                            return Err(cx.invalid(key("yaw"), "\"velocity\"", "is for trajectories; waypoints take an angle (rad), a list, or \"keep\""));
                        }
                    };
                    let dwell = spec.dwell.unwrap_or(0.0);
                    for (p, yaw) in points.iter().zip(yaws) {
                        push(
                            &mut mission,
                            Segment::GoTo {
                                waypoint: Waypoint { position: *p, yaw },
                                limits: limits(),
                                dwell,
                            },
                        )?;
                    }
                }
                SegmentKind::Trajectory => {
                    let shape = spec.shape.ok_or_else(|| {
                        cx.invalid(key("shape"), "missing", "is required for a `trajectory` segment: \"circle\", \"helix\" or \"lemniscate\"")
                    })?;
                    let centre = spec.centre.unwrap_or([0.0, 0.0]);
                    let altitude = req("altitude", spec.altitude)?;
                    let radius = req("radius", spec.radius)?;
                    let period = req("period", spec.period)?;
                    if !period.is_finite() || period == 0.0 {
                        return Err(cx.invalid(
                            key("period"),
                            period,
                            "must be a finite, non-zero time in s (negative turns clockwise)",
                        ));
                    }
                    let phase = spec.phase.unwrap_or(0.0);
                    let circle = Circle::with_period(centre, altitude, radius, period, phase);
                    let trajectory = match shape {
                        Shape::Circle => Trajectory::Circle(circle),
                        Shape::Helix => Trajectory::Helix(Helix {
                            circle,
                            climb_rate: req("climb_rate", spec.climb_rate)?,
                        }),
                        Shape::Lemniscate => Trajectory::Lemniscate(Lemniscate {
                            centre,
                            altitude,
                            half_width: radius,
                            angular_rate: core::f64::consts::TAU / period,
                            phase,
                        }),
                    };
                    let yaw = match &spec.yaw {
                        None | Some(YawSpec::Policy(YawPolicyKind::Keep)) => YawPolicy::Keep,
                        Some(YawSpec::Angle(a)) => YawPolicy::Fixed(*a),
                        Some(YawSpec::Policy(YawPolicyKind::Velocity)) => YawPolicy::FaceVelocity,
                        Some(YawSpec::List(_)) => {
                            return Err(cx.invalid(key("yaw"), "a list", "must be one angle (rad), \"velocity\" or \"keep\" for a trajectory"));
                        }
                    };
                    let duration = req("duration", spec.duration)?;
                    let ramp_time = spec.ramp_time.unwrap_or((duration / 4.0).min(2.0));
                    push(
                        &mut mission,
                        Segment::Trajectory {
                            trajectory,
                            yaw,
                            duration,
                            ramp_time,
                            approach: limits(),
                        },
                    )?;
                }
                SegmentKind::AttitudeStep => {
                    let attitude = spec.attitude.ok_or_else(|| {
                        cx.invalid(
                            key("attitude"),
                            "missing",
                            "is required for an `attitude_step` segment: [roll, pitch, yaw] in rad",
                        )
                    })?;
                    push(
                        &mut mission,
                        Segment::AttitudeStep {
                            attitude,
                            z: req("z", spec.z)?,
                            duration: req("duration", spec.duration)?,
                        },
                    )?;
                }
                SegmentKind::PositionStep => {
                    let position = spec.position.ok_or_else(|| {
                        cx.invalid(
                            key("position"),
                            "missing",
                            "is required for a `position_step` segment: [x, y, z] in m",
                        )
                    })?;
                    let yaw = match spec.yaw {
                        None => 0.0,
                        Some(YawSpec::Angle(a)) => a,
                        Some(_) => {
                            return Err(cx.invalid(
                                key("yaw"),
                                "not an angle",
                                "must be one angle in rad for a position step",
                            ));
                        }
                    };
                    push(
                        &mut mission,
                        Segment::PositionStep {
                            position,
                            yaw,
                            duration: req("duration", spec.duration)?,
                        },
                    )?;
                }
            }
        }
        Ok(mission)
    }

    fn wind_config(&self, cx: &Ctx) -> Result<WindConfig, ScenarioError> {
        let w = &self.wind;
        let mean = cx.finite3("wind.mean", w.mean)?;
        let mut gusts = Gusts::EMPTY;
        for (i, g) in w.gust.iter().enumerate() {
            let key = |f: &str| format!("wind.gust[{i}].{f}");
            cx.finite(&key("start"), g.start)?;
            cx.positive(&key("duration"), g.duration)?;
            let peak = cx.finite3(&key("peak"), g.peak)?;
            gusts
                .push(Gust {
                    start: g.start,
                    duration: g.duration,
                    peak,
                })
                .map_err(|e| cx.invalid(format!("wind.gust[{i}]"), "", e.to_string()))?;
        }
        let turbulence = match &w.dryden {
            None => None,
            Some(d) => Some(dryden(cx, d, &mean)?),
        };
        let config = WindConfig {
            mean,
            gusts,
            turbulence,
        };
        config
            .validate()
            .map_err(|e| cx.invalid("wind", "", e.to_string()))?;
        Ok(config)
    }

    fn sensor_config(&self, cx: &Ctx) -> Result<SensorConfig, ScenarioError> {
        let n = &self.noise;
        let channel = |name: &str, c: &ChannelNoise| -> Result<Noise, ScenarioError> {
            let sigma = cx.finite3(&format!("noise.{name}.sigma"), c.sigma)?;
            for (i, s) in c.sigma.iter().enumerate() {
                cx.non_negative(&format!("noise.{name}.sigma[{i}]"), *s)?;
            }
            Ok(Noise {
                sigma,
                bias: cx.finite3(&format!("noise.{name}.bias"), c.bias)?,
            })
        };
        Ok(SensorConfig {
            position: channel("position", &n.position)?,
            velocity: channel("velocity", &n.velocity)?,
            attitude: channel("attitude", &n.attitude)?,
            body_rate: channel("body_rate", &n.body_rate)?,
        })
    }

    fn disturbances(&self, cx: &Ctx) -> Result<Vec<Disturbance>, ScenarioError> {
        self.disturbance
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let key = |f: &str| format!("disturbance[{i}].{f}");
                cx.finite(&key("start"), d.start)?;
                cx.finite(&key("end"), d.end)?;
                if d.end <= d.start {
                    return Err(cx.invalid(
                        key("end"),
                        d.end,
                        format!("must be after disturbance[{i}].start = {} s", d.start),
                    ));
                }
                Ok(Disturbance {
                    start: d.start,
                    end: d.end,
                    force: cx.finite3(&key("force"), d.force)?,
                    torque: cx.finite3(&key("torque"), d.torque)?,
                })
            })
            .collect()
    }

    fn divergence_limits(&self, cx: &Ctx) -> Result<DivergenceLimits, ScenarioError> {
        let l = &self.limits;
        let mut limits = DivergenceLimits::default();
        if let Some(v) = l.max_tilt {
            limits.max_tilt = cx.positive("limits.max_tilt", v)?;
        }
        if let Some(v) = l.max_position_error {
            limits.max_position_error = cx.positive("limits.max_position_error", v)?;
        }
        if let Some(v) = l.max_speed {
            limits.max_speed = cx.positive("limits.max_speed", v)?;
        }
        if let Some(v) = l.max_body_rate {
            limits.max_body_rate = cx.positive("limits.max_body_rate", v)?;
        }
        Ok(limits)
    }

    fn pass_criteria(&self, cx: &Ctx) -> Result<PassCriteria, ScenarioError> {
        let p = &self.pass;
        let opt = |key: &str, v: Option<f64>| v.map(|v| cx.positive(key, v)).transpose();
        Ok(PassCriteria {
            after: cx.non_negative("pass.after", p.after)?,
            max_position_error: opt("pass.max_position_error", p.max_position_error)?,
            max_altitude_error: opt("pass.max_altitude_error", p.max_altitude_error)?,
            max_attitude_error: opt("pass.max_attitude_error", p.max_attitude_error)?,
            max_tilt: opt("pass.max_tilt", p.max_tilt)?,
            landed: p.landed.unwrap_or(false),
        })
    }

    fn output_plan(
        &self,
        cx: &Ctx,
        controller: &ControllerConfig,
    ) -> Result<OutputPlan, ScenarioError> {
        let o = &self.output;
        let layout = Layout::new(controller.telemetry_channels());
        let columns = match &o.channels {
            None => layout.file_order().collect(),
            Some(names) => {
                let mut cols = vec![crate::channels::T];
                for (i, name) in names.iter().enumerate() {
                    let index = layout.index_of(name).ok_or_else(|| {
                        let all: Vec<String> =
                            layout.names().into_iter().map(str::to_string).collect();
                        let hint = super::parse::nearest(name, &all)
                            .map(|n| format!("did you mean `{n}`? "))
                            .unwrap_or_default();
                        cx.invalid(
                            format!("output.channels[{i}]"),
                            format!("{name:?}"),
                            format!("is not a channel; {hint}channels: {}", all.join(", ")),
                        )
                    })?;
                    if !cols.contains(&index) {
                        cols.push(index);
                    }
                }
                cols
            }
        };
        let mcap_rate = cx.positive("output.mcap_rate", o.mcap_rate)?;
        let log_rate = 1.0 / (self.sim.plant_dt * f64::from(o.decimation.max(1)));
        let mcap_decimation = (log_rate / mcap_rate).round().max(1.0) as usize;
        let formats = Formats::NONE
            .with(Format::Csv, o.csv)
            .with(Format::Mcap, o.mcap)
            .with(Format::Summary, o.summary);
        Ok(OutputPlan {
            mcap_decimation,
            formats,
            columns,
            metrics_from: cx.non_negative("output.metrics_from", o.metrics_from)?,
        })
    }
}

fn map_model_field(field: &str) -> String {
    let f = match field {
        "model.ixx" => "model.inertia[0]".to_string(),
        "model.iyy" => "model.inertia[1]".to_string(),
        "model.izz" => "model.inertia[2]".to_string(),
        f => f.to_string(),
    };
    format!("controller.{f}")
}

fn switching(cx: &Ctx, key: &str, spec: &SwitchingSpec) -> Result<Switching<f64>, ScenarioError> {
    let layer = || -> Result<f64, ScenarioError> {
        let v = spec.boundary_layer.ok_or_else(|| {
            cx.invalid(
                format!("{key}.boundary_layer"),
                "missing",
                "is required for \"sat\" and \"tanh\" (in the unit of s, > 0)",
            )
        })?;
        cx.positive(&format!("{key}.boundary_layer"), v)
    };
    let extra = |name: &str, present: bool| -> Result<(), ScenarioError> {
        if present {
            Err(cx.invalid(
                format!("{key}.{name}"),
                "",
                format!("does not apply to kind = \"{}\"", switching_name(spec.kind)),
            ))
        } else {
            Ok(())
        }
    };
    Ok(match spec.kind {
        SwitchingKind::Sign => {
            extra("boundary_layer", spec.boundary_layer.is_some())?;
            extra("alpha", spec.alpha.is_some())?;
            extra("beta", spec.beta.is_some())?;
            Switching::Sign
        }
        SwitchingKind::Sat | SwitchingKind::Tanh => {
            extra("alpha", spec.alpha.is_some())?;
            extra("beta", spec.beta.is_some())?;
            let boundary_layer = layer()?;
            if spec.kind == SwitchingKind::Sat {
                Switching::Saturation { boundary_layer }
            } else {
                Switching::Tanh { boundary_layer }
            }
        }
        SwitchingKind::SuperTwisting => {
            extra("boundary_layer", spec.boundary_layer.is_some())?;
            let get = |name: &str, v: Option<f64>| {
                v.ok_or_else(|| {
                    cx.invalid(
                        format!("{key}.{name}"),
                        "missing",
                        "is required for \"super_twisting\" (> 0)",
                    )
                })
                .and_then(|v| cx.positive(&format!("{key}.{name}"), v))
            };
            Switching::SuperTwisting {
                alpha: get("alpha", spec.alpha)?,
                beta: get("beta", spec.beta)?,
            }
        }
    })
}

fn switching_name(kind: SwitchingKind) -> &'static str {
    match kind {
        SwitchingKind::Sign => "sign",
        SwitchingKind::Sat => "sat",
        SwitchingKind::Tanh => "tanh",
        SwitchingKind::SuperTwisting => "super_twisting",
    }
}

fn dryden(cx: &Ctx, d: &DrydenSpec, mean: &Vector3<f64>) -> Result<DrydenConfig, ScenarioError> {
    let airspeed = match d.airspeed {
        Some(v) => cx.positive("wind.dryden.airspeed", v)?,
        None => DrydenConfig::hover_airspeed(mean),
    };
    let explicit = d.sigma.is_some() || d.length_scale.is_some();
    let model = d.wind_speed_20ft.is_some() || d.altitude.is_some();
    match (explicit, model) {
        (true, true) => Err(cx.invalid(
            "wind.dryden",
            "both forms",
            "give either sigma and length_scale, or wind_speed_20ft and altitude (MIL-F-8785C), not both",
        )),
        (true, false) => {
            let sigma = d.sigma.ok_or_else(|| cx.invalid("wind.dryden.sigma", "missing", "is required with length_scale: [σx, σy, σz] in m/s"))?;
            let length = d.length_scale.ok_or_else(|| cx.invalid("wind.dryden.length_scale", "missing", "is required with sigma: [Lx, Ly, Lz] in m"))?;
            for i in 0..3 {
                cx.non_negative(&format!("wind.dryden.sigma[{i}]"), sigma[i])?;
                cx.positive(&format!("wind.dryden.length_scale[{i}]"), length[i])?;
            }
            Ok(DrydenConfig { sigma: Vector3::from(sigma), length_scale: Vector3::from(length), airspeed })
        }
        (false, true) => {
            let w20 = d.wind_speed_20ft.ok_or_else(|| cx.invalid("wind.dryden.wind_speed_20ft", "missing", "is required with altitude (m/s, ≥ 0)"))?;
            let h = d.altitude.ok_or_else(|| cx.invalid("wind.dryden.altitude", "missing", "is required with wind_speed_20ft (m)"))?;
            cx.non_negative("wind.dryden.wind_speed_20ft", w20)?;
            cx.finite("wind.dryden.altitude", h)?;
            DrydenConfig::low_altitude(w20, h, airspeed).map_err(|e| cx.invalid("wind.dryden", "", e.to_string()))
        }
        (false, false) => Err(cx.invalid(
            "wind.dryden",
            "{}",
            "needs sigma and length_scale, or wind_speed_20ft and altitude (MIL-F-8785C low-altitude model)",
        )),
    }
}

fn kind_name(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Idle => "idle",
        SegmentKind::Takeoff => "takeoff",
        SegmentKind::Hover => "hover",
        SegmentKind::Waypoints => "waypoints",
        SegmentKind::Trajectory => "trajectory",
        SegmentKind::AttitudeStep => "attitude_step",
        SegmentKind::PositionStep => "position_step",
        SegmentKind::Land => "land",
    }
}

/// The keys each kind of segment accepts (besides `type`).
fn allowed_keys(kind: SegmentKind) -> &'static [&'static str] {
    match kind {
        SegmentKind::Idle | SegmentKind::Hover => &["duration"],
        SegmentKind::Takeoff => &[
            "altitude",
            "climb_rate",
            "acceleration",
            "max_lead",
            "tolerance",
            "settle_time",
        ],
        SegmentKind::Land => &[
            "descent_rate",
            "final_descent_rate",
            "final_height",
            "acceleration",
            "max_lead",
            "touchdown_height",
            "touchdown_speed",
            "touchdown_time",
        ],
        SegmentKind::Waypoints => &[
            "points",
            "yaw",
            "speed",
            "acceleration",
            "yaw_rate",
            "dwell",
        ],
        SegmentKind::Trajectory => &[
            "shape",
            "centre",
            "altitude",
            "radius",
            "period",
            "phase",
            "climb_rate",
            "duration",
            "ramp_time",
            "yaw",
            "speed",
            "acceleration",
            "yaw_rate",
        ],
        SegmentKind::AttitudeStep => &["attitude", "z", "duration"],
        SegmentKind::PositionStep => &["position", "yaw", "duration"],
    }
}

/// Rejects keys that do not belong to the segment's kind.
fn check_keys(cx: &Ctx, i: usize, s: &SegmentSpec) -> Result<(), ScenarioError> {
    let present: [(&str, bool); 28] = [
        ("duration", s.duration.is_some()),
        ("altitude", s.altitude.is_some()),
        ("climb_rate", s.climb_rate.is_some()),
        ("acceleration", s.acceleration.is_some()),
        ("max_lead", s.max_lead.is_some()),
        ("tolerance", s.tolerance.is_some()),
        ("settle_time", s.settle_time.is_some()),
        ("descent_rate", s.descent_rate.is_some()),
        ("final_descent_rate", s.final_descent_rate.is_some()),
        ("final_height", s.final_height.is_some()),
        ("touchdown_height", s.touchdown_height.is_some()),
        ("touchdown_speed", s.touchdown_speed.is_some()),
        ("touchdown_time", s.touchdown_time.is_some()),
        ("points", s.points.is_some()),
        ("yaw", s.yaw.is_some()),
        ("speed", s.speed.is_some()),
        ("yaw_rate", s.yaw_rate.is_some()),
        ("dwell", s.dwell.is_some()),
        ("shape", s.shape.is_some()),
        ("centre", s.centre.is_some()),
        ("radius", s.radius.is_some()),
        ("period", s.period.is_some()),
        ("phase", s.phase.is_some()),
        ("ramp_time", s.ramp_time.is_some()),
        ("attitude", s.attitude.is_some()),
        ("z", s.z.is_some()),
        ("position", s.position.is_some()),
        ("type", true),
    ];
    let allowed = allowed_keys(s.kind);
    for (name, set) in present {
        if set && name != "type" && !allowed.contains(&name) {
            return Err(cx.invalid(
                format!("mission[{i}].{name}"),
                "",
                format!(
                    "does not apply to a `{}` segment; its keys are: type, {}",
                    kind_name(s.kind),
                    allowed.join(", ")
                ),
            ));
        }
    }
    if s.kind == SegmentKind::Trajectory && s.climb_rate.is_some() && s.shape != Some(Shape::Helix)
    {
        return Err(cx.invalid(
            format!("mission[{i}].climb_rate"),
            "",
            "applies to shape = \"helix\" only",
        ));
    }
    Ok(())
}

fn mission_error(cx: &Ctx, i: usize, e: MissionError) -> ScenarioError {
    match e {
        MissionError::Full { capacity } => cx.invalid(
            format!("mission[{i}]"),
            "",
            format!("the mission is full: at most {capacity} segments (a waypoint counts as one); MISSION_CAPACITY = {MISSION_CAPACITY}"),
        ),
        MissionError::InvalidParameter { field, value, requirement } => {
            let name = field.rsplit('.').next().unwrap_or(field);
            let name = match name {
                "max_speed" => "speed",
                "max_acceleration" => "acceleration",
                "max_yaw_rate" => "yaw_rate",
                "angular_rate" => "period",
                "half_width" => "radius",
                "max_lag" => "max_lead",
                n if n.starts_with("position[") && field.starts_with("Waypoint") => "points",
                n => n,
            };
            cx.invalid(format!("mission[{i}].{name}"), value, requirement)
        }
        other => cx.invalid(format!("mission[{i}]"), "", other.to_string()),
    }
}
