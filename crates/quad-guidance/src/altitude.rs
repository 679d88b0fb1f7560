//! The adaptive altitude reference of take-off and landing (section 3-2-2 of
//! the paper: the algorithm "adapts the altitude reference z_d to follow the
//! dynamics of the quadrotor").
//!
//! `z_d` moves towards a target altitude as a rate- and acceleration-limited
//! profile, and is held on a leash to the *measured* altitude on the side it
//! moves towards, so it waits for a vehicle that is held back (ground effect
//! at take-off, low thrust, a heavy payload) instead of running away from it.
//! Each update, with `dt` the time step, `a` the acceleration limit, `v_max`
//! the rate limit and `L` the leash:
//!
//! 1. braking curve: `v_cmd = sign(e) · min(v_max, √(2 a |e|))` with
//!    `e = target - z_d`, so the profile decelerates at `a` into the target
//!    (in its discrete form, see `braking_speed`, so that it arrives at rest);
//! 2. soft leash: with `lead = (z_d - z) · s` (how far the reference is ahead
//!    of the vehicle on the side `s = ±1` it leads towards), `v_cmd` is scaled
//!    by `clamp((L - lead) / (L/2), 0, 1)` when it moves towards that side:
//!    full speed while `lead ≤ L/2`, zero at `lead = L`; a vehicle following
//!    with lag τ therefore climbs at about `v / (1 + v τ / L)`;
//! 3. acceleration limit: `ż_d ← ż_d + clamp(v_cmd - ż_d, -a dt, a dt)`,
//!    then `z_d ← z_d + ż_d dt`; a step that would pass the target lands on it
//!    with `ż_d = 0`;
//! 4. hard leash: `z_d` is clamped to `z + s L` (never more than `L` ahead),
//!    and `ż_d` to the vehicle's own vertical speed if it was faster.
//!
//! `z̈_d` is the change of `ż_d` over the step, limited to `±a`. So
//! `|ż_d| ≤ v_max`, `|z̈_d| ≤ a`, and `(z_d - z) · s ≤ L` after every update.

use quad_control::PositionReference;
use quad_control::Real;
use quad_control::clip;

/// On which side of the vehicle the reference may lead.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lead {
    /// Above the vehicle (take-off): `z_d ≤ z + L`.
    Up,
    /// Below the vehicle (landing): `z_d ≥ z - L`.
    Down,
}

/// Limits of an [`AdaptiveAltitude`] profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AltitudeLimits<T> {
    /// Largest |ż_d|, m/s (> 0).
    pub max_rate: T,
    /// Largest |z̈_d|, m/s² (> 0).
    pub max_acceleration: T,
    /// Leash L: the most the reference may lead the measured altitude, m (> 0).
    pub max_lead: T,
    /// The side the reference leads towards.
    pub lead: Lead,
}

/// The adaptive altitude reference state `(z_d, ż_d, z̈_d)`; see the module
/// documentation for the algorithm.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AdaptiveAltitude<T> {
    z: T,
    rate: T,
    acceleration: T,
}

impl<T: Real> AdaptiveAltitude<T> {
    /// The reference that holds the horizontal point `hold` (m) and `yaw`
    /// (rad) while the altitude follows this profile: what take-off and
    /// landing fly.
    pub fn hold_reference(&self, hold: [T; 2], yaw: T) -> PositionReference<T> {
        PositionReference {
            position: [hold[0], hold[1], self.z()],
            velocity: [T::zero(), T::zero(), self.rate()],
            acceleration: [T::zero(), T::zero(), self.acceleration()],
            yaw,
            yaw_rate: T::zero(),
            yaw_acceleration: T::zero(),
        }
    }

    /// Starts at altitude `z` (m) moving at `rate` (m/s).
    pub fn new(z: T, rate: T) -> Self {
        Self {
            z,
            rate,
            acceleration: T::zero(),
        }
    }

    /// Reference altitude z_d, m.
    pub fn z(&self) -> T {
        self.z
    }

    /// Reference vertical speed ż_d, m/s.
    pub fn rate(&self) -> T {
        self.rate
    }

    /// Reference vertical acceleration z̈_d over the last step, m/s².
    pub fn acceleration(&self) -> T {
        self.acceleration
    }

