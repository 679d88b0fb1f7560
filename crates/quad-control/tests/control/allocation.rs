//! Allocation inverts eq. (8) when feasible; when saturated it keeps roll and
//! pitch (lowering, never raising, the thrust for them), then thrust, before
//! yaw; it never leaves the rotor limits.

use approx::assert_relative_eq;
use proptest::prelude::*;
use quad_control::ModelParams;
use quad_control::allocation::{allocate, wrench};

fn model() -> ModelParams<f64> {
    ModelParams::paper()
}

proptest! {
    #[test]
    fn feasible_demand_round_trips_eq_8(w in prop::array::uniform4(1.0..399.0f64)) {
        let m = model();
        let u = wrench(&m, w);
        let a = allocate(&m, u);
        for (got, want) in a.rotor_speed.iter().zip(&w) {
            prop_assert!((got - want).abs() < 1e-6, "{:?} vs {:?}", a.rotor_speed, w);
        }
        for (got, want) in a.u.iter().zip(&u) {
            prop_assert!((got - want).abs() <= 1e-9 * (1.0 + want.abs()));
        }
        prop_assert!(!a.rotor_saturated && !a.yaw_reduced && !a.roll_pitch_reduced && !a.thrust_saturated);
    }

    #[test]
    fn any_finite_demand_stays_within_rotor_limits(
        u in prop::array::uniform4(-1e30..1e30f64),
        scale in prop::sample::select(vec![1e-6, 1e-2, 1.0, 1e3]),
    ) {
        let m = model();
        let a = allocate(&m, u.map(|x| x * scale));
        for w in a.rotor_speed {
            prop_assert!(w.is_finite() && (0.0..=400.0).contains(&w));
        }
        prop_assert!(a.u.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn saturation_keeps_thrust_and_roll_pitch_before_yaw(
        t_phi in -0.3..0.3f64,
        t_theta in -0.3..0.3f64,
        t_psi in prop::sample::select(vec![-1.0, -0.2, 0.2, 1.0]),
    ) {
        let m = model();
        let u1 = m.hover_thrust();
        let a = allocate(&m, [u1, t_phi, t_theta, t_psi]);
        // These roll/pitch torques fit at hover thrust; this much yaw does not.
        prop_assert!(a.yaw_reduced && !a.roll_pitch_reduced);
        assert_relative_eq!(a.u[0], u1, max_relative = 1e-9);
        prop_assert!((a.u[1] - t_phi).abs() < 1e-9);
        prop_assert!((a.u[2] - t_theta).abs() < 1e-9);
        prop_assert!(a.u[3] * t_psi >= 0.0 && a.u[3].abs() < t_psi.abs());
        // The reduced yaw is the largest feasible: some rotor is at a limit.
        let at_limit = a.rotor_speed.iter().any(|w| (w - 400.0).abs() < 1e-6 || *w < 1e-3);
        prop_assert!(at_limit, "{:?}", a.rotor_speed);
    }
}

#[test]
fn roll_pitch_that_do_not_fit_above_zero_speed_are_scaled_keeping_thrust_and_ratio() {
    let m = model();
    let u1 = m.hover_thrust();
    // 0.9 N·m of roll needs rotor 2 below zero speed at hover thrust; the
    // thrust is never raised to make room, so roll and pitch are scaled.
    let a = allocate(&m, [u1, 0.9, 0.45, -0.05]);
    assert!(a.roll_pitch_reduced && a.yaw_reduced && a.rotor_saturated);
    assert_relative_eq!(a.u[0], u1, max_relative = 1e-9);
    assert_relative_eq!(a.u[1] / a.u[2], 2.0, max_relative = 1e-6);
    assert!(a.u[1] > 0.0 && a.u[1] < 0.9);
    // Rotor 2 sits at zero; this yaw would need it lower still.
    assert!(a.u[3].abs() < 1e-12);
}

#[test]
fn roll_pitch_at_full_thrust_are_kept_by_lowering_the_thrust() {
    let m = model();
    let a = allocate(&m, [m.max_thrust(), 0.5, -0.3, 0.0]);
    assert!(a.thrust_saturated && !a.roll_pitch_reduced, "{a:?}");
    assert_relative_eq!(a.u[1], 0.5, max_relative = 1e-9);
    assert_relative_eq!(a.u[2], -0.3, max_relative = 1e-9);
    assert!(a.u[0] < m.max_thrust());
    assert!(
        a.rotor_speed
            .iter()
            .any(|w| (*w - m.rotor_speed_max).abs() < 1e-9)
    );
}

#[test]
fn yaw_that_fits_after_scaling_roll_pitch_is_added_back() {
    let m = model();
    let u1 = m.hover_thrust();
    // 1 N·m of roll is infeasible with or without yaw; once roll/pitch are
    // scaled (rotor 2 at zero), this yaw raises rotor 2, which has room.
    let a = allocate(&m, [u1, 1.0, 0.45, 0.05]);
    assert!(a.roll_pitch_reduced && !a.yaw_reduced, "{a:?}");
    assert_relative_eq!(a.u[3], 0.05, max_relative = 1e-9);
    assert_relative_eq!(a.u[0], u1, max_relative = 1e-9);
    assert_relative_eq!(a.u[1] / a.u[2], 1.0 / 0.45, max_relative = 1e-6);
}

#[test]
fn thrust_is_clamped_to_the_rotor_range() {
    let m = model();
    let high = allocate(&m, [100.0, 0.0, 0.0, 0.0]);
    assert!(high.thrust_saturated);
    assert_eq!(high.rotor_speed, [400.0; 4]);
    let low = allocate(&m, [-5.0, 0.0, 0.0, 0.0]);
    assert!(low.thrust_saturated);
    assert_eq!(low.rotor_speed, [0.0; 4]);
}

#[test]
fn non_finite_demand_gives_finite_rotor_speeds() {
    let m = model();
    let a = allocate(&m, [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::NAN]);
    assert!(a.rotor_speed.iter().all(|w| w.is_finite()));
    assert!(a.thrust_saturated);
}

#[test]
fn residual_rotor_speed_follows_the_spin_directions() {
    use quad_control::allocation::residual_rotor_speed;
    assert_eq!(
        residual_rotor_speed([1.0, 2.0, 3.0, 4.0]),
        -1.0 + 2.0 - 3.0 + 4.0
    );
}
