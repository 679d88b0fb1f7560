//! `[[mission]]` to quad-guidance's [`Mission`](quad_guidance::Mission):
//! one conversion per segment kind; quad-guidance's own validation comes
//! back under the segment's TOML keys.

use quad_guidance::{
    Circle, Helix, Land, Lemniscate, MissionError, MotionLimits, Segment, TakeOff, Trajectory,
    Waypoint, YawPolicy,
};

use super::check::Context;
use crate::error::ScenarioError;
use crate::schema::{
    LandSpec, SegmentSpec, Shape, TakeoffSpec, TrajectorySpec, WaypointsSpec, YawPolicyKind,
    YawSpec,
};
use quad_sim::setup::{MISSION_CAPACITY, RunMission};

/// The mission, segment by segment (a waypoints segment is one guidance
/// segment per point), and for each guidance segment the index of the
/// `[[mission]]` entry it comes from.
pub(super) fn mission(
    cx: &Context,
    segments: &[SegmentSpec],
) -> Result<(RunMission, Vec<usize>), ScenarioError> {
    let mut mission = RunMission::new();
    let mut entries = Vec::new();
    for (i, spec) in segments.iter().enumerate() {
        above_ground(cx, i, spec)?;
        let mut push = |mission: &mut RunMission, segment: Segment<f64>| {
            entries.push(i);
            mission.push(segment).map_err(|e| mission_error(cx, i, e))
        };
        match spec {
            SegmentSpec::Idle(s) => push(
                &mut mission,
                Segment::Idle {
                    duration: s.duration,
                },
            )?,
            SegmentSpec::Hover(s) => push(
                &mut mission,
                Segment::Hover {
                    duration: s.duration,
                },
            )?,
            SegmentSpec::Takeoff(s) => push(&mut mission, Segment::TakeOff(takeoff(s)))?,
            SegmentSpec::Land(s) => push(&mut mission, Segment::Land(land(s)))?,
            SegmentSpec::Waypoints(s) => {
                for segment in waypoints(cx, i, s)? {
                    push(&mut mission, segment)?;
                }
            }
            SegmentSpec::Trajectory(s) => push(&mut mission, trajectory(cx, i, s)?)?,
            SegmentSpec::AttitudeStep(s) => push(
                &mut mission,
                Segment::AttitudeStep {
                    attitude: s.attitude,
                    z: s.z,
                    duration: s.duration,
                },
            )?,
            SegmentSpec::PositionStep(s) => push(
                &mut mission,
                Segment::PositionStep {
                    position: s.position,
                    yaw: s.yaw.unwrap_or(0.0),
                    duration: s.duration,
                },
            )?,
        }
    }
    Ok((mission, entries))
}

/// Every height a segment references is at or above the ground (z = 0, z
/// up), as `initial.position` must be: a reference below it flies the
/// vehicle into the ground. (A value that is not finite is quad-guidance's
/// to refuse.)
fn above_ground(cx: &Context, i: usize, spec: &SegmentSpec) -> Result<(), ScenarioError> {
    let heights: Vec<(String, f64)> = match spec {
        SegmentSpec::Takeoff(s) => vec![("altitude".into(), s.altitude)],
        SegmentSpec::Waypoints(s) => s
            .points
            .iter()
            .enumerate()
            .map(|(j, p)| (format!("points[{j}][2]"), p[2]))
            .collect(),
        SegmentSpec::Trajectory(s) => vec![("altitude".into(), s.altitude)],
        SegmentSpec::AttitudeStep(s) => vec![("z".into(), s.z)],
        SegmentSpec::PositionStep(s) => vec![("position[2]".into(), s.position[2])],
        SegmentSpec::Idle(_) | SegmentSpec::Hover(_) | SegmentSpec::Land(_) => Vec::new(),
    };
    match heights.into_iter().find(|(_, z)| *z < 0.0) {
        Some((field, z)) => Err(cx.invalid(
            format!("mission[{i}].{field}"),
            z,
            "must be ≥ 0 m: the ground is z = 0 and z points up (a reference below it flies the vehicle into the ground)",
        )),
        None => Ok(()),
    }
}

fn takeoff(s: &TakeoffSpec) -> TakeOff<f64> {
    let mut t = TakeOff::to(s.altitude);
    macro_rules! set { ($($f:ident),*) => { $( if let Some(v) = s.$f { t.$f = v; } )* }; }
    set!(climb_rate, acceleration, max_lead, tolerance, settle_time);
    t
}

