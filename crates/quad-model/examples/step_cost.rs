//! The plant step of the benchmark (`benches/plant.rs`: the OS4 hovering
//! 20 m up with lagging motors, in a 2 m/s wind, with a disturbance) run N
//! times, with the rotor aerodynamics off (`off`, the paper's world-axis
//! drag) or on: `on`, every term non-zero (RotorPy's Hummingbird
//! coefficients and a `k_flap`) and no world-axis drag, as the presets with
//! them fly; `hummingbird`, RotorPy's Hummingbird set alone (no `k_flap`);
//! `on+world-drag`, every term and the world-axis drag. For instruction counts:
//! criterion's wall times move with the host's load, callgrind's counts do
//! not. `scripts/aero-cost` runs it under callgrind and prints the counts
//! per step and their ratio.
//!
//! ```sh
//! cargo build --release -p quad-model --example step_cost
//! valgrind --tool=callgrind --toggle-collect='*step_cost*fly*' target/release/examples/step_cost on 10000
//! ```

use std::hint::black_box;

use nalgebra::Vector3;
use quad_model::{Environment, Params, Plant, State};

/// The benchmark's vehicle and inputs; with `aero`, RotorPy's Hummingbird
/// coefficients (`k_d`, `k_z`, `k_h`, `c_D`) and, with `flap`, a `k_flap`;
/// without `world_drag`, no world-axis drag (`drag_area = 0`).
fn setup(aero: bool, world_drag: bool, flap: bool) -> (Plant, [f64; 4], Environment) {
    let mut params = Params {
        motor_time_constant: 0.02,
        ..Params::os4()
    };
    if aero {
        params.rotor_drag_coefficient = 1.19e-4;
        params.rotor_inflow_coefficient = 2.32e-4;
        params.translational_lift_coefficient = 3.39e-3;
        params.flapping_coefficient = if flap { 2e-5 } else { 0.0 };
        params.parasitic_drag = Vector3::new(0.5e-2, 0.5e-2, 1e-2);
        if !world_drag {
            params.drag_area = 0.0;
        }
    }
    let h = params.hover_rotor_speed();
    let mut s = State::at_rest(Vector3::new(0.0, 0.0, 20.0)).with_euler(0.02, -0.01, 0.3);
    s.rotor_speed = [h; 4];
    s.body_rate = Vector3::new(1e-3, -2e-3, 5e-4);
    let plant = Plant::new(params, s).expect("valid plant");
    let command = [h + 0.02, h - 0.01, h - 0.02, h + 0.01];
    let env = Environment {
        wind: Vector3::new(2.0, -1.0, 0.1),
        force: Vector3::new(0.05, -0.02, 0.01),
        torque: Vector3::new(1e-6, -2e-6, 5e-7),
    };
    (plant, command, env)
}

/// `n` steps of 1 ms: what callgrind counts (`--toggle-collect`).
#[inline(never)]
fn fly(plant: &mut Plant, command: &[f64; 4], env: &Environment, n: usize) {
    for _ in 0..n {
        plant.step(black_box(command), black_box(env), black_box(1e-3));
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (aero, world_drag, flap) = match args.next().as_deref() {
        Some("on") => (true, false, true),
        Some("hummingbird") => (true, false, false),
        Some("on+world-drag") => (true, true, true),
        Some("off") => (false, true, false),
        _ => usage(),
    };
    let n: usize = match args.next().map(|s| s.parse()) {
        Some(Ok(n)) => n,
        _ => usage(),
    };
    let (mut plant, command, env) = setup(aero, world_drag, flap);
    fly(&mut plant, &command, &env, n);
    let z = black_box(plant.state()).position.z;
    // Every step was a free-flight RK4 step, none a resting one.
    assert!(z > 5.0, "the flight must stay airborne (z = {z} m)");
}

fn usage() -> ! {
    eprintln!("usage: step_cost off|on|on+world-drag STEPS");
    std::process::exit(2)
}
