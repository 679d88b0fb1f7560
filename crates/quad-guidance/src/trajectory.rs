//! Closed-form trajectories: circle, helix and figure-eight (lemniscate of
//! Gerono), with analytic velocity, acceleration and jerk, and the yaw
//! policies that go with them.
//!
//! Positions are in the world frame of ARCHITECTURE.md (z up), m; time `t`
//! is the trajectory's own time, s, starting at 0.

use super::mission::{MissionError, check_finite, check_positive};
use super::profile::{ScaledTime, wrap_angle};
use quad_control::PositionReference;
use quad_control::Real;

/// A horizontal circle at constant altitude:
/// `p(t) = (cx + r cos θ, cy + r sin θ, z)`, `θ = θ₀ + ω t`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Circle<T> {
    /// Centre `[x, y]` in the world frame, m.
    pub centre: [T; 2],
    /// Altitude z of the circle, m (typically 0.5 to 5).
    pub altitude: T,
    /// Radius r, m (> 0, typically 0.5 to 3).
    pub radius: T,
    /// Angular rate ω, rad/s, non-zero; positive is counter-clockwise seen
    /// from above. The period is `2π / |ω|`; the speed `r |ω|`.
    pub angular_rate: T,
    /// Phase θ₀ at `t = 0`, rad: the trajectory starts at
    /// `centre + r (cos θ₀, sin θ₀)`.
    pub phase: T,
}

impl<T: Real> Circle<T> {
    /// A circle flown once every `period` s (counter-clockwise for a
    /// positive period, clockwise for a negative one).
    pub fn with_period(centre: [T; 2], altitude: T, radius: T, period: T, phase: T) -> Self {
        Self {
            centre,
            altitude,
            radius,
            angular_rate: (T::PI() + T::PI()) / period,
            phase,
        }
    }

    /// Time for one revolution, `2π / |ω|`, s.
    pub fn period(&self) -> T {
        (T::PI() + T::PI()) / self.angular_rate.abs()
    }

    /// Checks the parameters; `names` are the field names reported.
    fn validate(&self, names: [&'static str; 6]) -> Result<(), MissionError> {
        check_finite(names[0], self.centre[0])?;
        check_finite(names[1], self.centre[1])?;
        check_finite(names[2], self.altitude)?;
        check_positive(names[3], self.radius)?;
        check_nonzero(names[4], self.angular_rate)?;
        check_finite(names[5], self.phase)
    }

    fn sample(&self, t: T) -> PathSample<T> {
        let w = self.angular_rate;
        let r = self.radius;
        let (s, c) = (self.phase + w * t).sincos();
        let w2 = w * w;
        PathSample {
            position: [
                self.centre[0] + r * c,
                self.centre[1] + r * s,
                self.altitude,
            ],
            velocity: [-r * w * s, r * w * c, T::zero()],
            acceleration: [-r * w2 * c, -r * w2 * s, T::zero()],
            jerk: [r * w2 * w * s, -r * w2 * w * c, T::zero()],
        }
    }
}

/// A [`Circle`] with a constant climb: `z(t) = altitude + climb_rate · t`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Helix<T> {
    /// The horizontal motion; `circle.altitude` is the altitude at `t = 0`, m.
    pub circle: Circle<T>,
    /// Vertical speed ż, m/s (any sign, typically within ±0.5); the helix
    /// rises `climb_rate · period` per turn.
    pub climb_rate: T,
}

/// A figure-eight, the lemniscate of Gerono:
/// `x = cx + a sin θ`, `y = cy + a sin θ cos θ = cy + (a/2) sin 2θ`,
/// `θ = θ₀ + ω t`, at constant altitude.
///
/// Its long axis is along world x with extents `cx ± a`; across it the
/// extents are `cy ± a/2`. It passes through the centre at `θ = 0` and
/// `θ = π` (with the lobes crossing there) and closes once every `2π / |ω|`.
/// Its horizontal velocity never vanishes (`ẋ = 0` needs `cos θ = 0`, where
/// `ẏ = aω cos 2θ = -aω`), so the facing-velocity yaw is always defined.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Lemniscate<T> {
    /// Centre `[x, y]` (the crossing point), m.
    pub centre: [T; 2],
    /// Altitude z, m.
    pub altitude: T,
    /// Half-width a along x, m (> 0, typically 1 to 3).
    pub half_width: T,
    /// Angular rate ω of the parameter θ, rad/s, non-zero. Peak speed is
    /// `a |ω| √2` (at the centre).
    pub angular_rate: T,
    /// Phase θ₀ at `t = 0`, rad; 0 starts at the centre heading +x (for ω > 0).
    pub phase: T,
}