fn land(s: &LandSpec) -> Land<f64> {
    let mut l = Land::default();
    macro_rules! set { ($($f:ident),*) => { $( if let Some(v) = s.$f { l.$f = v; } )* }; }
    set!(
        descent_rate,
        final_descent_rate,
        final_height,
        acceleration,
        max_lead,
        touchdown_height,
        touchdown_speed,
        touchdown_time
    );
    l
}

fn limits(
    speed: Option<f64>,
    acceleration: Option<f64>,
    yaw_rate: Option<f64>,
) -> MotionLimits<f64> {
    let d = MotionLimits::<f64>::default();
    MotionLimits {
        speed: speed.unwrap_or(d.speed),
        acceleration: acceleration.unwrap_or(d.acceleration),
        yaw_rate: yaw_rate.unwrap_or(d.yaw_rate),
    }
}

fn waypoints(
    cx: &Context,
    i: usize,
    s: &WaypointsSpec,
) -> Result<Vec<Segment<f64>>, ScenarioError> {
    let key = |field: &str| format!("mission[{i}].{field}");
    if s.points.is_empty() {
        return Err(cx.invalid(
            key("points"),
            "[]",
            "must list at least one [x, y, z] point",
        ));
    }
    let n = s.points.len();
    let yaws: Vec<Option<f64>> = match &s.yaw {
        None | Some(YawSpec::Policy(YawPolicyKind::Keep)) => vec![None; n],
        Some(YawSpec::Angle(a)) => vec![Some(*a); n],
        Some(YawSpec::List(l)) if l.len() == n => l.iter().map(|a| Some(*a)).collect(),
        Some(YawSpec::List(l)) => {
            return Err(cx.invalid(
                key("yaw"),
                format!("{} angles", l.len()),
                format!("must give one yaw per point ({n} points), or one angle for all"),
            ));
        }
        Some(YawSpec::Policy(YawPolicyKind::Velocity)) => {
            return Err(cx.invalid(
                key("yaw"),
                "\"velocity\"",
                "is for trajectories; waypoints take an angle (rad), a list, or \"keep\"",
            ));
        }
    };
    let dwell = s.dwell.unwrap_or(0.0);
    Ok(s.points
        .iter()
        .zip(yaws)
        .map(|(p, yaw)| Segment::GoTo {
            waypoint: Waypoint { position: *p, yaw },
            limits: limits(s.speed, s.acceleration, s.yaw_rate),
            dwell,
        })
        .collect())
}

fn trajectory(cx: &Context, i: usize, s: &TrajectorySpec) -> Result<Segment<f64>, ScenarioError> {
    let key = |field: &str| format!("mission[{i}].{field}");
    // NOTE: 2π / period must be finite too: a period of 1e-308 s gave an
    // infinite angular rate, refused under a key the file does not have.
    if !s.period.is_finite()
        || !(core::f64::consts::TAU / s.period).is_finite()
        || s.period.abs() < 1e-3
    {
        return Err(cx.invalid(
            key("period"),
            s.period,
            "must be a finite, non-zero time of at least 0.001 s in magnitude (negative turns clockwise)",
        ));
    }
    let centre = s.centre.unwrap_or([0.0, 0.0]);
    let phase = s.phase.unwrap_or(0.0);
    let circle = Circle::with_period(centre, s.altitude, s.radius, s.period, phase);
    let trajectory = match (s.shape, s.climb_rate) {
        (Shape::Circle, None) => Trajectory::Circle(circle),
        (Shape::Helix, Some(climb_rate)) => Trajectory::Helix(Helix { circle, climb_rate }),
        (Shape::Helix, None) => {
            return Err(cx.missing(key("climb_rate"), "is required for shape = \"helix\" (m/s)"));
        }
        (Shape::Lemniscate, None) => Trajectory::Lemniscate(Lemniscate {
            centre,
            altitude: s.altitude,
            half_width: s.radius,
            angular_rate: core::f64::consts::TAU / s.period,
            phase,
        }),
        (Shape::Circle | Shape::Lemniscate, Some(_)) => {
            return Err(cx.invalid(key("climb_rate"), "", "applies to shape = \"helix\" only"));
        }
    };
    let yaw = match &s.yaw {
        None | Some(YawSpec::Policy(YawPolicyKind::Keep)) => YawPolicy::Keep,
        Some(YawSpec::Angle(a)) => YawPolicy::Fixed(*a),
        Some(YawSpec::Policy(YawPolicyKind::Velocity)) => YawPolicy::FaceVelocity,
        Some(YawSpec::List(_)) => {
            return Err(cx.invalid(
                key("yaw"),
                "a list",
                "must be one angle (rad), \"velocity\" or \"keep\" for a trajectory",
            ));
        }
    };
    Ok(Segment::Trajectory {
        trajectory,
        yaw,
        duration: s.duration,
        ramp_time: s.ramp_time.unwrap_or((s.duration / 4.0).min(2.0)),
        approach: limits(s.speed, s.acceleration, s.yaw_rate),
    })
}

