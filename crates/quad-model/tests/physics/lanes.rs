//! The plant over SIMD lanes is the scalar plant, bit for bit, lane by lane:
//! blocks of different vehicles (masses, inertias, ideal and lagging
//! motors, with and without the rotor aerodynamics) in random states,
//! commands and environments, resting on the ground, taking off, touching
//! down and spinning fast enough to take the exact renormalisation.

use nalgebra::Vector3;
use quad_lanes::{Lane, f64x4, f64x8};
use quad_model::lanes::{LaneEnvironment, LaneState};
use quad_model::{Environment, Model, Params, Plant, State, step};

/// A small deterministic generator (SplitMix64), uniform in [lo, hi).
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub(crate) fn in_range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

pub(crate) fn vehicle(rng: &mut Rng, i: usize, aero: bool) -> Params {
    let mut p = Params::paper();
    p.mass *= rng.in_range(0.8, 1.2);
    p.inertia.x *= rng.in_range(0.95, 1.2);
    p.inertia.z *= rng.in_range(0.8, 1.0);
    // Ideal motors in some lanes, lagging (rising and falling) in others.
    match i % 3 {
        0 => {}
        1 => p.motor_time_constant = 0.02,
        _ => {
            p.motor_time_constant = 0.0125;
            p.motor_time_constant_falling = Some(0.025);
        }
    }
    if aero {
        p.rotor_drag_coefficient = 1.2e-5 * rng.in_range(0.5, 1.5);
        p.rotor_inflow_coefficient = 2.1e-5;
        p.translational_lift_coefficient = 3e-3;
        p.flapping_coefficient = 1e-6;
        p.parasitic_drag = Vector3::new(0.5, 0.5, 1.0);
        p.drag_coefficient = Vector3::zeros();
    }
    p
}

pub(crate) fn start(rng: &mut Rng, i: usize, p: &Params) -> State {
    let s = match i % 4 {
        // At rest on the ground, rotors stopped: resting steps, then a
        // take-off when the commands lift it.
        0 => State::on_ground().with_euler(0.0, 0.0, rng.in_range(-3.0, 3.0)),
        // Low and falling: touchdowns.
        1 => {
            let mut s = State::at_rest(Vector3::new(0.0, 0.0, rng.in_range(0.0, 0.05)));
            s.velocity.z = -rng.in_range(0.5, 2.0);
            s.with_euler(0.2, -0.1, 1.0)
        }
        // Tumbling fast: the exact renormalisation.
        2 => {
            let mut s = State::at_rest(Vector3::new(1.0, 2.0, 30.0)).with_euler(0.3, 0.2, -2.0);
            s.body_rate = Vector3::new(150.0, -120.0, 90.0);
            s
        }
        _ => {
            let mut s = State::at_rest(Vector3::new(0.0, 0.0, 3.0)).with_euler(
                rng.in_range(-0.5, 0.5),
                rng.in_range(-0.5, 0.5),
                rng.in_range(-3.0, 3.0),
            );
            s.velocity = Vector3::new(rng.in_range(-3.0, 3.0), 1.0, -0.5);
            s.body_rate = Vector3::new(rng.in_range(-2.0, 2.0), 0.5, -0.3);
            s
        }
    };
    State {
        rotor_speed: [p.hover_rotor_speed().min(p.rotor_speed_max); 4].map(|w| w * (i % 2) as f64),
        ..s
    }
}

pub(crate) fn bits(s: &State) -> Vec<u64> {
    s.position
        .iter()
        .chain(s.velocity.iter())
        .chain(s.attitude.coords.iter())
        .chain(s.body_rate.iter())
        .chain(s.rotor_speed.iter())
        .map(|v| v.to_bits())
        .collect()
}

fn block_equals_scalar<L: Lane<Scalar = f64>, const AERO: bool>(seed: u64) {
    let mut rng = Rng(seed);
    let params: Vec<Params> = (0..L::LANES).map(|i| vehicle(&mut rng, i, AERO)).collect();
    let mut plants: Vec<Plant> = params
        .iter()
        .enumerate()
        .map(|(i, p)| Plant::new(*p, start(&mut rng, i, p)).expect("valid vehicle"))
        .collect();
    let model = Model::<L>::from_models(|i| Model::new(&params[i]));
    assert_eq!(model.has_aerodynamics(), AERO);
    let mut block = LaneState::<L>::from_states(|i| *plants[i].state());
    let dt = 0.002;
    let mut grounded = 0;
    for n in 0..3000 {
        let commands: Vec<[f64; 4]> = params
            .iter()
            .map(|p| {
                let hover = p.hover_rotor_speed();
                // Idle for a while (resting lanes stay down), then about
                // hover with differentials, now and then above the limit
                // or NaN (clamped).
                let base = if n < 200 {
                    0.0
                } else {
                    hover * rng.in_range(0.9, 1.15)
                };
                let mut c = [0.0; 4].map(|_| base + rng.in_range(-20.0, 20.0));
                if n % 97 == 0 {
                    c[1] = f64::NAN;
                    c[2] = 1e6;
                }
                c
            })
            .collect();
        let envs: Vec<Environment> = (0..L::LANES)
            .map(|_| Environment {
                wind: Vector3::new(rng.in_range(-3.0, 3.0), rng.in_range(-3.0, 3.0), 0.2),
                force: Vector3::new(rng.in_range(-0.3, 0.3), 0.1, rng.in_range(-0.5, 0.2)),
                torque: Vector3::new(1e-3, rng.in_range(-1e-3, 1e-3), 0.0),
            })
            .collect();
        for (i, plant) in plants.iter_mut().enumerate() {
            plant.step(&commands[i], &envs[i], dt);
        }
        let command: [L; 4] = core::array::from_fn(|r| L::from_fn(|i| commands[i][r]));
        let env = LaneEnvironment::<L>::from_environments(|i| envs[i]);
        assert!(step::<L, AERO>(&model, &mut block, &command, &env, dt));
        for (i, plant) in plants.iter().enumerate() {
            grounded += usize::from(plant.on_ground());
            let lane = block.state(i);
            assert_eq!(
                bits(&lane),
                bits(plant.state()),
                "step {n}, lane {i}: {lane:?} against {:?}",
                plant.state()
            );
        }
    }
    // The block went through the ground contact's rare paths.
    assert!(grounded > 0);
}

#[test]
fn f64x4_blocks_step_as_the_scalar_plant_bit_for_bit() {
    for seed in 1..4 {
        block_equals_scalar::<f64x4, false>(seed);
        block_equals_scalar::<f64x4, true>(seed);
    }
}

#[test]
fn f64x8_blocks_step_as_the_scalar_plant_bit_for_bit() {
    block_equals_scalar::<f64x8, false>(7);
    block_equals_scalar::<f64x8, true>(8);
}

#[test]
fn a_scalar_lane_state_is_the_plants_state() {
    let s = State::at_rest(Vector3::new(1.0, 2.0, 3.0)).with_euler(0.1, 0.2, 0.3);
    assert_eq!(bits(&LaneState::<f64>::from(&s).state(0)), bits(&s));
    assert_eq!(bits(&State::from(&LaneState::from(&s))), bits(&s));
}
