//! The host's reference run against the f64 controllers, and the link's
//! failures: each ends the run with its error, nothing flown on.

use super::*;

/// A take-off, a hover and a landing, 6 s, with `sets` (the `--set` path).
fn plan(sets: &[&str]) -> quad_scenario::Plan {
    const BASE: &str = "name = \"base\"\n[sim]\nduration = 6.0\n\
                        [[mission]]\ntype = \"takeoff\"\naltitude = 1.0\n\
                        [[mission]]\ntype = \"hover\"\nduration = 2.0\n\
                        [[mission]]\ntype = \"land\"\n";
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    quad_scenario::parse(BASE, "s.toml", &sets)
        .and_then(|s| s.plan("s.toml"))
        .unwrap_or_else(|e| panic!("{sets:?}: {e}"))
}

fn hover() -> Plan {
    plan(&["sim.duration=3.0"])
}

fn host_run(plan: &Plan) -> Result<(Flight, PilReport), PilError> {
    fly(plan, &Target::Host, |_| {})
}

/// Each controller a board flies, flown by the f32 flight software on the
/// host, follows its f64 flight on the host to f32 rounding: the same
/// controller, configuration and mission crossed the link, and its
/// telemetry came back in the controller's own channels.
#[test]
fn the_f32_flight_software_flies_each_f64_controllers_trajectory_to_rounding() {
    for kind in ["smc", "pid", "se3"] {
        let plan = plan(&[
            "sim.duration=3.0",
            "wind.mean=[2.0, -1.0, 0.0]",
            &format!("controller.kind=\"{kind}\""),
        ]);
        assert_eq!(plan.setup.controller.kind().name(), kind);
        let (pil, report) = host_run(&plan).unwrap_or_else(|e| panic!("{kind}: {e}"));
        let reference = plan.fly(|_| {}).unwrap();
        assert_eq!(pil.log.len(), reference.log.len(), "{kind}");
        assert_eq!(
            report.ticks,
            plan.setup.timing.steps() / u64::from(plan.setup.timing.inner_every) + 1,
            "{kind}"
        );
        assert!(report.timing.is_none(), "the host's run is untimed");
        let x = quad_sim::channels::X;
        let mut worst = 0.0f64;
        for (a, b) in pil.log.rows().zip(reference.log.rows()) {
            for axis in 0..3 {
                worst = worst.max((a[x + axis] - b[x + axis]).abs());
            }
        }
        // f32 rounding (about 1e-7 relative) through a stable closed loop.
        assert!(worst < 1e-3, "{kind}: positions differ by {worst} m");
        assert!(
            worst > 0.0,
            "{kind}: an f32 controller rounds differently from the f64 one"
        );
        // The telemetry: the controller's channels, each the f64 one's to
        // within 1e-3 of the channel's largest magnitude over the flight
        // (observed: 2.4e-5 at most; the floor 1e-4 is for channels that
        // stay near 0, such as the yaw terms in this yaw-free flight).
        let width = reference.log.layout().width();
        assert_eq!(pil.log.layout().width(), width, "{kind}");
        let core = quad_sim::channels::CORE_COUNT;
        assert!(width > core, "{kind} has telemetry");
        for c in core..width {
            let name = reference.log.layout().channel(c).name;
            let (board, host): (Vec<f64>, Vec<f64>) = (
                pil.log.column(c).collect(),
                reference.log.column(c).collect(),
            );
            let range = host.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let diff = board
                .iter()
                .zip(&host)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(board.iter().all(|v| v.is_finite()), "{kind} {name}");
            assert!(
                diff <= 1e-3 * range.max(1e-4),
                "{kind} {name}: {diff} of {range}"
            );
        }
        assert!(pil.pil.is_some());
    }
}

/// A link that tampers with the board's answer to one tick.
struct Tamper {
    inner: LocalLink,
    at: u32,
    how: fn(&mut Up),
}

