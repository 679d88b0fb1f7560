//! `allocate_trading`: a yaw demand that does not fit may move the
//! collective thrust by at most the trade, toward the middle of the rotor
//! range; roll and pitch keep what `allocate` gives them, and a zero trade is
//! `allocate` bit for bit. Closed forms from section 7 of
//! docs/control-law.md: with roll and pitch zero and collective level c
//! (F = ω² units), yaw fits up to `4 d min(c − ω_min², ω_max² − c)`.

use approx::assert_relative_eq;
use proptest::prelude::*;
use quad_control::ModelParams;
use quad_control::allocation::{ThrustTrade, allocate, allocate_trading, wrench};

fn model() -> ModelParams<f64> {
    ModelParams::paper()
}

fn trade(lower: f64, raise: f64) -> ThrustTrade<f64> {
    ThrustTrade { lower, raise }
}

proptest! {
    #[test]
    fn a_zero_trade_is_allocate_bit_for_bit(u in prop::array::uniform4(-30.0..30.0f64)) {
        let m = model();
        prop_assert_eq!(allocate_trading(&m, u, ThrustTrade::none()), allocate(&m, u));
    }

    #[test]
    fn the_trade_moves_only_the_thrust_within_its_bounds_and_only_for_yaw(
        u1 in 0.0..21.0f64,
        t_phi in -0.5..0.5f64,
        t_theta in -0.5..0.5f64,
        t_psi in -0.4..0.4f64,
        lower in 0.0..8.0f64,
        raise in 0.0..8.0f64,
    ) {
        let m = model();
        let u = [u1, t_phi, t_theta, t_psi];
        let plain = allocate(&m, u);
        let a = allocate_trading(&m, u, trade(lower, raise));
        for w in a.rotor_speed {
            prop_assert!((0.0..=400.0).contains(&w));
        }
        // u is the wrench of the rotor speeds.
        let back = wrench(&m, a.rotor_speed);
        for (got, want) in a.u.iter().zip(&back) {
            prop_assert!((got - want).abs() < 1e-12);
        }
        // Roll and pitch: what allocate delivers (they come first).
        prop_assert!((a.u[1] - plain.u[1]).abs() < 1e-9, "{a:?} {plain:?}");
        prop_assert!((a.u[2] - plain.u[2]).abs() < 1e-9, "{a:?} {plain:?}");
        // The thrust moves by at most the trade, and only when yaw was short.
        let moved = a.u[0] - plain.u[0];
        prop_assert!(moved <= raise + 1e-9 && -moved <= lower + 1e-9, "moved {moved}");
        if !plain.yaw_reduced {
            prop_assert_eq!(a, plain);
        }
        // Yaw: at least what allocate gives, same sign, never beyond demand.
        prop_assert!(a.u[3] * t_psi >= -1e-12);
        prop_assert!(a.u[3].abs() >= plain.u[3].abs() - 1e-9);
        prop_assert!(a.u[3].abs() <= t_psi.abs() + 1e-9);
    }
}

/// Yaw torque that fits at collective level `c` (rad²/s²) with no roll and
/// pitch: the pair it lowers reaches ω_min² or the pair it raises ω_max².
fn yaw_room(m: &ModelParams<f64>, c: f64) -> f64 {
    let (lo, hi) = (m.rotor_speed_min.powi(2), m.rotor_speed_max.powi(2));
    4.0 * m.torque_coefficient * (c - lo).min(hi - c)
}

#[test]
fn at_hover_the_thrust_is_raised_by_at_most_the_trade_for_yaw() {
    let m = model();
    let w = m.hover_thrust();
    let c = w / (4.0 * m.thrust_coefficient);
    // 0.2 N·m does not fit at hover (0.153 N·m does): rotors 1 and 3 at zero.
    let plain = allocate(&m, [w, 0.0, 0.0, 0.2]);
    assert_relative_eq!(plain.u[3], yaw_room(&m, c), max_relative = 1e-9);
    let raise = 0.05 * w;
    let a = allocate_trading(&m, [w, 0.0, 0.0, 0.2], trade(0.2 * w, raise));
    assert!(a.yaw_reduced && a.thrust_saturated && !a.roll_pitch_reduced);
    assert_relative_eq!(a.u[0], w + raise, max_relative = 1e-9);
    let c_raised = c + raise / (4.0 * m.thrust_coefficient);
    assert_relative_eq!(a.u[3], yaw_room(&m, c_raised), max_relative = 1e-9);
    // Rotors 1 and 3 stay at their floor: the raise went to yaw only.
    assert!(a.rotor_speed[0] < 1e-6 && a.rotor_speed[2] < 1e-6);
}

