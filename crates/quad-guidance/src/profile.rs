//! Smooth scalar profiles shared by the guidance segments: the
//! minimum-jerk (quintic) blend, the time scaling that starts and stops a
//! trajectory at rest, and angle wrapping.

use quad_control::Real;

/// Wraps an angle into (-π, π], rad (the yaw range of ARCHITECTURE.md).
/// A non-finite angle is returned unchanged.
pub fn wrap_angle<T: Real>(angle: T) -> T {
    if !angle.is_finite() {
        return angle;
    }
    let two_pi = T::PI() + T::PI();
    let mut w = angle - two_pi * ((angle + T::PI()) / two_pi).floor();
    if w <= -T::PI() {
        w = w + two_pi;
    }
    if w > T::PI() {
        w = w - two_pi;
    }
    w
}

/// The minimum-jerk blend `s(u) = 10u³ - 15u⁴ + 6u⁵` on `u ∈ [0, 1]` and its
/// first two derivatives `(s, ds/du, d²s/du²)`; `u` is clamped to `[0, 1]`.
///
/// `s` goes from 0 to 1 with zero first and second derivatives at both ends.
/// Its peaks are `ds/du = 15/8` at `u = 1/2` and `|d²s/du²| = 10/√3` at
/// `u = 1/2 ∓ √3/6`.
pub fn min_jerk<T: Real>(u: T) -> (T, T, T) {
    let u = u.fmax(T::zero()).fmin(T::one());
    let u2 = u * u;
    let u3 = u2 * u;
    let s = u3 * (T::lit(10.0) - T::lit(15.0) * u + T::lit(6.0) * u2);
    let ds = T::lit(30.0) * u2 * (T::one() - u) * (T::one() - u);
    let dds = T::lit(60.0) * u * (T::one() - u) * (T::one() - T::lit(2.0) * u);
    (s, ds, dds)
}

/// Peak of `ds/du` of [`min_jerk`]: 15/8.
pub(crate) const MIN_JERK_PEAK_RATE: f64 = 1.875;
/// Peak of `|d²s/du²|` of [`min_jerk`]: 10/√3.
pub(crate) const MIN_JERK_PEAK_ACCELERATION: f64 = 5.773_502_691_896_258;

/// Trajectory time `σ(t)` and its derivatives at one instant of a
/// [`TimeScaling`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ScaledTime<T> {
    /// Trajectory time σ, s.
    pub sigma: T,
    /// dσ/dt, dimensionless, in `[0, 1]`.
    pub rate: T,
    /// d²σ/dt², 1/s.
    pub acceleration: T,
}

/// Maps segment time `t ∈ [0, duration]` to trajectory time `σ` so that a
/// trajectory starts and ends at rest.
///
/// `dσ/dt` rises from 0 to 1 during the first `ramp` seconds along the
/// smoothstep `3u² - 2u³` (`u = t / ramp`), stays 1, and falls back to 0 in
/// the last `ramp` seconds; `d²σ/dt²` is continuous (peak `1.5 / ramp`), so
/// the reference's acceleration is continuous too. The total trajectory time
/// travelled is `duration - ramp`. With `ramp = 0`, `σ = t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeScaling<T> {
    duration: T,
    ramp: T,
}

impl<T: Real> TimeScaling<T> {
    /// A scaling over `duration` s with ramps of `ramp` s at each end. The
    /// ramp is clamped to `[0, duration / 2]`; a negative or non-finite
    /// duration counts as 0.
    pub fn new(duration: T, ramp: T) -> Self {
        let duration = if duration.is_finite() {
            duration.fmax(T::zero())
        } else {
            T::zero()
        };
        let ramp = if ramp.is_finite() { ramp } else { T::zero() };
        let ramp = ramp.fmax(T::zero()).fmin(duration / T::lit(2.0));
        Self { duration, ramp }
    }

    /// Segment duration, s.
    pub fn duration(&self) -> T {
        self.duration
    }

    /// Trajectory time travelled over the whole segment, `duration - ramp`, s.
    pub fn total(&self) -> T {
        self.duration - self.ramp
    }

