//! The inversion of eq. (15) round-trips, and the tilt limit bounds the total
//! tilt.

use proptest::prelude::*;
use quad_smc::tilt::{attitude_from_virtual_inputs, virtual_inputs};

const PI: f64 = core::f64::consts::PI;

proptest! {
    #[test]
    fn inversion_round_trips_eq_15(
        yaw in -PI..PI,
        dir in -PI..PI,
        frac in 0.0..0.999f64,
        tilt_max in 0.05..1.5f64,
    ) {
        let r = frac * tilt_max.sin();
        let (ux, uy) = (r * dir.cos(), r * dir.sin());
        let t = attitude_from_virtual_inputs(ux, uy, yaw, tilt_max);
        prop_assert!(!t.limited);
        let [vx, vy] = virtual_inputs(t.roll, t.pitch, yaw);
        prop_assert!((vx - ux).abs() < 1e-12 && (vy - uy).abs() < 1e-12,
            "({ux}, {uy}) -> ({vx}, {vy})");
    }

    #[test]
    fn tilt_limit_bounds_the_total_tilt_and_keeps_the_direction(
        yaw in -PI..PI,
        ux in -50.0..50.0f64,
        uy in -50.0..50.0f64,
        tilt_max in 0.05..1.5f64,
    ) {
        let t = attitude_from_virtual_inputs(ux, uy, yaw, tilt_max);
        // cos(total tilt) = cφ cθ, the z component of the thrust direction.
        let tilt = (t.roll.cos() * t.pitch.cos()).min(1.0).acos();
        prop_assert!(tilt <= tilt_max + 1e-9, "tilt {tilt} > {tilt_max}");
        let [vx, vy] = virtual_inputs(t.roll, t.pitch, yaw);
        let n = ux.hypot(uy);
        if n > 1e-9 {
            let cross = vx * uy - vy * ux;
            let dot = vx * ux + vy * uy;
            prop_assert!(cross.abs() < 1e-9 && dot > 0.0);
        }
        prop_assert_eq!(t.limited, n > tilt_max.sin());
    }
}

#[test]
fn inversion_in_f32_round_trips() {
    let (ux, uy, yaw) = (0.2f32, -0.3f32, 1.1f32);
    let t = attitude_from_virtual_inputs(ux, uy, yaw, 1.0);
    let [vx, vy] = virtual_inputs(t.roll, t.pitch, yaw);
    assert!((vx - ux).abs() < 1e-6 && (vy - uy).abs() < 1e-6);
}

#[test]
fn non_finite_virtual_inputs_give_level_and_flagged() {
    let t = attitude_from_virtual_inputs(f64::NAN, 0.0, 0.0, 0.5);
    assert!(t.limited && t.roll == 0.0 && t.pitch == 0.0);
}
