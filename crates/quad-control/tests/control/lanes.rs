//! The allocation over SIMD lanes is the scalar allocation, lane by lane,
//! bit for bit: random demands inside and far outside the rotors' limits,
//! non-finite components, with and without the yaw/thrust trade.

use quad_control::allocation::{ThrustTrade, allocate_trading};
use quad_control::{Lane, Mask, ModelParams};
use quad_lanes::f64x4;

fn lanes(m: &ModelParams<f64>) -> ModelParams<f64x4> {
    let s = f64x4::splat;
    ModelParams {
        mass: s(m.mass),
        gravity: s(m.gravity),
        arm_length: s(m.arm_length),
        ixx: s(m.ixx),
        iyy: s(m.iyy),
        izz: s(m.izz),
        rotor_inertia: s(m.rotor_inertia),
        thrust_coefficient: s(m.thrust_coefficient),
        torque_coefficient: s(m.torque_coefficient),
        rotor_speed_min: s(m.rotor_speed_min),
        rotor_speed_max: s(m.rotor_speed_max),
    }
}

#[test]
fn the_allocation_over_lanes_is_the_scalar_allocation_bit_for_bit() {
    let mut model = ModelParams::<f64>::paper();
    model.rotor_speed_min = 60.0;
    let ml = lanes(&model);
    let mut x = 0x2545_F491_4F6C_DD1Du64;
    let mut rnd = |lo: f64, hi: f64| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        lo + (hi - lo) * (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let hover = model.hover_thrust();
    for trade in [
        ThrustTrade::none(),
        ThrustTrade {
            lower: 0.2 * hover,
            raise: 0.3 * hover,
        },
    ] {
        let tl = ThrustTrade {
            lower: f64x4::splat(trade.lower),
            raise: f64x4::splat(trade.raise),
        };
        for n in 0..20_000 {
            let scale = [0.01, 0.3, 1.0, 5.0][n % 4];
            let mut u: [[f64; 4]; 4] = core::array::from_fn(|_| {
                [
                    hover * rnd(-0.5, 3.5),
                    scale * rnd(-2.0, 2.0),
                    scale * rnd(-2.0, 2.0),
                    scale * rnd(-0.2, 0.2),
                ]
            });
            if n % 101 == 0 {
                u[1][n % 4] = f64::NAN;
                u[2][3] = f64::INFINITY;
            }
            let ul: [f64x4; 4] = core::array::from_fn(|c| f64x4::from_fn(|i| u[i][c]));
            let a = allocate_trading(&ml, ul, tl);
            for (i, ui) in u.iter().enumerate() {
                let s = allocate_trading(&model, *ui, trade);
                let bits = |v: [f64; 4]| v.map(f64::to_bits);
                assert_eq!(
                    bits(a.rotor_speed.map(|w| w.lane(i))),
                    bits(s.rotor_speed),
                    "{ui:?}"
                );
                assert_eq!(bits(a.u.map(|w| w.lane(i))), bits(s.u));
                assert_eq!(
                    [
                        a.thrust_saturated.test(i),
                        a.rotor_saturated.test(i),
                        a.roll_pitch_reduced.test(i),
                        a.yaw_reduced.test(i)
                    ],
                    [
                        s.thrust_saturated,
                        s.rotor_saturated,
                        s.roll_pitch_reduced,
                        s.yaw_reduced
                    ],
                    "{ui:?}"
                );
            }
        }
    }
}
