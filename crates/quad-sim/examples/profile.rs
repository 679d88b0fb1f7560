//! The closed-loop benchmark's flight (the Fig. 5 step, tuned preset, 10 s
//! at 1 kHz) run N times, for instruction counts: criterion's wall times
//! move with the host's load, callgrind's counts do not.
//!
//! ```sh
//! cargo build --release -p quad-sim --example profile
//! valgrind --tool=callgrind target/release/examples/profile fly 3
//! ```
//!
//! The modes: `sim` (the simulation and its log, as the benchmark
//! `fig5_tuned_10s_1khz`), `fly` (`flight::fly`: the simulation, its log and
//! the online evaluation, what `quad run` and `quadsim.run` do) and
//! `evaluate` (`flight::evaluate`: the online evaluation without a log, a
//! sweep run), and `bare` (the benchmark `plant_and_controller_10s_1khz`:
//! the RK4 plant and the SMC through the `FlightController` trait, nothing
//! else). Subtract a run of 1 from a run of N and divide by N - 1 for
//! the instructions of one flight without the start-up.

use std::hint::black_box;
use std::path::Path;

use quad_sim::{Log, Simulation, flight, scenario};

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "fly".into());
    let n: usize = match args.next().map(|s| s.parse()) {
        None => 1,
        Some(Ok(n)) => n,
        Some(Err(e)) => usage(&format!("the count must be a whole number: {e}")),
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig5-outer-loop.toml");
    // The benchmark's overrides (benches/closed_loop.rs).
    let overrides = [
        "controller.preset=\"tuned\"".to_string(),
        "sim.duration=10".to_string(),
        "mission[1].duration=9".to_string(),
    ];
    let plan = scenario::plan_file(&path, &overrides).unwrap_or_else(|e| usage(&e.to_string()));
    for _ in 0..n {
        match mode.as_str() {
            "sim" => {
                let mut sim = Simulation::new(plan.setup.clone()).expect("a valid setup");
                let mut log = Log::with_capacity(sim.layout(), sim.max_rows());
                black_box((sim.run(&mut log, |_| {}), log));
            }
            "fly" => {
                black_box(flight::fly(black_box(&plan), |_| {}).expect("a valid plan"));
            }
            "evaluate" => {
                black_box(flight::evaluate(black_box(&plan)).expect("a valid plan"));
            }
            "bare" => {
                black_box(bare_loop());
            }
            other => usage(&format!("unknown mode `{other}`")),
        }
    }
}

/// benches/closed_loop.rs's `bare_loop` with the tuned SMC: 10,000 steps at
/// 1 kHz from hover at 2 m towards the Fig. 5 step. Returns the final
/// position (m).
fn bare_loop() -> nalgebra::Vector3<f64> {
    let mut smc = quad_smc::Controller::new(quad_smc::Config::<f64>::tuned()).expect("tuned");
    fly_bare(&mut smc)
}

fn fly_bare(controller: &mut impl quad_control::FlightController<f64>) -> nalgebra::Vector3<f64> {
    use nalgebra::Vector3;
    use quad_control::{Measurement, PositionReference, Setpoint};
    use quad_model::{Environment, Params, Plant, State};

    let params = Params::paper();
    let mut initial = State::at_rest(Vector3::new(0.0, 0.0, 2.0));
    initial.rotor_speed = [params.hover_rotor_speed(); 4];
    let setpoint = Setpoint::Position(PositionReference {
        position: [2.0, -1.5, 2.0],
        ..Default::default()
    });
    let mut plant = Plant::new(params, initial).expect("a valid state");
    for k in 0..10_000 {
        let s = plant.state();
        let e = s.euler();
        let meas = Measurement {
            position: s.position.into(),
            velocity: s.velocity.into(),
            attitude: [e.roll, e.pitch, e.yaw],
            body_rate: s.body_rate.into(),
        };
        if k % 5 == 0 {
            controller.update_outer(&meas, black_box(&setpoint), 0.005);
        }
        let out = controller.update_inner(&meas, 0.001);
        plant.step(&out.rotor_speed, &Environment::CALM, 0.001);
    }
    plant.state().position
}

fn usage(why: &str) -> ! {
    eprintln!("profile: {why}\nusage: profile sim|fly|evaluate|bare [COUNT]");
    std::process::exit(2)
}
