//! A flight controller written outside quadsim's workspace, flown through
//! quad-sim's public API: a shipped scenario with its evaluation and its
//! files, then a sweep, in a few library calls (docs/your-controller.md).
//!
//! `cargo run --release --manifest-path examples/rust-controller/Cargo.toml [OUT]`

use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use quad_control::allocation::allocate;
use quad_control::{
    Channel, Command, FlightController, Measurement, ModelParams, Setpoint, Status,
};
use quad_sim::channels::Layout;
use quad_sim::controller::DynController;

/// A cascaded PD: position to tilt and thrust at the outer rate, attitude
/// to moments at the inner rate, through quad-control's allocation.
struct Pd {
    model: ModelParams<f64>,
    /// `[roll, pitch, yaw]` demand, rad, and the thrust demand, N.
    attitude: [f64; 3],
    yaw_rate: f64,
    thrust: f64,
    off: bool,
    telemetry: [f64; 1],
}

const TELEMETRY: [Channel; 1] = [Channel::new("pd_e_z", "m", "altitude error")];

impl Pd {
    fn new(model: ModelParams<f64>) -> Self {
        Self {
            model,
            attitude: [0.0; 3],
            yaw_rate: 0.0,
            thrust: 0.0,
            off: true,
            telemetry: [0.0],
        }
    }
}

impl FlightController<f64> for Pd {
    fn update_outer(&mut self, m: &Measurement<f64>, setpoint: &Setpoint<f64>, _dt: f64) {
        let (kp, kd, g) = ([3.0, 3.0, 12.0], [3.0, 3.0, 6.0], self.model.gravity);
        match setpoint {
            Setpoint::Position(r) => {
                let a: Vec<f64> = (0..3)
                    .map(|i| {
                        kp[i] * (r.position[i] - m.position[i])
                            + kd[i] * (r.velocity[i] - m.velocity[i])
                            + r.acceleration[i]
                    })
                    .collect();
                let az = (g + a[2]).max(0.2 * g);
                let (s, c) = r.yaw.sin_cos();
                let pitch = (a[0] * c + a[1] * s).atan2(az).clamp(-0.6, 0.6);
                let roll = ((a[0] * s - a[1] * c) * pitch.cos())
                    .atan2(az)
                    .clamp(-0.6, 0.6);
                self.attitude = [roll, pitch, r.yaw];
                self.yaw_rate = r.yaw_rate;
                self.thrust = self.model.mass * az;
                self.telemetry = [r.position[2] - m.position[2]];
                self.off = false;
            }
            Setpoint::Attitude(r) => {
                let az = g + kp[2] * (r.z - m.position[2]) + kd[2] * (r.z_rate - m.velocity[2]);
                self.attitude = r.attitude;
                self.yaw_rate = r.attitude_rate[2];
                self.thrust = self.model.mass * az.max(0.2 * g);
                self.off = false;
            }
            Setpoint::MotorsOff => self.reset(),
        }
    }

    fn update_inner(&mut self, m: &Measurement<f64>, _dt: f64) -> Command<f64> {
        if self.off {
            let w = [self.model.rotor_speed_min; 4];
            return Command {
                rotor_speed: w,
                u: quad_control::allocation::wrench(&self.model, w),
                status: Status {
                    motors_off: true,
                    ..Status::default()
                },
                ..Command::default()
            };
        }
        let (kr, kw) = ([90.0, 90.0, 25.0], [16.0, 16.0, 8.0]);
        let j = [self.model.ixx, self.model.iyy, self.model.izz];
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        let err = [
            self.attitude[0] - m.attitude[0],
            self.attitude[1] - m.attitude[1],
            wrap(self.attitude[2] - m.attitude[2]),
        ];
        let rate = [0.0, 0.0, self.yaw_rate];
        let mut u = [0.0; 4];
        u[0] = self.thrust / (m.attitude[0].cos() * m.attitude[1].cos()).max(0.3);
        for i in 0..3 {
            u[i + 1] = j[i] * (kr[i] * err[i] + kw[i] * (rate[i] - m.body_rate[i]));
        }
        let a = allocate(&self.model, u);
        Command {
            rotor_speed: a.rotor_speed,
            u: a.u,
            attitude_reference: self.attitude,
            status: Status {
                thrust_saturated: a.thrust_saturated,
                rotor_saturated: a.rotor_saturated,
                roll_pitch_reduced: a.roll_pitch_reduced,
                yaw_reduced: a.yaw_reduced,
                ..Status::default()
            },
        }
    }

    fn reset(&mut self) {
        self.off = true;
        self.telemetry = [0.0];
    }

    fn model(&self) -> &ModelParams<f64> {
        &self.model
    }

    fn telemetry_channels(&self) -> &'static [Channel] {
        &TELEMETRY
    }

    fn telemetry(&self) -> &[f64] {
        &self.telemetry
    }
}

/// The controller for a run of `plan`, with the scenario's model of the
/// vehicle.
fn build(plan: &quad_scenario::Plan) -> DynController {
    Box::new(Pd::new(*plan.setup.controller.model()))
}

/// Flies `plan` with the controller: quad-sim's loop, guidance and
/// evaluation (`fly_with`, the path of quad-pil-host and quad-py).
fn fly(plan: &quad_scenario::Plan) -> Result<quad_sim::Flight, quad_sim::SetupError> {
    let never = AtomicBool::new(false);
    let flight =
        quad_sim::flight::fly_with(&plan.setup, &plan.evaluation(), build(plan), |_| {}, &never)?;
    Ok(flight.expect("a run that is never stopped ends"))
}

fn main() -> Result<(), Box<dyn Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out: PathBuf = std::env::args()
        .nth(1)
        .map_or_else(|| "out/my-controller".into(), PathBuf::from);

    // A shipped scenario, its evaluation and its files.
    let mut plan = quad_scenario::plan_file(&root.join("scenarios/full-mission.toml"), &[])?;
    // NOTE: the CSV's columns are the run's channels: this controller's
    // telemetry instead of the scenario's controller's.
    plan.output.columns = Layout::new(&TELEMETRY).file_order().collect();
    let flight = fly(&plan)?;
    println!(
        "full-mission: {} ({})",
        if flight.evaluation.passed {
            "passed"
        } else {
            "FAILED"
        },
        flight.evaluation.termination
    );
    std::fs::create_dir_all(&out)?;
    for written in quad_output::write_all(&out, plan.output.formats, &plan, &flight)? {
        println!("{}", written.path.display());
    }

    // A sweep: the robustness sweep's first 20 runs, each with this
    // controller; the rows are quad-sweep's.
    let adjust = quad_sweep::Adjustments {
        runs: Some(20),
        overrides: [
            "sim.duration=2.0",
            "output.metrics_from=0.2",
            "pass.after=0.2",
            "pass.max_position_error=3.0",
        ]
        .map(String::from)
        .to_vec(),
        ..Default::default()
    };
    let sweep = quad_sweep::Sweep::load(&root.join("scenarios/sweeps/robustness.toml"), &adjust)?;
    let rows = (0..sweep.runs())
        .map(|i| sweep.run_one_with(i, |plan| fly(plan).map(|f| f.evaluation)))
        .collect::<Result<Vec<_>, _>>()?;
    let passed = rows.iter().filter(|r| r.outcome.passed).count();
    println!("robustness: {passed} of {} runs passed", rows.len());
    Ok(())
}
