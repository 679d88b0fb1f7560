//! Waypoints and the minimum-jerk move that flies from one point to the
//! next: straight line, starting and ending at rest, duration chosen from
//! speed, acceleration and yaw-rate limits.

use super::mission::{MissionError, check_finite, check_positive};
use super::profile::{MIN_JERK_PEAK_ACCELERATION, MIN_JERK_PEAK_RATE, min_jerk, wrap_angle};
use quad_control::PositionReference;
use quad_control::Real;

/// A point to fly to.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Waypoint<T> {
    /// Position `[x, y, z]` in the world frame, m.
    pub position: [T; 3],
    /// Yaw to reach there, rad; `None` keeps the yaw the previous segment
    /// left.
    pub yaw: Option<T>,
}

impl<T: Real> Waypoint<T> {
    /// A waypoint at `position` (m) keeping the current yaw.
    pub fn at(position: [T; 3]) -> Self {
        Self {
            position,
            yaw: None,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), MissionError> {
        check_finite("Waypoint.position[0]", self.position[0])?;
        check_finite("Waypoint.position[1]", self.position[1])?;
        check_finite("Waypoint.position[2]", self.position[2])?;
        match self.yaw {
            Some(yaw) => check_finite("Waypoint.yaw", yaw),
            None => Ok(()),
        }
    }
}

/// Limits a [`MinJerkMove`] respects along its path.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MotionLimits<T> {
    /// Peak speed along the path, m/s (> 0; default 1 m/s, a conservative
    /// indoor value, not from the paper).
    pub speed: T,
    /// Peak acceleration along the path, m/s² (> 0; default 1 m/s²).
    pub acceleration: T,
    /// Peak yaw rate, rad/s (> 0; default 1 rad/s).
    pub yaw_rate: T,
}

impl<T: Real> Default for MotionLimits<T> {
    fn default() -> Self {
        Self {
            speed: T::one(),
            acceleration: T::one(),
            yaw_rate: T::one(),
        }
    }
}

impl<T: Real> MotionLimits<T> {
    pub(crate) fn validate(&self, names: [&'static str; 3]) -> Result<(), MissionError> {
        check_positive(names[0], self.speed)?;
        check_positive(names[1], self.acceleration)?;
        check_positive(names[2], self.yaw_rate)
    }
}

/// A straight-line minimum-jerk move `p(t) = p₀ + (p₁ - p₀) s(t / T)` with
/// the quintic `s` of [`min_jerk`](super::profile::min_jerk): zero velocity
/// and acceleration at both ends, and the yaw turning the short way round
/// with the same blend.
///
/// The duration is the shortest for which the peaks stay within the limits:
/// `T = max(15/8 · D / v_max, √(10/√3 · D / a_max), 15/8 · |Δψ| / ψ̇_max)`,
/// with `D = |p₁ - p₀|`. A move of zero length and zero turn has `T = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinJerkMove<T> {
    start: [T; 3],
    delta: [T; 3],
    yaw_start: T,
    yaw_delta: T,
    duration: T,
}