impl<T: Real> Lemniscate<T> {
    /// Time for one full figure-eight, `2π / |ω|`, s.
    pub fn period(&self) -> T {
        (T::PI() + T::PI()) / self.angular_rate.abs()
    }

    fn sample(&self, t: T) -> PathSample<T> {
        let a = self.half_width;
        let w = self.angular_rate;
        let th = self.phase + w * t;
        let (s1, c1) = th.sincos();
        let (s2, c2) = (th + th).sincos();
        let half = T::lit(0.5);
        let w2 = w * w;
        let w3 = w2 * w;
        PathSample {
            position: [
                self.centre[0] + a * s1,
                self.centre[1] + half * a * s2,
                self.altitude,
            ],
            velocity: [a * w * c1, a * w * c2, T::zero()],
            acceleration: [-a * w2 * s1, -T::lit(2.0) * a * w2 * s2, T::zero()],
            jerk: [-a * w3 * c1, -T::lit(4.0) * a * w3 * c2, T::zero()],
        }
    }
}

/// Position and its first three time derivatives on a trajectory, world
/// frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathSample<T> {
    /// Position `[x, y, z]`, m.
    pub position: [T; 3],
    /// Velocity, m/s.
    pub velocity: [T; 3],
    /// Acceleration, m/s².
    pub acceleration: [T; 3],
    /// Jerk, m/s³ (used for the yaw acceleration of [`YawPolicy::FaceVelocity`]).
    pub jerk: [T; 3],
}

/// How the yaw reference is chosen along a trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum YawPolicy<T> {
    /// Constant yaw ψ, rad.
    Fixed(T),
    /// Keep the yaw the previous segment left (constant).
    Keep,
    /// Nose along the horizontal velocity: `ψ = atan2(ẏ, ẋ)`, with
    /// `ψ̇ = (ẋÿ - ẏẍ) / (ẋ² + ẏ²)` and its exact derivative as ψ̈ (from the
    /// jerk). The heading of the path's tangent is used, so it is defined
    /// even where a time scaling brings the speed to zero. Where the path's
    /// horizontal velocity itself vanishes (never for the shapes here) the
    /// rates are set to zero. ψ is wrapped into (-π, π], so it jumps by 2π
    /// when a circle crosses ψ = π: the controller takes the yaw error
    /// modulo 2π.
    FaceVelocity,
}

/// A closed-form trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Trajectory<T> {
    /// Horizontal circle.
    Circle(Circle<T>),
    /// Climbing (or descending) circle.
    Helix(Helix<T>),
    /// Figure-eight (lemniscate of Gerono).
    Lemniscate(Lemniscate<T>),
}

fn check_nonzero<T: Real>(field: &'static str, v: T) -> Result<(), MissionError> {
    check_finite(field, v)?;
    if v == T::zero() {
        return Err(MissionError::InvalidParameter {
            field,
            value: 0.0,
            requirement: "must be non-zero",
        });
    }
    Ok(())
}

impl<T: Real> Trajectory<T> {
    /// Position, velocity, acceleration and jerk at trajectory time `t`, s.
    pub fn sample(&self, t: T) -> PathSample<T> {
        match self {
            Trajectory::Circle(c) => c.sample(t),
            Trajectory::Helix(h) => {
                let mut s = h.circle.sample(t);
                s.position[2] = h.circle.altitude + h.climb_rate * t;
                s.velocity[2] = h.climb_rate;
                s
            }
            Trajectory::Lemniscate(l) => l.sample(t),
        }
    }

    /// The reference at trajectory time `t`, s, without time scaling.
    /// `kept_yaw` (rad) is the yaw used by [`YawPolicy::Keep`].
    pub fn reference(&self, t: T, yaw: YawPolicy<T>, kept_yaw: T) -> PositionReference<T> {
        self.scaled_reference(
            ScaledTime {
                sigma: t,
                rate: T::one(),
                acceleration: T::zero(),
            },
            yaw,
            kept_yaw,
        )
    }

