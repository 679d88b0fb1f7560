//! The sliding-mode loop, the attitude kinematics and the tilt inversion
//! over SIMD lanes against the scalar ones, lane by lane: bit for bit where
//! the operations are IEEE arithmetic, square roots and quad-lanes' sincos
//! (every switching function but tanh, the braking parabola, the
//! super-twisting integrator, eqs. (2), (7)); within wide's few ulp where
//! they take tanh or asin.

use quad_lanes::{Lane, f32x8, f64x4};
use quad_smc::attitude::{self, Trig};
use quad_smc::tilt;
use quad_smc::{AxisGains, SlidingAxis, Switching};

fn grid(n: usize, lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| lo + (hi - lo) * ((i * 7919) % n) as f64 / n as f64)
}

fn switchings() -> [Switching<f64>; 4] {
    [
        Switching::Sign,
        Switching::Saturation {
            boundary_layer: 0.5,
        },
        Switching::SuperTwisting {
            alpha: 3.0,
            beta: 4.0,
        },
        Switching::Tanh {
            boundary_layer: 0.5,
        },
    ]
}

fn lanes_of<L: Lane<Scalar = f64>>(sw: Switching<f64>) -> Switching<L> {
    match sw {
        Switching::Sign => Switching::Sign,
        Switching::Saturation { boundary_layer } => Switching::Saturation {
            boundary_layer: L::splat(boundary_layer),
        },
        Switching::Tanh { boundary_layer } => Switching::Tanh {
            boundary_layer: L::splat(boundary_layer),
        },
        Switching::SuperTwisting { alpha, beta } => Switching::SuperTwisting {
            alpha: L::splat(alpha),
            beta: L::splat(beta),
        },
    }
}

#[test]
fn the_sliding_loop_over_lanes_is_the_scalar_loop() {
    for sw in switchings() {
        let tanh = matches!(sw, Switching::Tanh { .. });
        let g = AxisGains::<f64>::new(15.0, 25.0, 10.0);
        let gl = AxisGains {
            slope: f64x4::splat(g.slope),
            linear: f64x4::splat(g.linear),
            switching: f64x4::splat(g.switching),
        };
        // Lanes 0, 2 with a braking surface, 1, 3 without.
        let braking = [20.0, 0.0, 5.0, 0.0];
        let mut scalar: Vec<SlidingAxis<f64>> = braking
            .iter()
            .map(|&b| SlidingAxis::new(g, sw).with_braking(b))
            .collect();
        let mut block = SlidingAxis::new(gl, lanes_of::<f64x4>(sw))
            .with_braking(f64x4::from_fn(|i| braking[i]));
        let errors: Vec<f64> = grid(4000, -4.0, 4.0).collect();
        let rates: Vec<f64> = grid(4000, -9.0, 9.0).collect();
        for n in 0..1000 {
            let e = f64x4::from_fn(|i| errors[4 * n + i]);
            let r = f64x4::from_fn(|i| rates[4 * n + i]);
            let dt = if n % 50 == 7 { f64::NAN } else { 0.002 };
            let out = block.update(e, r, f64x4::splat(0.3), f64x4::splat(dt));
            for (i, axis) in scalar.iter_mut().enumerate() {
                let want = axis.update(errors[4 * n + i], rates[4 * n + i], 0.3, dt);
                let got = [out.sliding, out.acceleration, out.lyapunov].map(|v| v.lane(i));
                let want = [want.sliding, want.acceleration, want.lyapunov];
                for (g, w) in got.iter().zip(want) {
                    if tanh {
                        assert!((g - w).abs() <= 1e-12 * w.abs().max(1.0), "{sw:?} {g} {w}");
                    } else {
                        assert_eq!(g.to_bits(), w.to_bits(), "{sw:?}, step {n}, lane {i}");
                    }
                }
                assert_eq!(
                    block.integrator().lane(i).to_bits(),
                    axis.integrator().to_bits()
                );
            }
        }
    }
}

#[test]
fn the_attitude_kinematics_over_lanes_are_the_scalar_ones() {
    let angles: Vec<f64> = grid(4000, -1.6, 1.6).collect();
    for n in 0..900 {
        let a = |k: usize| f64x4::from_fn(|i| angles[(4 * n + i + k) % 4000]);
        let (att, rate) = ([a(0), a(1), a(2)], [a(3), a(5), a(8)]);
        let t = Trig::of(att);
        let (er, singular) = attitude::euler_rates_at(&t, rate);
        let acc = attitude::body_acceleration_at(&t, er, [a(9), a(10), a(11)]);
        for i in 0..4 {
            let lane = |v: [f64x4; 3]| v.map(|x| x.lane(i));
            let ts = Trig::of(lane(att));
            let (ers, sing) = attitude::euler_rates_at(&ts, lane(rate));
            let accs = attitude::body_acceleration_at(&ts, ers, lane([a(9), a(10), a(11)]));
            assert_eq!(lane(er).map(f64::to_bits), ers.map(f64::to_bits));
            assert_eq!(lane(acc).map(f64::to_bits), accs.map(f64::to_bits));
            assert_eq!(quad_lanes::Mask::test(singular, i), sing);
        }
    }
}

#[test]
fn the_tilt_inversion_over_lanes_is_within_wides_asin() {
    let u: Vec<f32> = grid(8000, -1.5, 1.5).map(|x| x as f32).collect();
    let s_max = 0.7f32;
    for n in 0..900 {
        let ux = f32x8::from_fn(|i| u[(8 * n + i) % 8000]);
        let uy = f32x8::from_fn(|i| u[(8 * n + i + 3) % 8000]);
        let yaw = f32x8::from_fn(|i| u[(8 * n + i + 5) % 8000] * 2.0);
        let mut bad = ux;
        if n % 10 == 0 {
            bad = f32x8::from_fn(|i| if i == 3 { f32::NAN } else { ux.lane(i) });
        }
        let t = tilt::invert(bad, uy, yaw.sincos(), f32x8::splat(s_max));
        for i in 0..8 {
            let ts = tilt::invert(bad.lane(i), uy.lane(i), yaw.lane(i).sincos(), s_max);
            assert_eq!(quad_lanes::Mask::test(t.limited, i), ts.limited);
            for (g, w) in [(t.roll.lane(i), ts.roll), (t.pitch.lane(i), ts.pitch)] {
                assert!((g - w).abs() <= 4e-7, "{g} {w}");
            }
        }
    }
}