impl<T: Real> MinJerkMove<T> {
    /// The move from `from` (m) with yaw `from_yaw` (rad) to `to` (m) with
    /// yaw `to_yaw` (rad) within `limits`.
    pub fn new(from: [T; 3], from_yaw: T, to: [T; 3], to_yaw: T, limits: &MotionLimits<T>) -> Self {
        let delta = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
        let distance = (delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2]).fsqrt();
        let yaw_delta = wrap_angle(to_yaw - from_yaw);
        let rate = T::lit(MIN_JERK_PEAK_RATE);
        let by_speed = rate * distance / limits.speed;
        let by_acc = (T::lit(MIN_JERK_PEAK_ACCELERATION) * distance / limits.acceleration).fsqrt();
        let by_yaw = rate * yaw_delta.abs() / limits.yaw_rate;
        let duration = by_speed.fmax(by_acc).fmax(by_yaw);
        let duration = if duration.is_finite() {
            duration
        } else {
            T::zero()
        };
        Self {
            start: from,
            delta,
            yaw_start: from_yaw,
            yaw_delta,
            duration,
        }
    }

    /// Duration of the move, s.
    pub fn duration(&self) -> T {
        self.duration
    }

    /// End point, m.
    pub fn end(&self) -> [T; 3] {
        [
            self.start[0] + self.delta[0],
            self.start[1] + self.delta[1],
            self.start[2] + self.delta[2],
        ]
    }

    /// End yaw, rad, wrapped into (-π, π].
    pub fn end_yaw(&self) -> T {
        wrap_angle(self.yaw_start + self.yaw_delta)
    }

    /// The reference `t` s after the start of the move (clamped to
    /// `[0, duration]`; at rest at the end point afterwards).
    pub fn sample(&self, t: T) -> PositionReference<T> {
        if self.duration <= T::zero() || t >= self.duration {
            return PositionReference {
                position: self.end(),
                yaw: self.end_yaw(),
                ..Default::default()
            };
        }
        let d = self.duration;
        let (s, ds, dds) = min_jerk(t / d);
        let ds = ds / d;
        let dds = dds / (d * d);
        let mut r = PositionReference::default();
        for i in 0..3 {
            r.position[i] = self.start[i] + self.delta[i] * s;
            r.velocity[i] = self.delta[i] * ds;
            r.acceleration[i] = self.delta[i] * dds;
        }
        r.yaw = wrap_angle(self.yaw_start + self.yaw_delta * s);
        r.yaw_rate = self.yaw_delta * ds;
        r.yaw_acceleration = self.yaw_delta * dds;
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn norm(v: [f64; 3]) -> f64 {
        (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).fsqrt()
    }

    #[test]
    fn move_starts_and_ends_at_rest_at_the_given_points() {
        let limits = MotionLimits {
            speed: 0.8,
            acceleration: 2.0,
            yaw_rate: 1.0,
        };
        let m = MinJerkMove::new([1.0, 2.0, 1.0], 0.0, [4.0, -2.0, 2.5], 1.0, &limits);
        let a = m.sample(0.0);
        let b = m.sample(m.duration());
        assert_eq!(a.position, [1.0, 2.0, 1.0]);
        assert_eq!(a.velocity, [0.0; 3]);
        assert_eq!(a.acceleration, [0.0; 3]);
        assert!(
            norm([
                b.position[0] - 4.0,
                b.position[1] + 2.0,
                b.position[2] - 2.5
            ]) < 1e-12
        );
        assert_eq!(b.velocity, [0.0; 3]);
        assert!((b.yaw - 1.0).abs() < 1e-12);
        // Just before the end the velocity is already near zero (continuity).
        let c = m.sample(m.duration() - 1e-6);
        assert!(norm(c.velocity) < 1e-9);
    }

    #[test]
    fn move_never_exceeds_its_speed_and_acceleration_limits() {
        for (vmax, amax) in [(0.5, 10.0), (5.0, 0.3), (1.0, 1.0)] {
            let limits = MotionLimits {
                speed: vmax,
                acceleration: amax,
                yaw_rate: 10.0,
            };
            let m = MinJerkMove::new([0.0; 3], 0.0, [3.0, 4.0, 0.0], 0.0, &limits);
            let (mut vpeak, mut apeak) = (0.0_f64, 0.0_f64);
            for k in 0..=10_000 {
                let r = m.sample(m.duration() * f64::from(k) / 10_000.0);
                vpeak = vpeak.fmax(norm(r.velocity));
                apeak = apeak.fmax(norm(r.acceleration));
            }
            assert!(vpeak <= vmax * (1.0 + 1e-12), "{vpeak} > {vmax}");
            assert!(apeak <= amax * (1.0 + 1e-12), "{apeak} > {amax}");
            // One of the two limits is reached (the duration is the shortest).
            assert!(vpeak > vmax * 0.999 || apeak > amax * 0.999);
        }
    }

    #[test]
    fn move_is_continuous_and_its_derivatives_match_finite_differences() {
        let m = MinJerkMove::<f64>::new(
            [0.0; 3],
            3.0,
            [2.0, 1.0, -1.0],
            -3.0,
            &MotionLimits::default(),
        );
        // The yaw turns the short way: from 3 to -3 rad is +0.283 rad.
        assert!((m.end_yaw() + 3.0).abs() < 1e-12);
        let h = 1e-6;
        let mut prev = m.sample(0.0);
        let dt = m.duration() / 1000.0;
        for k in 1..1000 {
            let t = f64::from(k) * dt;
            let r = m.sample(t);
            for i in 0..3 {
                let v = (m.sample(t + h).position[i] - m.sample(t - h).position[i]) / (2.0 * h);
                let a = (m.sample(t + h).velocity[i] - m.sample(t - h).velocity[i]) / (2.0 * h);
                assert!((r.velocity[i] - v).abs() < 1e-7);
                assert!((r.acceleration[i] - a).abs() < 1e-6);
            }
            let dyaw = wrap_angle(m.sample(t + h).yaw - m.sample(t - h).yaw) / (2.0 * h);
            assert!((r.yaw_rate - dyaw).abs() < 1e-7);
            assert!(r.yaw_rate > 0.0);
            let step = norm([
                r.position[0] - prev.position[0],
                r.position[1] - prev.position[1],
                r.position[2] - prev.position[2],
            ]);
            assert!(step <= 1.0 * dt * (1.0 + 1e-9));
            prev = r;
        }
    }

    #[test]
    fn zero_length_move_takes_no_time() {
        let m = MinJerkMove::new([1.0_f32; 3], 0.5, [1.0; 3], 0.5, &MotionLimits::default());
        assert_eq!(m.duration(), 0.0);
        let r = m.sample(0.0);
        assert_eq!(r.position, [1.0; 3]);
        assert_eq!(r.velocity, [0.0; 3]);
    }
}