    /// The reference at trajectory time `σ = time.sigma` travelled at rate
    /// `σ̇` with `σ̈`: `p = P(σ)`, `v = P'(σ) σ̇`, `a = P''(σ) σ̇² + P'(σ) σ̈`
    /// (and the same chain rule for the yaw).
    pub fn scaled_reference(
        &self,
        time: ScaledTime<T>,
        yaw: YawPolicy<T>,
        kept_yaw: T,
    ) -> PositionReference<T> {
        let p = self.sample(time.sigma);
        let rate = time.rate;
        let rate2 = rate * rate;
        let mut velocity = [T::zero(); 3];
        let mut acceleration = [T::zero(); 3];
        for i in 0..3 {
            velocity[i] = p.velocity[i] * rate;
            acceleration[i] = p.acceleration[i] * rate2 + p.velocity[i] * time.acceleration;
        }
        let (psi, dpsi, ddpsi) = match yaw {
            YawPolicy::Fixed(psi) => (wrap_angle(psi), T::zero(), T::zero()),
            YawPolicy::Keep => (wrap_angle(kept_yaw), T::zero(), T::zero()),
            YawPolicy::FaceVelocity => {
                let (psi, d1, d2) = heading(&p);
                (psi, d1 * rate, d2 * rate2 + d1 * time.acceleration)
            }
        };
        PositionReference {
            position: p.position,
            velocity,
            acceleration,
            yaw: psi,
            yaw_rate: dpsi,
            yaw_acceleration: ddpsi,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), MissionError> {
        match self {
            Trajectory::Circle(c) => c.validate([
                "Circle.centre[0]",
                "Circle.centre[1]",
                "Circle.altitude",
                "Circle.radius",
                "Circle.angular_rate",
                "Circle.phase",
            ]),
            Trajectory::Helix(h) => {
                h.circle.validate([
                    "Helix.circle.centre[0]",
                    "Helix.circle.centre[1]",
                    "Helix.circle.altitude",
                    "Helix.circle.radius",
                    "Helix.circle.angular_rate",
                    "Helix.circle.phase",
                ])?;
                check_finite("Helix.climb_rate", h.climb_rate)
            }
            Trajectory::Lemniscate(l) => {
                check_finite("Lemniscate.centre[0]", l.centre[0])?;
                check_finite("Lemniscate.centre[1]", l.centre[1])?;
                check_finite("Lemniscate.altitude", l.altitude)?;
                check_positive("Lemniscate.half_width", l.half_width)?;
                check_nonzero("Lemniscate.angular_rate", l.angular_rate)?;
                check_finite("Lemniscate.phase", l.phase)
            }
        }
    }
}

/// Heading of the horizontal velocity and its first two time derivatives.
fn heading<T: Real>(p: &PathSample<T>) -> (T, T, T) {
    let [vx, vy, _] = p.velocity;
    let [ax, ay, _] = p.acceleration;
    let [jx, jy, _] = p.jerk;
    let psi = vy.fatan2(vx);
    let n = vx * vx + vy * vy;
    if n.is_nan() || n <= T::epsilon() {
        return (psi, T::zero(), T::zero());
    }
    let c = vx * ay - vy * ax;
    let dc = vx * jy - vy * jx;
    let dn = T::lit(2.0) * (vx * ax + vy * ay);
    (psi, c / n, (dc * n - c * dn) / (n * n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    fn circle() -> Circle<f64> {
        Circle {
            centre: [1.0, -2.0],
            altitude: 1.5,
            radius: 2.0,
            angular_rate: 0.8,
            phase: 0.3,
        }
    }

    fn all() -> [Trajectory<f64>; 4] {
        let c = circle();
        [
            Trajectory::Circle(c),
            Trajectory::Circle(Circle {
                angular_rate: -1.3,
                ..c
            }),
            Trajectory::Helix(Helix {
                circle: c,
                climb_rate: 0.25,
            }),
            Trajectory::Lemniscate(Lemniscate {
                centre: [0.5, 0.5],
                altitude: 2.0,
                half_width: 1.5,
                angular_rate: 0.7,
                phase: 0.1,
            }),
        ]
    }

    /// Central difference of `f` at `t` with step `h`.
    fn fd(f: impl Fn(f64) -> f64, t: f64, h: f64) -> f64 {
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    #[test]
    fn velocity_acceleration_and_jerk_match_central_differences() {
        let h = 1e-5;
        for traj in all() {
            for k in 0..200 {
                let t = f64::from(k) * 0.05;
                let s = traj.sample(t);
                for i in 0..3 {
                    let v = fd(|t| traj.sample(t).position[i], t, h);
                    let a = fd(|t| traj.sample(t).velocity[i], t, h);
                    let j = fd(|t| traj.sample(t).acceleration[i], t, h);
                    assert!((s.velocity[i] - v).abs() < 1e-8, "{traj:?} t={t} axis {i}");
                    assert!(
                        (s.acceleration[i] - a).abs() < 1e-8,
                        "{traj:?} t={t} axis {i}"
                    );
                    assert!((s.jerk[i] - j).abs() < 1e-8, "{traj:?} t={t} axis {i}");
                }
            }
        }
    }

    #[test]
    fn facing_velocity_yaw_rate_and_acceleration_match_central_differences() {
        let h = 1e-5;
        let yaw = |traj: &Trajectory<f64>, t: f64| traj.reference(t, YawPolicy::FaceVelocity, 0.0);
        for traj in all() {
            for k in 0..200 {
                let t = f64::from(k) * 0.05;
                let r = yaw(&traj, t);
                // Differences of the wrapped yaw are themselves wrapped.
                let d1 = wrap_angle(yaw(&traj, t + h).yaw - yaw(&traj, t - h).yaw) / (2.0 * h);
                let d2 = fd(|t| yaw(&traj, t).yaw_rate, t, h);
                assert!((r.yaw_rate - d1).abs() < 1e-7, "{traj:?} t={t}");
                assert!((r.yaw_acceleration - d2).abs() < 1e-6, "{traj:?} t={t}");
                let v = traj.sample(t).velocity;
                assert!((r.yaw - v[1].atan2(v[0])).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn time_scaled_reference_derivatives_match_central_differences() {
        use super::super::profile::TimeScaling;
        let scaling = TimeScaling::new(12.0, 3.0);
        let h = 1e-5;
        for traj in all() {
            let r = |t: f64| traj.scaled_reference(scaling.sample(t), YawPolicy::FaceVelocity, 0.0);
            // Off the ramp ends (t = 3, 9 s), where the jerk has a kink.
            for k in 1..240 {
                let t = f64::from(k) * 0.05 - 0.0123;
                let c = r(t);
                for i in 0..3 {
                    let v = fd(|t| r(t).position[i], t, h);
                    let a = fd(|t| r(t).velocity[i], t, h);
                    assert!((c.velocity[i] - v).abs() < 1e-7, "{traj:?} t={t}");
                    assert!((c.acceleration[i] - a).abs() < 1e-6, "{traj:?} t={t}");
                }
                let dpsi = wrap_angle(r(t + h).yaw - r(t - h).yaw) / (2.0 * h);
                assert!((c.yaw_rate - dpsi).abs() < 1e-6, "{traj:?} t={t}");
                let ddpsi = fd(|t| r(t).yaw_rate, t, h);
                assert!((c.yaw_acceleration - ddpsi).abs() < 1e-5, "{traj:?} t={t}");
            }
            let start = r(0.0);
            let end = r(12.0);
            assert!(
                start
                    .velocity
                    .iter()
                    .chain(&end.velocity)
                    .all(|v| v.abs() < 1e-15)
            );
        }
    }

    #[test]
    fn circle_keeps_its_radius_and_closes_after_one_period() {
        let c = Circle::<f64>::with_period([1.0, -2.0], 1.5, 2.0, 5.0, 0.3);
        assert!((c.period() - 5.0).abs() < 1e-12);
        assert!((c.angular_rate - 2.0 * PI / 5.0).abs() < 1e-12);
        let traj = Trajectory::Circle(c);
        let p0 = traj.sample(0.0).position;
        assert!((p0[0] - (1.0 + 2.0 * 0.3_f64.cos())).abs() < 1e-12);
        for k in 0..100 {
            let s = traj.sample(f64::from(k) * 0.137);
            let r = (s.position[0] - 1.0).hypot(s.position[1] + 2.0);
            assert!((r - 2.0).abs() < 1e-12);
            assert_eq!(s.position[2], 1.5);
            let speed = s.velocity[0].hypot(s.velocity[1]);
            assert!((speed - 2.0 * 2.0 * PI / 5.0).abs() < 1e-12);
        }
        let p1 = traj.sample(5.0).position;
        assert!((p1[0] - p0[0]).abs() < 1e-12 && (p1[1] - p0[1]).abs() < 1e-12);
        // A quarter period later the point has turned by +90° (counter-clockwise).
        let q = traj.sample(1.25).position;
        let turned = (q[1] + 2.0).atan2(q[0] - 1.0) - (p0[1] + 2.0).atan2(p0[0] - 1.0);
        assert!((wrap_angle(turned) - PI / 2.0).abs() < 1e-12);
    }

    #[test]
    fn helix_climbs_at_its_climb_rate() {
        let h = Helix {
            circle: circle(),
            climb_rate: 0.25,
        };
        let traj = Trajectory::Helix(h);
        let period = h.circle.period();
        let a = traj.sample(1.0);
        let b = traj.sample(1.0 + period);
        assert!((b.position[2] - a.position[2] - 0.25 * period).abs() < 1e-12);
        assert!((b.position[0] - a.position[0]).abs() < 1e-12);
        assert_eq!(a.velocity[2], 0.25);
        assert_eq!(a.acceleration[2], 0.0);
        assert!((traj.sample(0.0).position[2] - 1.5).abs() < 1e-15);
    }

    #[test]
    fn lemniscate_crosses_its_centre_and_spans_plus_minus_a() {
        let l = Lemniscate::<f64> {
            centre: [0.5, 0.5],
            altitude: 2.0,
            half_width: 1.5,
            angular_rate: 0.7,
            phase: 0.0,
        };
        let traj = Trajectory::Lemniscate(l);
        let period = l.period();
        for t in [0.0, period / 2.0, period] {
            let p = traj.sample(t).position;
            assert!((p[0] - 0.5).abs() < 1e-12 && (p[1] - 0.5).abs() < 1e-12);
        }
        let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for k in 0..=4000 {
            let p = traj.sample(period * f64::from(k) / 4000.0).position;
            xmin = xmin.fmin(p[0]);
            xmax = xmax.fmax(p[0]);
            ymin = ymin.fmin(p[1]);
            ymax = ymax.fmax(p[1]);
            // Implicit form of Gerono's lemniscate: x⁴ = a² (x² - y²).
            let (x, y) = (p[0] - 0.5, p[1] - 0.5);
            assert!((x.powi(4) - 1.5f64.powi(2) * (x * x - y * y)).abs() < 1e-12);
            assert_eq!(p[2], 2.0);
        }
        assert!((xmax - 2.0).abs() < 1e-9 && (xmin + 1.0).abs() < 1e-9);
        assert!((ymax - 1.25).abs() < 1e-6 && (ymin + 0.25).abs() < 1e-6);
        // At the centre the path crosses at ±45° heading (ẋ = aω, ẏ = aω).
        let v = traj.sample(0.0).velocity;
        assert!((v[1].atan2(v[0]) - PI / 4.0).abs() < 1e-12);
    }

    #[test]
    fn f32_trajectories_agree_with_f64() {
        let c32 = Circle::<f32> {
            centre: [1.0, -2.0],
            altitude: 1.5,
            radius: 2.0,
            angular_rate: 0.8,
            phase: 0.3,
        };
        let l32 = Lemniscate::<f32> {
            centre: [0.5, 0.5],
            altitude: 2.0,
            half_width: 1.5,
            angular_rate: 0.7,
            phase: 0.1,
        };
        let t32 = [
            Trajectory::Circle(c32),
            Trajectory::Helix(Helix {
                circle: c32,
                climb_rate: 0.25,
            }),
            Trajectory::Lemniscate(l32),
        ];
        let t64 = [all()[0], all()[2], all()[3]];
        for (a, b) in t32.iter().zip(&t64) {
            for k in 0..50 {
                let t = f64::from(k) * 0.2;
                let ra = a.reference(t as f32, YawPolicy::FaceVelocity, 0.0);
                let rb = b.reference(t, YawPolicy::FaceVelocity, 0.0);
                for i in 0..3 {
                    assert!((f64::from(ra.position[i]) - rb.position[i]).abs() < 1e-5);
                    assert!((f64::from(ra.velocity[i]) - rb.velocity[i]).abs() < 1e-5);
                    assert!((f64::from(ra.acceleration[i]) - rb.acceleration[i]).abs() < 1e-5);
                }
                assert!(wrap_angle(f64::from(ra.yaw) - rb.yaw).abs() < 1e-5);
                assert!((f64::from(ra.yaw_rate) - rb.yaw_rate).abs() < 1e-4);
            }
        }
    }
}