/// quad-guidance's refusal of segment `i`, under the segment's TOML key.
fn mission_error(cx: &Context, i: usize, e: MissionError) -> ScenarioError {
    match e {
        MissionError::Full { capacity } => cx.invalid(
            format!("mission[{i}]"),
            "",
            format!(
                "the mission is full: at most {capacity} segments (a waypoint counts as one); MISSION_CAPACITY = {MISSION_CAPACITY}"
            ),
        ),
        MissionError::InvalidParameter {
            field,
            value,
            requirement,
        } => {
            // quad-guidance's fields have the segment's key names
            // (`Trajectory.approach.speed` is `speed`), but where one key
            // stands for several fields: a waypoint's position is one of
            // `points`, a lemniscate's half width is `radius`.
            cx.invalid(toml_key(i, field), value, toml_names(i, requirement))
        }
        other => cx.invalid(format!("mission[{i}]"), "", toml_names(i, &other.to_string())),
    }
}

/// quad-guidance's field `field` (`Land.descent_rate`,
/// `Trajectory.approach.speed`) as the TOML key of segment `i`.
fn toml_key(i: usize, field: &str) -> String {
    // quad-guidance's fields have the segment's key names
    // (`Trajectory.approach.speed` is `speed`), but where one key
    // stands for several fields: a waypoint's position is one of
    // `points`, a lemniscate's half width is `radius`, a trajectory's
    // angular rate is 2π over its `period`.
    let name = field.rsplit('.').next().unwrap_or(field);
    let name = match name {
        "half_width" => "radius",
        "angular_rate" => "period",
        n if n.starts_with("position[") && field.starts_with("Waypoint") => "points",
        n => n,
    };
    format!("mission[{i}].{name}")
}

