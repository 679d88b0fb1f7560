//! A synthetic measurement for the controller-only images: the vehicle
//! hovering near 1 m and wobbling slowly, as a state estimator might report
//! it. Smooth and bounded, so every update takes the nominal code path
//! (no saturation shortcuts) and the commands stay within the limits.

use quad_control::{Measurement, PositionReference, Real, Setpoint};

/// The hover set-point of the controller-only images: hold `[0, 0, 1]` m,
/// yaw 0.
pub fn hover_setpoint<T: Real>() -> Setpoint<T> {
    Setpoint::Position(PositionReference::hold(
        [T::zero(), T::zero(), T::one()],
        T::zero(),
    ))
}

/// The measurement at time `t` (s): millimetres and a fraction of a degree
/// of slow oscillation about hover at 1 m (periods of 1.7 to 3.7 s),
/// small enough that no loop saturates.
pub fn hover_measurement<T: Real>(t: T) -> Measurement<T> {
    let c = T::lit;
    let tau = T::TAU();
    let s = |period: f64, amplitude: f64| c(amplitude) * (tau * t / c(period)).sincos().0;
    let d = |period: f64, amplitude: f64| {
        c(amplitude) * tau / c(period) * (tau * t / c(period)).sincos().1
    };
    Measurement {
        position: [s(3.1, 0.002), s(2.3, -0.0015), c(1.0) + s(1.7, 0.003)],
        velocity: [d(3.1, 0.002), d(2.3, -0.0015), d(1.7, 0.003)],
        attitude: [s(2.3, 0.004), s(2.9, -0.003), s(3.7, 0.005)],
        body_rate: [d(2.3, 0.004), d(2.9, -0.003), d(3.7, 0.005)],
    }
}
