//! What guidance asks the controller to do.

/// Reference of the outer (position) loop: where the vehicle should be, with
/// feed-forward derivatives. All in the world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PositionReference<T> {
    /// Desired position `[x_d, y_d, z_d]`, m.
    pub position: [T; 3],
    /// Desired velocity `[ẋ_d, ẏ_d, ż_d]`, m/s (feed-forward; zero for a set-point).
    pub velocity: [T; 3],
    /// Desired acceleration `[ẍ_d, ÿ_d, z̈_d]`, m/s² (feed-forward; zero for a set-point).
    pub acceleration: [T; 3],
    /// Desired yaw ψ_d, rad.
    pub yaw: T,
    /// Desired yaw rate ψ̇_d, rad/s.
    pub yaw_rate: T,
    /// Desired yaw acceleration ψ̈_d, rad/s².
    pub yaw_acceleration: T,
}

/// Reference of the inner loops alone: attitude and altitude set-points, as
/// in the paper's inner-loop experiments (Figs. 3 and 4). The position loop
/// is bypassed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AttitudeReference<T> {
    /// Desired Euler angles `[φ_d, θ_d, ψ_d]`, rad.
    pub attitude: [T; 3],
    /// Desired Euler-angle rates `[φ̇_d, θ̇_d, ψ̇_d]`, rad/s.
    pub attitude_rate: [T; 3],
    /// Desired Euler-angle accelerations `[φ̈_d, θ̈_d, ψ̈_d]`, rad/s².
    pub attitude_acceleration: [T; 3],
    /// Desired altitude z_d, m.
    pub z: T,
    /// Desired vertical velocity ż_d, m/s.
    pub z_rate: T,
    /// Desired vertical acceleration z̈_d, m/s².
    pub z_acceleration: T,
}

/// One reference for one controller update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Setpoint<T> {
    /// Track a position (and yaw) through the full cascade.
    Position(PositionReference<T>),
    /// Track attitude and altitude directly (inner loops only).
    Attitude(AttitudeReference<T>),
    /// Motors stopped: before take-off and after touchdown. The controller
    /// commands the minimum rotor speed and resets its internal states.
    MotorsOff,
}

impl<T: crate::Real> PositionReference<T> {
    /// A set-point: hold `position` (m) at yaw `yaw` (rad), all derivatives zero.
    pub fn hold(position: [T; 3], yaw: T) -> Self {
        Self {
            position,
            yaw,
            ..Self::default()
        }
    }

    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.velocity)
            .chain(&self.acceleration)
            .chain(&[self.yaw, self.yaw_rate, self.yaw_acceleration])
            .all(|v| v.is_finite())
    }
}

impl<T: crate::Real> AttitudeReference<T> {
    /// A set-point: hold `attitude` `[φ, θ, ψ]` (rad) at altitude `z` (m), all
    /// derivatives zero.
    pub fn hold(attitude: [T; 3], z: T) -> Self {
        Self {
            attitude,
            z,
            ..Self::default()
        }
    }

    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.attitude
            .iter()
            .chain(&self.attitude_rate)
            .chain(&self.attitude_acceleration)
            .chain(&[self.z, self.z_rate, self.z_acceleration])
            .all(|v| v.is_finite())
    }
}

impl<T: crate::Real> Setpoint<T> {
    /// True when every field is finite (always for [`Setpoint::MotorsOff`]).
    pub fn is_finite(&self) -> bool {
        match self {
            Self::Position(r) => r.is_finite(),
            Self::Attitude(r) => r.is_finite(),
            Self::MotorsOff => true,
        }
    }
}
