//! Mission-level behaviour of the guidance state machine: continuity across
//! segments, full missions flown by an ideal vehicle, holding and
//! robustness.

use super::*;
use quad_control::PositionReference;
use quad_control::{Measurement, Real, Setpoint};

/// A vehicle that follows the previous reference exactly, stops on the
/// ground (z ≥ 0) and stays where it is with the motors off.
struct IdealVehicle<T> {
    meas: Measurement<T>,
}

impl<T: Real> IdealVehicle<T> {
    fn at(position: [T; 3]) -> Self {
        Self {
            meas: Measurement {
                position,
                ..Default::default()
            },
        }
    }

    fn follow(&mut self, setpoint: &Setpoint<T>) {
        match setpoint {
            Setpoint::Position(r) => {
                self.meas.position = r.position;
                self.meas.velocity = r.velocity;
                self.meas.attitude[2] = r.yaw;
                if self.meas.position[2] <= T::zero() {
                    self.meas.position[2] = T::zero();
                    self.meas.velocity[2] = T::zero();
                }
            }
            Setpoint::Attitude(r) => {
                self.meas.position[2] = r.z.fmax(T::zero());
                self.meas.velocity = [T::zero(); 3];
                self.meas.attitude = r.attitude;
            }
            Setpoint::MotorsOff => self.meas.velocity = [T::zero(); 3],
        }
    }
}

fn lemniscate<T: Real>() -> Segment<T> {
    Segment::Trajectory {
        trajectory: Trajectory::Lemniscate(Lemniscate {
            centre: [T::zero(), T::zero()],
            altitude: T::lit(1.5),
            half_width: T::lit(1.5),
            angular_rate: T::lit(0.6),
            phase: T::zero(),
        }),
        yaw: YawPolicy::FaceVelocity,
        duration: T::lit(15.0),
        ramp_time: T::lit(2.0),
        approach: MotionLimits::default(),
    }
}

fn full_mission<T: Real>() -> Mission<T> {
    let mut m = Mission::new();
    m.push(Segment::Idle { duration: T::one() }).unwrap();
    m.push(Segment::TakeOff(TakeOff::to(T::lit(1.5)))).unwrap();
    m.push(Segment::Hover {
        duration: T::lit(2.0),
    })
    .unwrap();
    let w = |x: f64, y: f64, z: f64, yaw: Option<f64>| Waypoint {
        position: [T::lit(x), T::lit(y), T::lit(z)],
        yaw: yaw.map(T::lit),
    };
    m.push_waypoints(
        &[
            w(2.0, 0.0, 1.5, Some(0.0)),
            w(2.0, 2.0, 2.0, Some(1.5)),
            w(0.0, 0.0, 1.5, None),
        ],
        MotionLimits::default(),
        T::lit(0.5),
    )
    .unwrap();
    m.push(lemniscate()).unwrap();
    m.push(Segment::Land(Land::default())).unwrap();
    m
}

fn position(sp: &Setpoint<f64>) -> Option<PositionReference<f64>> {
    match sp {
        Setpoint::Position(r) => Some(*r),
        _ => None,
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).fsqrt()
}

#[test]
fn full_mission_with_an_ideal_vehicle_ends_landed_with_motors_off() {
    let mut g = Guidance::new(full_mission::<f64>());
    let mut v = IdealVehicle::at([0.5, -0.5, 0.0]);
    let dt = 0.01;
    let mut prev: Option<PositionReference<f64>> = None;
    let mut phases = [false; 8];
    let mut last_segment = Some(0);
    let mut end = None;
    for k in 0..20_000 {
        let t = f64::from(k) * dt;
        let out = g.update(t, &v.meas);
        phases[out.phase as usize] = true;
        assert!(!out.held);
        // Segments advance in order.
        if let (Some(a), Some(b)) = (last_segment, out.segment) {
            assert!(b == a || b == a + 1, "segment jumped from {a} to {b}");
        }
        last_segment = out.segment;
        match position(&out.setpoint) {
            Some(r) => {
                let finite = r.position.iter().chain(&r.velocity).chain(&r.acceleration);
                assert!(finite.copied().all(f64::is_finite));
                if let Some(p) = prev {
                    // Continuous position (speeds stay below 2 m/s) and velocity.
                    assert!(dist(r.position, p.position) <= 2.0 * dt, "t={t} {out:?}");
                    assert!(dist(r.velocity, p.velocity) <= 5.0 * dt, "t={t} {out:?}");
                }
                prev = Some(r);
            }
            None => prev = None,
        }
        if out.complete {
            end = Some((t, out));
            break;
        }
        v.follow(&out.setpoint);
    }
    let (t, out) = end.expect("the mission completes");
    assert_eq!(out.phase, Phase::Landed);
    assert_eq!(out.setpoint, Setpoint::MotorsOff);
    assert!(out.touchdown && out.on_ground && out.segment.is_none());
    for phase in [
        Phase::Idle,
        Phase::TakingOff,
        Phase::Hovering,
        Phase::Tracking,
        Phase::Landing,
    ] {
        assert!(phases[phase as usize], "{phase:?} never seen");
    }
    // Landed below where the figure-eight ended: σ = 15 - 2 = 13 s of
    // trajectory time, θ = 0.6 · 13 rad, (x, y) = (a sin θ, (a/2) sin 2θ).
    let theta: f64 = 0.6 * 13.0;
    assert!((v.meas.position[0] - 1.5 * theta.sin()).abs() < 1e-9);
    assert!((v.meas.position[1] - 0.75 * (2.0 * theta).sin()).abs() < 1e-9);
    assert_eq!(v.meas.position[2], 0.0);
    // After completion the output stays MotorsOff.
    for k in 1..100 {
        let later = g.update(t + f64::from(k) * dt, &v.meas);
        assert_eq!(later.setpoint, Setpoint::MotorsOff);
        assert_eq!(later.phase, Phase::Landed);
    }
}

