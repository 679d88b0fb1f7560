//! The batched plant of every kernel this CPU runs ([`Kernel`]) against the
//! scalar `Plant`: in `f64` bit for bit, vehicle by vehicle, over thousands
//! of steps; in `f32` within a stated distance of the `f64` plant. The
//! vehicles vary (masses, inertias, ideal and lagging motors, with and
//! without the rotor aerodynamics and the ground effect) and rest on the
//! ground, take off, touch down, tumble, and diverge to non-finite values.
//! A kernel the CPU (or the build) lacks is skipped with a note.

use nalgebra::Vector3;
use quad_model::batch::{Fleet, FleetError, Kernel, Precision};
use quad_model::{Environment, Params, Plant, State};

use super::lanes::{Rng, bits, start, vehicle};

/// Vehicles per fleet: not a multiple of any block's lanes.
const VEHICLES: usize = 37;

/// The vehicle that diverges: from step 500 a disturbance force of 1e300 N.
const DIVERGING: usize = 5;

fn vehicles(seed: u64, aero: bool, ground_effect: bool) -> Vec<(Params, State)> {
    let mut rng = Rng(seed);
    (0..VEHICLES)
        .map(|i| {
            let mut p = vehicle(&mut rng, i, aero);
            p.ground_effect = ground_effect;
            (p, start(&mut rng, i, &p))
        })
        .collect()
}

/// Step `n`'s commands (rad/s, some NaN or above the limit: clamped) and
/// environments.
fn inputs(rng: &mut Rng, n: usize, v: &[(Params, State)]) -> (Vec<[f64; 4]>, Vec<Environment>) {
    let commands = v
        .iter()
        .map(|(p, _)| {
            let base = if n < 200 {
                0.0
            } else {
                p.hover_rotor_speed() * rng.in_range(0.9, 1.15)
            };
            let mut c = [0.0; 4].map(|_| base + rng.in_range(-20.0, 20.0));
            if n % 97 == 0 {
                c[1] = f64::NAN;
                c[2] = 1e6;
            }
            c
        })
        .collect();
    let envs = (0..v.len())
        .map(|i| Environment {
            wind: Vector3::new(rng.in_range(-3.0, 3.0), rng.in_range(-3.0, 3.0), 0.2),
            force: if i == DIVERGING && n >= 500 {
                Vector3::new(1e300, -1e300, 1e300)
            } else {
                Vector3::new(rng.in_range(-0.3, 0.3), 0.1, rng.in_range(-0.5, 0.2))
            },
            torque: Vector3::new(1e-3, rng.in_range(-1e-3, 1e-3), 0.0),
        })
        .collect();
    (commands, envs)
}

/// [`bits`] with every NaN as one NaN: IEEE 754 leaves a NaN's sign and
/// payload to the operation's implementation (x86's scalar and vector
/// instructions, selected in different orders, give NaNs of either sign).
fn bits_nan_as_one(s: &State) -> Vec<u64> {
    let nan = f64::NAN.to_bits();
    bits(s)
        .into_iter()
        .map(|b| if f64::from_bits(b).is_nan() { nan } else { b })
        .collect()
}

fn finite(s: &State) -> bool {
    bits(s).iter().all(|b| f64::from_bits(*b).is_finite())
}

/// The largest distance of `a` from `b` over the state's components,
/// relative to `1 + |b|`.
fn distance(a: &State, b: &State) -> f64 {
    let (a, b) = (bits(a), bits(b));
    a.iter()
        .zip(&b)
        .map(|(x, y)| {
            let (x, y) = (f64::from_bits(*x), f64::from_bits(*y));
            (x - y).abs() / (1.0 + y.abs())
        })
        .fold(0.0, f64::max)
}

/// Steps a fleet of `kernel` beside one scalar plant per vehicle; returns
/// the worst `f32` distances ([`distance`]) of the vehicles that do not
/// tumble and of those that do (`start`'s fourth of them spinning at
/// 150 rad/s); zeros for `f64`, where every step is compared bit for bit;
/// `None` when the kernel is not available.
fn run(kernel: Kernel, precision: Precision, seed: u64, aero: bool, ge: bool) -> Option<[f64; 2]> {
    let v = vehicles(seed, aero, ge);
    let mut fleet = match Fleet::with_kernel(&v, precision, kernel) {
        Ok(f) => f,
        Err(FleetError::Unavailable(k)) => {
            println!("note: kernel {k} is not available on this CPU or build: skipped");
            return None;
        }
        Err(e) => panic!("{e}"),
    };
    assert_eq!(fleet.kernel(), kernel);
    let mut plants: Vec<Plant> = v.iter().map(|(p, s)| Plant::new(*p, *s).unwrap()).collect();
    let mut rng = Rng(seed ^ 0xABCD);
    let (mut grounded, mut worst) = (0, [0.0f64; 2]);
    let dt = 0.002;
    for n in 0..3000 {
        let (commands, envs) = inputs(&mut rng, n, &v);
        for (i, plant) in plants.iter_mut().enumerate() {
            plant.step(&commands[i], &envs[i], dt);
        }
        fleet.step(&commands, &envs, dt);
        for (i, plant) in plants.iter().enumerate() {
            grounded += usize::from(plant.on_ground());
            let (got, want) = (fleet.state(i), plant.state());
            match precision {
                Precision::F64 => assert_eq!(
                    bits_nan_as_one(&got),
                    bits_nan_as_one(want),
                    "{kernel} step {n}, vehicle {i}: {got:?} against {want:?}"
                ),
                // A vehicle the f64 plant keeps finite: within the bound.
                Precision::F32 if finite(want) => {
                    let w = &mut worst[usize::from(i % 4 == 2)];
                    *w = w.max(distance(&got, want));
                }
                Precision::F32 => {}
            }
        }
    }
    assert!(grounded > 0, "the ground contact's rare paths were taken");
    assert!(
        !finite(plants[DIVERGING].state()),
        "vehicle {DIVERGING} diverged"
    );
    assert!(!finite(&fleet.state(DIVERGING)));
    assert_eq!(fleet.time(), plants[0].time());
    Some(worst)
}

