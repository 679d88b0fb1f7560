//! The bare closed loop of the `plant_and_controller` benchmarks, included
//! by benches/closed_loop.rs and examples/profile.rs (`#[path]`), so the
//! benchmark and the instruction count run the same code.

use std::hint::black_box;

/// The bare loop with `controller`: 10,000 steps at 1 kHz from hover at
/// 2 m towards the Fig. 5 step, outer update every 5th step. Returns the
/// final position (m).
pub fn bare_loop(
    controller: &mut impl quad_control::FlightController<f64>,
) -> nalgebra::Vector3<f64> {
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
    let mut plant = Plant::new(params, initial).unwrap();
    controller.reset();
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