    /// Advances the profile by `dt` s towards `target` (m), given the
    /// measured altitude `z` (m) and vertical speed `vz` (m/s). A
    /// non-positive `dt` only applies the leash.
    pub fn step(&mut self, dt: T, target: T, limits: &AltitudeLimits<T>, z: T, vz: T) {
        let zero = T::zero();
        let a = limits.max_acceleration;
        let leash = limits.max_lead;
        let side = match limits.lead {
            Lead::Up => T::one(),
            Lead::Down => -T::one(),
        };
        let dt = if dt > zero { dt } else { zero };
        let error = target - self.z;
        let dir = if error > zero {
            T::one()
        } else if error < zero {
            -T::one()
        } else {
            zero
        };
        let mut speed = limits.max_rate.fmin(braking_speed(error.abs(), a, dt));
        if dir == side {
            let lead = (self.z - z) * side;
            let factor = ((leash - lead) / (leash * T::lit(0.5)))
                .fmax(zero)
                .fmin(T::one());
            speed = speed * factor;
        }
        let v_cmd = dir * speed;
        let dv = clip(v_cmd - self.rate, a * dt);
        let mut rate = self.rate + dv;
        let mut next = self.z + rate * dt;
        if dir != zero && (target - next) * dir <= zero {
            next = target;
            rate = zero;
        }
        match limits.lead {
            Lead::Up if next > z + leash => {
                next = z + leash;
                rate = rate.fmin(vz.fmax(zero));
            }
            Lead::Down if next < z - leash => {
                next = z - leash;
                rate = rate.fmax(vz.fmin(zero));
            }
            _ => {}
        }
        self.acceleration = if dt > zero {
            clip((rate - self.rate) / dt, a)
        } else {
            zero
        };
        self.z = next;
        self.rate = rate;
    }
}

/// The largest speed from which decelerating by `a dt` per step stops
/// within `distance` (m): with `v = n a dt` the steps cover
/// `a dt² n (n + 1) / 2`, so `n = (√(1 + 8 d / (a dt²)) - 1) / 2`. This is the
/// discrete form of `√(2 a d)`, to which it tends as `dt → 0`; with it the
/// profile brakes at exactly `a` and arrives at rest instead of overshooting
/// the continuous curve.
fn braking_speed<T: Real>(distance: T, a: T, dt: T) -> T {
    if dt > T::zero() {
        let step = a * dt;
        let n =
            ((T::one() + T::lit(8.0) * distance / (step * dt)).fsqrt() - T::one()) / T::lit(2.0);
        step * n
    } else {
        (T::lit(2.0) * a * distance).fsqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: AltitudeLimits<f64> = AltitudeLimits {
        max_rate: 0.5,
        max_acceleration: 1.0,
        max_lead: 0.3,
        lead: Lead::Up,
    };

    #[test]
    fn free_profile_reaches_target_within_rate_and_acceleration_limits() {
        // A vehicle that is always exactly at the reference never pulls the leash.
        let mut f = AdaptiveAltitude::new(0.0, 0.0);
        let dt = 0.01;
        let mut prev = f;
        for _ in 0..1000 {
            f.step(dt, 2.0, &LIMITS, f.z(), f.rate());
            assert!(f.rate() <= 0.5 + 1e-12 && f.rate() >= 0.0);
            assert!(f.acceleration().abs() <= 1.0 + 1e-12);
            assert!(f.z() - prev.z() <= 0.5 * dt + 1e-12);
            prev = f;
        }
        assert_eq!(f.z(), 2.0);
        assert_eq!(f.rate(), 0.0);
    }

    #[test]
    fn profile_arrives_at_the_target_at_rest() {
        let mut f = AdaptiveAltitude::new(0.0, 0.0);
        let mut last_rate = 0.0;
        while f.z() < 1.5 {
            last_rate = f.rate();
            f.step(0.01, 1.5, &LIMITS, f.z(), f.rate());
        }
        // It arrives from a speed of at most two steps of braking (2 a dt),
        // so stopping there is no jump in velocity to speak of.
        assert!(last_rate <= 2.0 * 1.0 * 0.01 + 1e-9, "{last_rate}");
    }

    #[test]
    fn reference_waits_for_a_vehicle_stuck_on_the_ground() {
        let mut f = AdaptiveAltitude::new(0.0, 0.0);
        for _ in 0..500 {
            f.step(0.01, 2.0, &LIMITS, 0.0, 0.0);
            assert!(f.z() <= 0.3 + 1e-12);
        }
        assert!(f.z() > 0.25, "the reference leads by almost L: {}", f.z());
        assert!(f.rate().abs() < 1e-3);
    }

    #[test]
    fn leash_pulls_the_reference_back_to_a_sinking_vehicle() {
        let mut f = AdaptiveAltitude::new(1.0, 0.5);
        f.step(0.01, 2.0, &LIMITS, 0.5, -0.2);
        assert!((f.z() - 0.8).abs() < 1e-12);
        assert_eq!(f.rate(), 0.0);
    }
}