#[test]
fn every_kernel_steps_f64_vehicles_as_the_scalar_plant_bit_for_bit() {
    for kernel in Kernel::ALL {
        for (seed, aero, ge) in [
            (1, false, true),
            (2, true, true),
            (3, false, false),
            (4, true, false),
        ] {
            run(kernel, Precision::F64, seed, aero, ge);
        }
    }
}

/// The `f32` kernels against the `f64` plant over 3000 steps of 2 ms (6 s
/// of random commands, touchdowns, rests and take-offs): every component of
/// every vehicle the `f64` plant keeps finite, relative to `1 + |value|`,
/// within `STEADY` for the vehicles that do not tumble, and within
/// `TUMBLING` for those that spin at 150 rad/s (their attitude's rounding
/// error grows with the angle turned). Measured worst on x86-64 (2026-12,
/// baseline and AVX2 alike): printed by the test.
#[test]
fn every_kernel_steps_f32_vehicles_near_the_f64_plant() {
    const STEADY: f64 = 1e-4;
    const TUMBLING: f64 = 5e-2;
    for kernel in Kernel::ALL {
        for (seed, aero, ge) in [(1, false, true), (2, true, true)] {
            if let Some([steady, tumbling]) = run(kernel, Precision::F32, seed, aero, ge) {
                println!(
                    "{kernel} f32, seed {seed}, aero {aero}: worst {steady:.3e}, tumbling {tumbling:.3e}"
                );
                assert!(steady <= STEADY, "{kernel}: {steady:.3e} > {STEADY:.0e}");
                assert!(
                    tumbling <= TUMBLING,
                    "{kernel}: {tumbling:.3e} > {TUMBLING:.0e}"
                );
            }
        }
    }
}

/// The `f32` kernels agree with one another bit for bit (the same IEEE
/// operations in the same order; NaNs as one NaN), the baseline's `wide`
/// lanes and the AVX ones alike.
#[test]
fn the_f32_kernels_agree_bit_for_bit() {
    let v = vehicles(11, true, true);
    let mut fleets: Vec<Fleet> = Kernel::ALL
        .into_iter()
        .filter_map(|k| Fleet::with_kernel(&v, Precision::F32, k).ok())
        .collect();
    println!("f32 kernels compared: {}", fleets.len());
    let mut rng = Rng(11);
    for n in 0..3000 {
        let (commands, envs) = inputs(&mut rng, n, &v);
        for fleet in &mut fleets {
            fleet.step(&commands, &envs, 0.002);
        }
        for i in 0..VEHICLES {
            let want = bits_nan_as_one(&fleets[0].state(i));
            for fleet in &fleets[1..] {
                assert_eq!(
                    bits_nan_as_one(&fleet.state(i)),
                    want,
                    "{} step {n}, vehicle {i}",
                    fleet.kernel()
                );
            }
        }
    }
}

/// The kernel choice: the best is available, the baseline always is, and a
/// fleet reports the kernel it was built with.
#[test]
fn the_best_kernel_is_available_and_reported() {
    assert!(Kernel::Baseline.is_available());
    assert!(Kernel::best().is_available());
    assert!(Kernel::selected().is_available());
    for k in Kernel::ALL {
        assert_eq!(Kernel::from_name(k.name()), Some(k));
    }
    let v = vehicles(9, false, true);
    let fleet = Fleet::new(&v, Precision::F32).unwrap();
    assert_eq!(fleet.kernel(), Kernel::selected());
    assert_eq!(fleet.len(), VEHICLES);
    println!(
        "best kernel here: {}, selected: {}",
        Kernel::best(),
        Kernel::selected()
    );
}

#[test]
fn a_fleet_refuses_mixed_kinds_and_invalid_vehicles() {
    let mut v = vehicles(10, false, true);
    assert_eq!(
        Fleet::new(&[], Precision::F64).unwrap_err(),
        FleetError::Empty
    );
    v[3].0.ground_effect = false;
    assert_eq!(
        Fleet::new(&v, Precision::F64).unwrap_err(),
        FleetError::MixedKinds { index: 3 }
    );
    v[3].0.ground_effect = true;
    v[4].1.position.z = -1.0;
    assert!(matches!(
        Fleet::new(&v, Precision::F64).unwrap_err(),
        FleetError::Vehicle { index: 4, .. }
    ));
}