impl Link for Tamper {
    fn exchange(&mut self, down: &Down) -> Result<Up, PilError> {
        let mut up = self.inner.exchange(down)?;
        if matches!(down, Down::Sensor(s) if s.tick == self.at) {
            (self.how)(&mut up);
        }
        Ok(up)
    }
}

fn tampered(how: fn(&mut Up)) -> PilError {
    let plan = hover();
    let messages = convert::session(
        &plan.setup.controller,
        &plan.setup.mission,
        &plan.setup.timing,
    )
    .unwrap();
    let link = Box::new(Tamper {
        inner: LocalLink::new(),
        at: 500,
        how,
    });
    fly_on(&plan, &messages, link, report::host_board(), |_| {}).unwrap_err()
}

#[test]
fn a_late_or_repeated_reply_ends_the_run() {
    let e = tampered(|up| {
        if let Up::Reply(r) = up {
            r.tick -= 1;
        }
    });
    assert!(matches!(e, PilError::Unexpected { .. }), "{e}");
    assert!(e.to_string().contains("tick 500"), "{e}");
}

#[test]
fn a_board_fault_ends_the_run() {
    let e = tampered(|up| {
        *up = Up::Fault(Fault::Frame(quad_pil::wire::FrameFault::Crc));
    });
    assert!(matches!(e, PilError::Board { .. }), "{e}");
}

#[test]
fn a_board_sees_a_lost_sensor_frame() {
    // The board's own check: tick 3 after tick 1.
    let plan = hover();
    let mut link = LocalLink::new();
    let messages = convert::session(
        &plan.setup.controller,
        &plan.setup.mission,
        &plan.setup.timing,
    )
    .unwrap();
    for m in messages {
        link.exchange(&m).unwrap();
    }
    let sensor = |tick| {
        Down::Sensor(Sensor {
            tick,
            outer_time: (tick % plan.setup.timing.outer_every == 0).then_some(0.0),
            measurement: Measurement::default(),
        })
    };
    assert!(matches!(link.exchange(&sensor(0)).unwrap(), Up::Reply(_)));
    assert_eq!(
        link.exchange(&sensor(2)).unwrap(),
        Up::Fault(Fault::Tick {
            expected: 1,
            got: 2
        })
    );
    // The session is over: the next frame is refused too.
    assert_eq!(
        link.exchange(&sensor(1)).unwrap(),
        Up::Fault(Fault::Unexpected)
    );
}

/// A configuration the board's f32 controller refuses ends the run
/// before anything is flown (before QEMU starts: `fly` checks it first).
#[test]
fn a_configuration_the_board_refuses_is_named_before_the_flight() {
    let plan = plan(&[
        "controller.kind=\"se3\"",
        "controller.min_thrust_ratio=0.99999999999",
    ]);
    let options = QemuOptions {
        qemu: "/nonexistent/qemu-system-arm".into(),
        image: "/nonexistent/pil-board".into(),
        timeout: Duration::from_secs(1),
    };
    for target in [Target::Host, Target::Qemu(options)] {
        let e = fly(&plan, &target, |_| {}).unwrap_err();
        assert!(matches!(e, PilError::Config(_)), "{e}");
        assert!(e.to_string().contains("`min_thrust_ratio`"), "{e}");
    }
}

#[test]
fn a_missing_image_or_qemu_is_named() {
    let plan = hover();
    let options = QemuOptions {
        qemu: "qemu-system-arm".into(),
        image: "/nonexistent/pil-board".into(),
        timeout: Duration::from_secs(1),
    };
    let e = fly(&plan, &Target::Qemu(options.clone()), |_| {}).unwrap_err();
    assert!(matches!(e, PilError::ImageMissing(_)), "{e}");
    let this = std::env::current_exe().unwrap();
    let options = QemuOptions {
        qemu: "/nonexistent/qemu-system-arm".into(),
        image: this,
        ..options
    };
    let e = fly(&plan, &Target::Qemu(options), |_| {}).unwrap_err();
    assert!(matches!(e, PilError::QemuMissing { .. }), "{e}");
}