/// `text` with every backticked quad-guidance field (`` `Land.descent_rate` ``,
/// a Rust type's name and a field) said as segment `i`'s TOML key.
fn toml_names(i: usize, text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for (k, part) in text.split('`').enumerate() {
        if k > 0 {
            out.push('`');
        }
        let is_field =
            k % 2 == 1 && part.starts_with(|c: char| c.is_ascii_uppercase()) && part.contains('.');
        if is_field {
            out.push_str(&toml_key(i, part));
        } else {
            out.push_str(part);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    //! Each kind's values are checked, under the segment's keys.

    use super::super::testing::{accepted, plan_mission, refused_mission};

    #[test]
    fn timed_segments_need_a_positive_duration() {
        for kind in ["idle", "hover"] {
            refused_mission(
                &format!("type = \"{kind}\"\nduration = 0.0"),
                "mission[0].duration",
                "positive",
            );
        }
        refused_mission(
            "type = \"attitude_step\"\nattitude = [0.1, 0.0, 0.0]\nz = 1.0\nduration = -1.0",
            "mission[0].duration",
            "positive",
        );
        refused_mission(
            "type = \"position_step\"\nposition = [1.0, 0.0, 1.0]\nduration = 0.0",
            "mission[0].duration",
            "positive",
        );
        refused_mission(
            "type = \"position_step\"\nposition = [nan, 0.0, 1.0]\nduration = 1.0",
            "mission[0].position[0]",
            "finite",
        );
    }

    #[test]
    fn every_reference_height_below_the_ground_is_refused_by_key() {
        for (segment, key) in [
            ("type = \"takeoff\"\naltitude = -3.0", "mission[0].altitude"),
            (
                "type = \"waypoints\"\npoints = [[0.0, 0.0, 1.0], [1.0, 0.0, -0.5]]",
                "mission[0].points[1][2]",
            ),
            (
                "type = \"trajectory\"\nshape = \"circle\"\naltitude = -1.0\nradius = 1.0\nperiod = 8.0\nduration = 8.0",
                "mission[0].altitude",
            ),
            (
                "type = \"position_step\"\nposition = [0.0, 0.0, -2.0]\nduration = 1.0",
                "mission[0].position[2]",
            ),
        ] {
            refused_mission(segment, key, "the ground is z = 0");
        }
    }

    #[test]
    fn takeoff_and_landing_parameters_are_checked() {
        refused_mission(
            "type = \"takeoff\"\naltitude = nan",
            "mission[0].altitude",
            "finite",
        );
        for key in ["climb_rate", "acceleration", "max_lead", "tolerance"] {
            refused_mission(
                &format!("type = \"takeoff\"\naltitude = 1.0\n{key} = 0.0"),
                &format!("mission[0].{key}"),
                "positive",
            );
        }
        refused_mission(
            "type = \"takeoff\"\naltitude = 1.0\nsettle_time = -1.0",
            "mission[0].settle_time",
            "",
        );
        for key in [
            "descent_rate",
            "acceleration",
            "max_lead",
            "touchdown_speed",
        ] {
            refused_mission(
                &format!("type = \"land\"\n{key} = 0.0"),
                &format!("mission[0].{key}"),
                "positive",
            );
        }
        refused_mission(
            "type = \"land\"\ndescent_rate = 0.3\nfinal_descent_rate = 0.5",
            "mission[0].final_descent_rate",
            "at most",
        );
        for key in ["final_height", "touchdown_height", "touchdown_time"] {
            refused_mission(
                &format!("type = \"land\"\n{key} = -1.0"),
                &format!("mission[0].{key}"),
                "",
            );
        }
    }

    #[test]
    fn waypoints_and_their_yaws() {
        let m = plan_mission(
            "type = \"waypoints\"\npoints = [[1.0, 0.0, 1.0], [1.0, 1.0, 1.0]]\nyaw = [0.0, 1.0]",
        );
        assert_eq!(m.len(), 2);
        refused_mission(
            "type = \"waypoints\"\npoints = []",
            "mission[0].points",
            "at least one",
        );
        refused_mission(
            "type = \"waypoints\"\npoints = [[1.0, 0.0, 1.0], [1.0, 1.0, 1.0]]\nyaw = [0.0]",
            "mission[0].yaw",
            "one yaw per point",
        );
        refused_mission(
            "type = \"waypoints\"\npoints = [[1.0, 0.0, 1.0]]\nyaw = \"velocity\"",
            "mission[0].yaw",
            "is for trajectories",
        );
        refused_mission(
            "type = \"waypoints\"\npoints = [[1.0, inf, 1.0]]",
            "mission[0].points",
            "finite",
        );
        for key in ["speed", "acceleration", "yaw_rate"] {
            refused_mission(
                &format!("type = \"waypoints\"\npoints = [[1.0, 0.0, 1.0]]\n{key} = 0.0"),
                &format!("mission[0].{key}"),
                "positive",
            );
        }
        refused_mission(
            "type = \"waypoints\"\npoints = [[1.0, 0.0, 1.0]]\ndwell = -1.0",
            "mission[0].dwell",
            "",
        );
    }

    #[test]
    fn trajectories_by_shape() {
        let t = |extra: &str| {
            format!(
                "type = \"trajectory\"\nshape = \"circle\"\naltitude = 1.0\nradius = 1.0\nperiod = 8.0\nduration = 8.0\n{extra}"
            )
        };
        accepted(&[]);
        assert_eq!(plan_mission(&t("yaw = \"velocity\"")).len(), 1);
        refused_mission(
            &t("period = 0.0").replace("period = 8.0\n", ""),
            "mission[0].period",
            "non-zero",
        );
        refused_mission(&t("climb_rate = 0.1"), "mission[0].climb_rate", "helix");
        refused_mission(
            &t("").replace("\"circle\"", "\"helix\""),
            "mission[0].climb_rate",
            "required for shape = \"helix\"",
        );
        assert_eq!(
            plan_mission(&t("climb_rate = 0.1").replace("\"circle\"", "\"helix\"")).len(),
            1
        );
        refused_mission(&t("yaw = [0.0, 1.0]"), "mission[0].yaw", "one angle");
        refused_mission(
            &t("").replace("radius = 1.0", "radius = 0.0"),
            "mission[0].radius",
            "positive",
        );
        refused_mission(&t("ramp_time = 5.0"), "mission[0].ramp_time", "half");
        refused_mission(&t("speed = -1.0"), "mission[0].speed", "positive");
        refused_mission(
            &t("").replace("duration = 8.0", "duration = 0.0"),
            "mission[0].duration",
            "positive",
        );
    }

    /// Issue 28, item 17: every refusal of a segment's values is under a
    /// key of that segment, in its TOML names: never quad-guidance's field
    /// (`Land.descent_rate`, `mission[0].angular_rate`), whatever the
    /// value.
    #[test]
    fn every_refusal_names_a_key_of_the_segment_never_a_rust_field() {
        let segments: [(&str, &[&str]); 5] = [
            (
                "type = \"takeoff\"\naltitude = 1.0",
                &[
                    "altitude",
                    "climb_rate",
                    "acceleration",
                    "max_lead",
                    "tolerance",
                    "settle_time",
                ],
            ),
            (
                "type = \"land\"",
                &[
                    "descent_rate",
                    "final_descent_rate",
                    "final_height",
                    "acceleration",
                    "max_lead",
                    "touchdown_height",
                    "touchdown_speed",
                    "touchdown_time",
                ],
            ),
            (
                "type = \"waypoints\"\npoints = [[1.0, 0.0, 1.0]]",
                &["speed", "acceleration", "yaw_rate", "dwell", "yaw"],
            ),
            (
                "type = \"trajectory\"\nshape = \"circle\"\naltitude = 1.0\nradius = 1.0\nperiod = 8.0\nduration = 8.0",
                &[
                    "altitude",
                    "radius",
                    "period",
                    "duration",
                    "ramp_time",
                    "phase",
                    "speed",
                    "acceleration",
                    "yaw_rate",
                    "yaw",
                ],
            ),
            (
                "type = \"trajectory\"\nshape = \"lemniscate\"\naltitude = 1.0\nradius = 1.0\nperiod = 8.0\nduration = 8.0",
                &["radius", "period", "ramp_time"],
            ),
        ];
        let rust_name = |text: &str| {
            text.split('`')
                .skip(1)
                .step_by(2)
                .find(|w| w.starts_with(|c: char| c.is_ascii_uppercase()) && w.contains('.'))
                .map(str::to_string)
        };
        let mut refused = 0;
        for (segment, keys) in segments {
            for key in keys {
                for value in ["0.0", "-1.0", "1e-308", "-1e-308", "1e308", "nan", "inf"] {
                    let text = format!(
                        "name = \"m\"\n[[mission]]\n{}\n{key} = {value}\n",
                        segment
                            .lines()
                            .filter(|l| !l.starts_with(&format!("{key} ")))
                            .collect::<Vec<_>>()
                            .join("\n")
                    );
                    let Err(e) = crate::parse(&text, "m.toml", &[]).and_then(|s| s.plan("m.toml"))
                    else {
                        continue;
                    };
                    refused += 1;
                    let message = e.to_string();
                    let k = e.key().unwrap_or("");
                    let field = k.strip_prefix("mission[0].").unwrap_or(k);
                    let field = field.split('[').next().unwrap_or(field);
                    assert!(
                        keys.contains(&field) || text.contains(&format!("\n{field} = ")),
                        "{key} = {value}: refused under `{k}`, not a key of the segment: {message}"
                    );
                    assert_eq!(rust_name(&message), None, "{key} = {value}: {message}");
                    assert!(!message.contains("00000000000000000000"), "{message}");
                }
            }
        }
        assert!(refused > 50, "{refused} refusals");
    }

    #[test]
    fn a_mission_has_at_most_its_capacity() {
        let points: Vec<String> = (0..=super::MISSION_CAPACITY)
            .map(|k| format!("[{k}.0, 0.0, 1.0]"))
            .collect();
        refused_mission(
            &format!("type = \"waypoints\"\npoints = [{}]", points.join(", ")),
            "mission[0]",
            "the mission is full",
        );
    }

    #[test]
    fn the_segment_channel_counts_mission_entries_not_waypoint_legs() {
        // Issue "The first hour": 4 entries were logged as segments 0-6,
        // one per waypoint, though `segment` is documented as the entry.
        let text = "name = \"m\"\n[sim]\nduration = 40.0\n\
                    [[mission]]\ntype = \"takeoff\"\naltitude = 1.0\n\
                    [[mission]]\ntype = \"waypoints\"\npoints = [[1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]]\n\
                    [[mission]]\ntype = \"hover\"\nduration = 1.0\n\
                    [[mission]]\ntype = \"land\"\n";
        let setup = crate::parse(text, "m.toml", &[])
            .unwrap()
            .plan("m.toml")
            .unwrap()
            .setup;
        assert_eq!(setup.mission.len(), 6, "take-off, three legs, hover, land");
        assert_eq!(setup.mission_entries, [0, 1, 1, 1, 2, 3]);
        let mut simulation = quad_sim::Simulation::new(setup).unwrap();
        let mut log = quad_sim::Log::with_capacity(simulation.layout(), simulation.max_rows());
        simulation.run(&mut log, |_| {});
        let mut order: Vec<f64> = log.column(quad_sim::channels::SEGMENT).collect();
        order.dedup();
        assert_eq!(order, [0.0, 1.0, 2.0, 3.0], "each entry once, in order");
    }
}