#[test]
fn full_mission_runs_in_f32() {
    let mut g = Guidance::new(full_mission::<f32>());
    let mut v = IdealVehicle::<f32>::at([0.0; 3]);
    let mut complete = None;
    for k in 0..20_000 {
        let out = g.update(k as f32 * 0.01, &v.meas);
        if out.complete {
            complete = Some(out);
            break;
        }
        v.follow(&out.setpoint);
    }
    let out = complete.expect("the f32 mission completes");
    assert_eq!(out.phase, Phase::Landed);
    assert_eq!(out.setpoint, Setpoint::MotorsOff);
}

#[test]
fn segment_transitions_keep_position_continuous_and_start_at_rest() {
    let mut m = Mission::<f64>::new();
    m.push(Segment::Hover { duration: 0.5 }).unwrap();
    m.push(Segment::GoTo {
        waypoint: Waypoint::at([1.0, 1.0, 2.0]),
        limits: MotionLimits::default(),
        dwell: 0.0,
    })
    .unwrap();
    m.push(Segment::Trajectory {
        trajectory: Trajectory::Circle(Circle::with_period([0.0, 0.0], 2.0, 1.0, 8.0, 0.0)),
        yaw: YawPolicy::Keep,
        duration: 6.0,
        ramp_time: 1.5,
        approach: MotionLimits::default(),
    })
    .unwrap();
    m.push(Segment::Trajectory {
        trajectory: Trajectory::Helix(Helix {
            circle: Circle::with_period([0.0, 0.0], 2.0, 1.0, -6.0, 1.0),
            climb_rate: -0.1,
        }),
        yaw: YawPolicy::FaceVelocity,
        duration: 6.0,
        ramp_time: 1.5,
        approach: MotionLimits::default(),
    })
    .unwrap();
    m.push(Segment::Hover { duration: 0.5 }).unwrap();
    let mut g = Guidance::new(m);
    let start = Measurement {
        position: [0.0, 0.0, 1.0],
        attitude: [0.0, 0.0, 0.7],
        ..Default::default()
    };
    let dt = 0.005;
    let mut prev = position(&g.update(0.0, &start).setpoint).unwrap();
    assert_eq!(prev.position, [0.0, 0.0, 1.0]);
    assert_eq!(prev.yaw, 0.7);
    let mut prev_segment = Some(0);
    let mut boundaries = 0;
    for k in 1..10_000 {
        let out = g.update(f64::from(k) * dt, &start);
        let r = position(&out.setpoint).unwrap();
        // Peak speeds: 1 m/s (moves), 1.05 m/s (helix); yaw rate 1.05 rad/s.
        assert!(dist(r.position, prev.position) <= 1.1 * dt, "k={k}");
        assert!(wrap_angle(r.yaw - prev.yaw).abs() <= 1.1 * dt, "k={k}");
        if out.segment != prev_segment {
            boundaries += 1;
            // Each segment starts (and the previous one ended) at rest.
            assert!(dist(r.velocity, [0.0; 3]) <= 0.01, "k={k} {r:?}");
            assert!(dist(prev.velocity, [0.0; 3]) <= 0.01, "k={k} {prev:?}");
        }
        prev_segment = out.segment;
        prev = r;
        if out.complete {
            assert_eq!(out.phase, Phase::Done);
            break;
        }
    }
    assert_eq!(boundaries, 5);
    // Keep policy kept the start yaw through the circle; the end yaw faces
    // the helix's final velocity, and is held after the mission.
    let held = g.update(1e3, &start);
    assert!(held.complete);
    assert_eq!(position(&held.setpoint).unwrap().position, prev.position);
}

