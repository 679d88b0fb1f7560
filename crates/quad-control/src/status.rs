//! What happened in a controller update: saturation and fault flags that
//! every flight controller reports in the same bit layout (the `status`
//! column of quad-sim's logs).

/// What happened in an update. Every flag is false in nominal flight. A
/// controller sets the flags that apply to it and leaves the others false
/// (a controller that keeps its attitude as a quaternion never sets
/// `attitude_singular`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Status {
    /// The demanded collective thrust U1 was not delivered: below the
    /// controller's in-flight floor, outside [4bω_min², 4bω_max²], or lowered
    /// by the allocation to make room for roll and pitch.
    pub thrust_saturated: bool,
    /// The unconstrained allocation asked for a rotor speed outside the limits.
    pub rotor_saturated: bool,
    /// The roll and pitch torques were scaled down by the allocation.
    pub roll_pitch_reduced: bool,
    /// The yaw torque was scaled down by the allocation.
    pub yaw_reduced: bool,
    /// The position loop asked for more tilt than the controller's limit.
    pub tilt_limited: bool,
    /// A measurement or set-point was not finite: the controller held a
    /// safe demand (hover thrust, zero torques, or its last demand).
    pub non_finite_input: bool,
    /// A finite input was beyond the controller's sanity range and clipped.
    pub input_clamped: bool,
    /// The controller's attitude representation was singular and floored
    /// (Euler angles: |cos θ| near zero, pitch near ±90°).
    pub attitude_singular: bool,
    /// A time step was not finite and positive; integrators and filters did
    /// not advance.
    pub invalid_time_step: bool,
    /// Motors off: every rotor at the minimum speed.
    pub motors_off: bool,
}

impl Status {
    /// The bits of [`Status::bits`] that mean "the rotors could not deliver
    /// the demand": `thrust_saturated` (bit 0) and `rotor_saturated` (bit 1).
    /// quad-sim's `saturated_fraction` metric counts the rows with one of
    /// them set.
    pub const SATURATED: u32 = 0b11;

    /// True when no flag is set.
    pub fn is_nominal(&self) -> bool {
        *self == Self::default()
    }

    /// True when the rotors could not deliver the demand (a bit of
    /// [`Status::SATURATED`] is set).
    pub fn is_saturated(&self) -> bool {
        self.bits() & Self::SATURATED != 0
    }

    /// The flags as a bit set, bit 0 first in the order of the fields:
    /// thrust_saturated (bit 0), rotor_saturated, roll_pitch_reduced,
    /// yaw_reduced, tilt_limited, non_finite_input, input_clamped,
    /// attitude_singular, invalid_time_step, motors_off (bit 9). This is the
    /// `status` column of quad-sim's logs.
    pub fn bits(&self) -> u32 {
        [
            self.thrust_saturated,
            self.rotor_saturated,
            self.roll_pitch_reduced,
            self.yaw_reduced,
            self.tilt_limited,
            self.non_finite_input,
            self.input_clamped,
            self.attitude_singular,
            self.invalid_time_step,
            self.motors_off,
        ]
        .iter()
        .enumerate()
        .fold(0, |bits, (i, &on)| bits | (u32::from(on) << i))
    }

    /// The flags of a bit set of [`Status::bits`]'s layout (bits above 9
    /// are ignored): `Status::from_bits(s.bits()) == s`.
    pub fn from_bits(bits: u32) -> Self {
        let on = |i: u32| bits & (1 << i) != 0;
        Self {
            thrust_saturated: on(0),
            rotor_saturated: on(1),
            roll_pitch_reduced: on(2),
            yaw_reduced: on(3),
            tilt_limited: on(4),
            non_finite_input: on(5),
            input_clamped: on(6),
            attitude_singular: on(7),
            invalid_time_step: on(8),
            motors_off: on(9),
        }
    }
}

#[cfg(test)]
mod tests {
    //! The bit layout is the documented one.

    use super::*;

    #[test]
    fn bits_follow_the_field_order_and_saturated_is_bits_0_and_1() {
        assert_eq!(Status::default().bits(), 0);
        let thrust = Status {
            thrust_saturated: true,
            ..Status::default()
        };
        let off = Status {
            motors_off: true,
            ..Status::default()
        };
        let rotor = Status {
            rotor_saturated: true,
            ..Status::default()
        };
        assert_eq!(thrust.bits(), 1);
        assert_eq!(rotor.bits(), 2);
        assert_eq!(off.bits(), 1 << 9);
        assert!(thrust.is_saturated() && rotor.is_saturated() && !off.is_saturated());
    }

    #[test]
    fn from_bits_inverts_bits_for_every_one_of_the_1024_sets() {
        for bits in 0..1u32 << 10 {
            assert_eq!(Status::from_bits(bits).bits(), bits);
        }
        assert_eq!(Status::from_bits(1 << 10), Status::default());
    }
}
