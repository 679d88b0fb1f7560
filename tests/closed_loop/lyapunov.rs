//! Along simulated closed-loop trajectories of the full nonlinear plant, the
//! Lyapunov function V = ½ (e² + s²) of each sliding-mode loop decreases
//! whenever its sliding variable is outside the boundary layer (section 1 of
//! docs/control-law.md: V̇ = −λ e² − κ s² − η s sat(s/φ) < 0) and the rotors
//! deliver what the law asks (the guarantee assumes an unsaturated input).

use nalgebra::Vector3;
use quad_control::{AttitudeReference, Measurement, PositionReference, Setpoint, Status};
use quad_model::{Environment, Params, Plant, State};
use quad_smc::{AxisState, Config, Controller, Switching};

const DT: f64 = 1e-3;
const OUTER_EVERY: usize = 5;

fn measure(s: &State) -> Measurement<f64> {
    let e = s.euler();
    Measurement {
        position: s.position.into(),
        velocity: s.velocity.into(),
        attitude: [e.roll, e.pitch, e.yaw],
        body_rate: s.body_rate.into(),
    }
}

/// Flies `setpoint` for `seconds` from hover at 2 m; returns every inner
/// update's six loop states `[roll, pitch, yaw, z, x, y]` and status.
fn fly(setpoint: Setpoint<f64>, seconds: f64) -> Vec<([AxisState<f64>; 6], Status)> {
    let params = Params {
        ground_effect: false,
        ..Params::paper()
    };
    let w = params.hover_rotor_speed();
    let mut initial = State::at_rest(Vector3::new(0.0, 0.0, 2.0));
    initial.rotor_speed = [w; 4];
    let mut plant = Plant::new(params, initial).unwrap();
    let mut controller = Controller::new(Config::<f64>::tuned()).unwrap();
    let mut history = Vec::new();
    let steps = (seconds / DT) as usize;
    for k in 0..steps {
        let meas = measure(plant.state());
        if k % OUTER_EVERY == 0 {
            controller.update_outer(&meas, &setpoint, DT * OUTER_EVERY as f64);
        }
        let out = controller.update_inner(&meas, DT);
        let l = out.loops;
        history.push(([l.roll, l.pitch, l.yaw, l.z, l.x, l.y], out.status));
        plant.step(&out.rotor_speed, &Environment::CALM, DT);
    }
    history
}

fn boundary_layer(s: &Switching<f64>) -> f64 {
    match s {
        Switching::Saturation { boundary_layer } | Switching::Tanh { boundary_layer } => {
            *boundary_layer
        }
        _ => 0.0,
    }
}

/// True when the allocation delivered loop `axis`'s demand.
fn delivered(status: &Status, axis: usize) -> bool {
    match axis {
        0 | 1 => !status.roll_pitch_reduced,
        2 => !status.yaw_reduced,
        _ => !status.thrust_saturated && !status.roll_pitch_reduced && !status.tilt_limited,
    }
}

/// Counts the steps where V did not decrease although |s| was outside the
/// layer `phi` (with a margin) and the demand was delivered, for loop
/// `axis`; also returns how many steps were checked.
fn violations(
    history: &[([AxisState<f64>; 6], Status)],
    axis: usize,
    phi: f64,
    every: usize,
) -> (usize, usize) {
    let samples: Vec<_> = history
        .iter()
        .step_by(every)
        .map(|(h, st)| (h[axis], *st))
        .collect();
    let mut bad = 0;
    let mut checked = 0;
    for pair in samples.windows(2) {
        let ((a, status), (b, _)) = (pair[0], pair[1]);
        if a.sliding.abs() > 1.5 * phi && a.lyapunov > 1e-10 && delivered(&status, axis) {
            checked += 1;
            if b.lyapunov >= a.lyapunov {
                bad += 1;
            }
        }
    }
    (bad, checked)
}

#[test]
fn attitude_and_altitude_lyapunov_functions_decrease_outside_the_boundary_layer() {
    let config = Config::<f64>::tuned();
    let setpoint = Setpoint::Attitude(AttitudeReference {
        attitude: [0.15, -0.1, 0.4],
        z: 2.3,
        ..Default::default()
    });
    let history = fly(setpoint, 1.5);
    // With the altitude step the yaw demand is beyond the rotors whenever
    // its s is outside the layer (docs/reproduction.md): check yaw on its
    // own steps too, and the altitude (whose thrust the yaw demand moves,
    // flagged as not delivered) with roll and pitch but no yaw; yaw steps
    // large enough to start on the braking parabola
    // (|e| > 2 α_b / λ² = 0.10 rad); each leaves the layer for a few
    // updates only, so pool three.
    let yaw_alone: Vec<_> = [0.2, 0.4, -0.3]
        .into_iter()
        .map(|yaw| {
            fly(
                Setpoint::Attitude(AttitudeReference {
                    attitude: [0.0, 0.0, yaw],
                    z: 2.0,
                    ..Default::default()
                }),
                1.0,
            )
        })
        .collect();
    let without_yaw = fly(
        Setpoint::Attitude(AttitudeReference {
            attitude: [0.15, -0.1, 0.0],
            z: 2.3,
            ..Default::default()
        }),
        1.5,
    );
    let att = boundary_layer(&config.switching.attitude);
    let alt = boundary_layer(&config.switching.altitude);
    // The altitude law runs at the outer rate: check it there.
    for (axis, name, phi, every, history) in [
        (0, "roll", att, 1, std::slice::from_ref(&history)),
        (1, "pitch", att, 1, std::slice::from_ref(&history)),
        (2, "yaw", att, 1, std::slice::from_ref(&history)),
        (2, "yaw (steps alone)", att, 1, &yaw_alone[..]),
        (3, "z", alt, OUTER_EVERY, std::slice::from_ref(&history)),
        (
            3,
            "z (no yaw step)",
            alt,
            OUTER_EVERY,
            std::slice::from_ref(&without_yaw),
        ),
    ] {
        let (bad, checked) = history
            .iter()
            .map(|h| violations(h, axis, phi, every))
            .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        if name == "yaw" || name == "z" {
            // Not delivered outside the layer: nothing to check here.
            assert_eq!(bad, 0, "{name}: V rose at {bad} of {checked} samples");
            continue;
        }
        assert!(
            checked > 10,
            "{name}: only {checked} samples outside the layer"
        );
        assert_eq!(
            bad, 0,
            "{name}: V rose at {bad} of {checked} samples outside the boundary layer"
        );
    }
}

#[test]
fn position_lyapunov_functions_decrease_outside_the_boundary_layer() {
    // The x and y laws assume the attitude loop delivers the demanded tilt
    // (time-scale separation): check at the outer rate.
    let config = Config::<f64>::tuned();
    let setpoint = Setpoint::Position(PositionReference {
        position: [1.5, -1.0, 2.0],
        ..Default::default()
    });
    let history = fly(setpoint, 4.0);
    let phi = boundary_layer(&config.switching.position);
    for (axis, name) in [(4, "x"), (5, "y")] {
        let (bad, checked) = violations(&history, axis, phi, OUTER_EVERY);
        assert!(
            checked > 20,
            "{name}: only {checked} samples outside the layer"
        );
        // The attitude lags the demand by its own time constant (~0.1 s), so
        // a few samples right after the step may not decrease.
        assert!(
            bad * 50 <= checked,
            "{name}: V rose at {bad} of {checked} samples outside the boundary layer"
        );
    }
}