#[test]
fn step_segments_emit_their_set_points_for_their_duration() {
    let mut m = Mission::<f64>::new();
    m.push(Segment::AttitudeStep {
        attitude: [0.1, -0.1, 0.5],
        z: 1.0,
        duration: 2.0,
    })
    .unwrap();
    m.push(Segment::PositionStep {
        position: [1.0, 2.0, 1.5],
        yaw: 0.2,
        duration: 3.0,
    })
    .unwrap();
    let mut g = Guidance::new(m);
    let meas = Measurement::default();
    for k in 0..200 {
        let out = g.update(f64::from(k) * 0.01, &meas);
        assert_eq!(out.phase, Phase::Step);
        assert_eq!(out.segment, Some(0));
        match out.setpoint {
            Setpoint::Attitude(a) => {
                assert_eq!((a.attitude, a.z), ([0.1, -0.1, 0.5], 1.0));
                assert_eq!((a.attitude_rate, a.z_rate), ([0.0; 3], 0.0));
            }
            other => panic!("expected an attitude step, got {other:?}"),
        }
    }
    for k in 200..500 {
        let out = g.update(f64::from(k) * 0.01, &meas);
        assert_eq!(out.segment, Some(1));
        let r = position(&out.setpoint).unwrap();
        assert_eq!((r.position, r.yaw), ([1.0, 2.0, 1.5], 0.2));
        assert_eq!((r.velocity, r.acceleration), ([0.0; 3], [0.0; 3]));
    }
    let out = g.update(5.0, &meas);
    assert!(out.complete && out.phase == Phase::Done);
    assert_eq!(position(&out.setpoint).unwrap().position, [1.0, 2.0, 1.5]);
}

#[test]
fn non_finite_measurement_holds_the_previous_reference() {
    let mut g = Guidance::new(full_mission::<f64>());
    let mut v = IdealVehicle::at([0.0; 3]);
    let mut out = g.update(0.0, &v.meas);
    for k in 1..300 {
        v.follow(&out.setpoint);
        out = g.update(f64::from(k) * 0.01, &v.meas);
    }
    assert_eq!(out.phase, Phase::TakingOff);
    let mut bad = v.meas;
    bad.velocity[2] = f64::NAN;
    let held = g.update(3.0, &bad);
    assert!(held.held);
    assert_eq!(held.setpoint, out.setpoint);
    assert_eq!(held.segment, out.segment);
    let held = g.update(f64::INFINITY, &v.meas);
    assert_eq!(held.setpoint, out.setpoint);
    // And it carries on afterwards.
    let next = g.update(3.01, &v.meas);
    assert!(!next.held);
    assert_eq!(next.phase, Phase::TakingOff);
}

#[test]
fn long_gap_and_time_going_back_neither_panic_nor_produce_nan() {
    let mut m = Mission::<f64>::new();
    m.push(Segment::Hover { duration: 1.0 }).unwrap();
    m.push(lemniscate()).unwrap();
    m.push(Segment::Hover { duration: 1.0 }).unwrap();
    let mut g = Guidance::new(m);
    let meas = Measurement {
        position: [3.0, 0.0, 1.0],
        ..Default::default()
    };
    let a = g.update(0.0, &meas);
    assert_eq!(a.segment, Some(0));
    // Time steps back: no time passes.
    let b = g.update(-5.0, &meas);
    assert_eq!(b.setpoint, a.setpoint);
    // A long gap finishes several timed segments in one update.
    let c = g.update(1e4, &meas);
    assert!(c.complete);
    let r = position(&c.setpoint).unwrap();
    assert!(r.position.iter().all(|x| x.is_finite()));
    assert_eq!(r.velocity, [0.0; 3]);
}

#[test]
fn empty_mission_outputs_motors_off_and_is_complete() {
    let mut g = Guidance::new(Mission::<f32>::new());
    let out = g.update(0.0, &Measurement::default());
    assert_eq!(out.setpoint, Setpoint::MotorsOff);
    assert!(out.complete);
    assert_eq!(out.phase, Phase::Done);
}

#[test]
fn take_off_in_a_mission_waits_for_a_vehicle_held_on_the_ground() {
    let mut m = Mission::<f64>::new();
    m.push(Segment::TakeOff(TakeOff::to(1.0))).unwrap();
    let mut g = Guidance::new(m);
    let ground = Measurement::default();
    for k in 0..1000 {
        let out = g.update(f64::from(k) * 0.01, &ground);
        assert_eq!(out.phase, Phase::TakingOff);
        assert!(out.on_ground);
        let r = position(&out.setpoint).unwrap();
        assert!(r.position[2] <= 0.3 + 1e-12);
    }
}