#[test]
fn at_full_thrust_the_thrust_is_lowered_by_at_most_the_trade_for_yaw() {
    let m = model();
    let (w, max) = (m.hover_thrust(), m.max_thrust());
    // Full thrust leaves no room for yaw at all without the trade.
    let plain = allocate(&m, [max, 0.0, 0.0, -0.2]);
    assert!(plain.u[3].abs() < 1e-12);
    let lower = 0.2 * w;
    let a = allocate_trading(&m, [max, 0.0, 0.0, -0.2], trade(lower, 0.05 * w));
    assert_relative_eq!(a.u[0], max - lower, max_relative = 1e-9);
    // Lowering U1 by L frees L / 4b per rotor: yaw d L / b.
    let freed = lower / (4.0 * m.thrust_coefficient);
    assert_relative_eq!(
        a.u[3],
        -4.0 * m.torque_coefficient * freed,
        max_relative = 1e-9
    );
    assert_relative_eq!(
        -a.u[3],
        m.torque_coefficient * lower / m.thrust_coefficient,
        max_relative = 1e-9
    );
}

#[test]
fn a_yaw_demand_that_fits_with_part_of_the_trade_moves_the_thrust_just_enough() {
    let m = model();
    let w = m.hover_thrust();
    let b = m.thrust_coefficient;
    let c = w / (4.0 * b);
    // Yaw 0.16 N·m needs level 0.16 / 4d at least: a raise of
    // 4b (0.16 / 4d − c) N, less than the trade allows.
    let need = 4.0 * b * (0.16 / (4.0 * m.torque_coefficient) - c);
    assert!(need > 0.0 && need < 0.1 * w);
    let a = allocate_trading(&m, [w, 0.0, 0.0, 0.16], trade(0.0, 0.1 * w));
    assert!(!a.yaw_reduced && a.thrust_saturated);
    assert_relative_eq!(a.u[3], 0.16, max_relative = 1e-9);
    assert_relative_eq!(a.u[0], w + need, max_relative = 1e-9);
}

#[test]
fn with_an_unbounded_trade_yaw_is_limited_by_the_rotor_span_alone() {
    let m = model();
    let (lo, hi) = (m.rotor_speed_min.powi(2), m.rotor_speed_max.powi(2));
    for u1 in [1.0, m.hover_thrust(), m.max_thrust()] {
        let a = allocate_trading(&m, [u1, 0.0, 0.0, 1.0], trade(100.0, 100.0));
        // Two rotors at ω_max, two at ω_min: 2 d (ω_max² − ω_min²).
        assert_relative_eq!(
            a.u[3],
            2.0 * m.torque_coefficient * (hi - lo),
            max_relative = 1e-9
        );
        assert_relative_eq!(
            a.u[0],
            2.0 * m.thrust_coefficient * (hi + lo),
            max_relative = 1e-9
        );
    }
}

#[test]
fn roll_and_pitch_keep_their_priority_over_the_traded_yaw() {
    let m = model();
    let w = m.hover_thrust();
    let u = [w, 0.3, -0.2, 0.24];
    let plain = allocate(&m, u);
    let a = allocate_trading(&m, u, trade(0.2 * w, 0.05 * w));
    assert!(!a.roll_pitch_reduced);
    assert_relative_eq!(a.u[1], 0.3, max_relative = 1e-9);
    assert_relative_eq!(a.u[2], -0.2, max_relative = 1e-9);
    assert!(a.u[3] > plain.u[3]);
    assert!(a.u[0] > w && a.u[0] <= w + 0.05 * w + 1e-9);
}