    /// σ and its derivatives at segment time `t`, s (clamped to
    /// `[0, duration]`).
    pub fn sample(&self, t: T) -> ScaledTime<T> {
        let t = t.fmax(T::zero()).fmin(self.duration);
        let r = self.ramp;
        if r <= T::zero() {
            return ScaledTime {
                sigma: t,
                rate: T::one(),
                acceleration: T::zero(),
            };
        }
        let half = T::lit(0.5);
        let ramp_in = |u: T| {
            let u = u.fmax(T::zero()).fmin(T::one());
            let u2 = u * u;
            let sigma = r * u2 * u * (T::one() - half * u);
            let rate = u2 * (T::lit(3.0) - T::lit(2.0) * u);
            let acc = T::lit(6.0) * u * (T::one() - u) / r;
            (sigma, rate, acc)
        };
        if t < r {
            let (sigma, rate, acceleration) = ramp_in(t / r);
            ScaledTime {
                sigma,
                rate,
                acceleration,
            }
        } else if t <= self.duration - r {
            ScaledTime {
                sigma: half * r + (t - r),
                rate: T::one(),
                acceleration: T::zero(),
            }
        } else {
            let (sigma, rate, acc) = ramp_in((self.duration - t) / r);
            ScaledTime {
                sigma: self.total() - sigma,
                rate,
                acceleration: -acc,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_maps_into_half_open_interval() {
        let pi = core::f64::consts::PI;
        assert!((wrap_angle(pi) - pi).abs() < 1e-15);
        assert!((wrap_angle(-pi) - pi).abs() < 1e-15);
        assert!((wrap_angle(3.0 * pi / 2.0) + pi / 2.0).abs() < 1e-12);
        assert!((wrap_angle(-7.0 * pi + 0.25) - (-pi + 0.25)).abs() < 1e-12);
        assert!((wrap_angle(0.3_f32) - 0.3).abs() < 1e-7);
    }

    #[test]
    fn min_jerk_derivatives_match_finite_differences_and_peaks() {
        let h = 1e-6;
        let mut peak_rate: f64 = 0.0;
        let mut peak_acc: f64 = 0.0;
        for i in 1..1000 {
            let u = f64::from(i) / 1000.0;
            let (_, ds, dds) = min_jerk(u);
            let fd1 = (min_jerk(u + h).0 - min_jerk(u - h).0) / (2.0 * h);
            let fd2 = (min_jerk(u + h).1 - min_jerk(u - h).1) / (2.0 * h);
            assert!((ds - fd1).abs() < 1e-7, "u={u}");
            assert!((dds - fd2).abs() < 1e-6, "u={u}");
            peak_rate = peak_rate.fmax(ds);
            peak_acc = peak_acc.fmax(dds.abs());
        }
        assert_eq!(min_jerk(0.0), (0.0, 0.0, 0.0));
        assert_eq!(min_jerk(1.0_f64).0, 1.0);
        assert!((peak_rate - MIN_JERK_PEAK_RATE).abs() < 1e-9);
        assert!(peak_acc <= MIN_JERK_PEAK_ACCELERATION + 1e-12);
        assert!(peak_acc > MIN_JERK_PEAK_ACCELERATION - 1e-3);
    }

    #[test]
    fn time_scaling_starts_and_ends_at_rest_with_consistent_derivatives() {
        let s = TimeScaling::new(10.0_f64, 2.0);
        let start = s.sample(0.0);
        let end = s.sample(10.0);
        assert_eq!(
            (start.sigma, start.rate, start.acceleration),
            (0.0, 0.0, 0.0)
        );
        assert!((end.sigma - 8.0).abs() < 1e-12);
        assert!(end.rate.abs() < 1e-15 && end.acceleration.abs() < 1e-15);
        let h = 1e-6;
        for i in 1..1000 {
            let t = f64::from(i) / 100.0;
            let c = s.sample(t);
            let fd1 = (s.sample(t + h).sigma - s.sample(t - h).sigma) / (2.0 * h);
            let fd2 = (s.sample(t + h).rate - s.sample(t - h).rate) / (2.0 * h);
            assert!((c.rate - fd1).abs() < 1e-7, "t={t}");
            assert!((c.acceleration - fd2).abs() < 1e-6, "t={t}");
            assert!((0.0..=1.0).contains(&c.rate));
        }
    }
}
