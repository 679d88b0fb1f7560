//! Autonomous landing: the altitude reference descends at a limited rate,
//! slower near the ground, adapted to the vehicle ([`AdaptiveAltitude`] with
//! the leash below the vehicle), until touchdown is detected; the guidance
//! then cuts the motors.
//!
//! The ground is the plane `z = 0` (ARCHITECTURE.md). The reference descends
//! towards `z = -max_lead`: on the ground the leash holds it `max_lead` below
//! the vehicle, so the altitude loop keeps pressing the vehicle down gently
//! rather than lifting it off again, until the motors are cut.

use super::altitude::{AdaptiveAltitude, AltitudeLimits, Lead};
use super::mission::{MissionError, check_non_negative, check_positive};
use quad_control::PositionReference;
use quad_control::{Measurement, Real};

/// Parameters of a landing segment.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Land<T> {
    /// Largest descent rate, m/s (> 0; default 0.5 m/s).
    pub descent_rate: T,
    /// Descent rate below `final_height`, m/s (> 0, at most `descent_rate`;
    /// default 0.2 m/s, a gentle touchdown).
    pub final_descent_rate: T,
    /// Height of z_d above the ground below which the final rate applies, m
    /// (≥ 0; default 0.5 m, about where the ground effect sets in for a
    /// small quadrotor). The descent brakes at `acceleration` so that it
    /// reaches the final rate there: `|ż_d| ≤ √(v_f² + 2a (z_d - h_f))`.
    pub final_height: T,
    /// Largest |z̈_d|, m/s² (> 0; default 1 m/s²).
    pub acceleration: T,
    /// Leash: the most z_d may lie below the measured altitude, m (> 0;
    /// default 0.3 m).
    pub max_lead: T,
    /// Touchdown needs the measured altitude at most this, m (≥ 0; default
    /// 0.05 m) ...
    pub touchdown_height: T,
    /// ... and |vertical speed| at most this, m/s (> 0; default 0.1 m/s) ...
    pub touchdown_speed: T,
    /// ... both for this long, s (≥ 0; default 0.5 s).
    pub touchdown_time: T,
}

impl<T: Real> Default for Land<T> {
    fn default() -> Self {
        Self {
            descent_rate: T::lit(0.5),
            final_descent_rate: T::lit(0.2),
            final_height: T::lit(0.5),
            acceleration: T::one(),
            max_lead: T::lit(0.3),
            touchdown_height: T::lit(0.05),
            touchdown_speed: T::lit(0.1),
            touchdown_time: T::lit(0.5),
        }
    }
}

impl<T: Real> Land<T> {
    pub(crate) fn validate(&self) -> Result<(), MissionError> {
        check_positive("Land.descent_rate", self.descent_rate)?;
        check_positive("Land.final_descent_rate", self.final_descent_rate)?;
        if self.final_descent_rate > self.descent_rate {
            return Err(MissionError::InvalidParameter {
                field: "Land.final_descent_rate",
                value: self.final_descent_rate.to_f64_lossy(),
                requirement: "must be at most `Land.descent_rate`",
            });
        }
        check_non_negative("Land.final_height", self.final_height)?;
        check_positive("Land.acceleration", self.acceleration)?;
        check_positive("Land.max_lead", self.max_lead)?;
        check_non_negative("Land.touchdown_height", self.touchdown_height)?;
        check_positive("Land.touchdown_speed", self.touchdown_speed)?;
        check_non_negative("Land.touchdown_time", self.touchdown_time)
    }

    /// The rate limit at reference altitude `z` (m), m/s.
    fn rate_limit(&self, z: T) -> T {
        let above = (z - self.final_height).fmax(T::zero());
        let braking = (self.final_descent_rate * self.final_descent_rate
            + T::lit(2.0) * self.acceleration * above)
            .fsqrt();
        self.descent_rate.fmin(braking)
    }
}

/// What a landing step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LandStatus<T> {
    /// Still descending: fly this reference.
    Descending(PositionReference<T>),
    /// Touchdown detected: cut the motors.
    Touchdown,
}

/// A landing in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LandRun<T> {
    config: Land<T>,
    altitude: AdaptiveAltitude<T>,
    hold: [T; 2],
    yaw: T,
    still: T,
}

impl<T: Real> LandRun<T> {
    /// Starts from `position` (m) and `yaw` (rad), the reference the previous
    /// segment left, at rest; x, y and yaw are held.
    pub fn start(config: Land<T>, position: [T; 3], yaw: T) -> Self {
        Self {
            config,
            altitude: AdaptiveAltitude::new(position[2], T::zero()),
            hold: [position[0], position[1]],
            yaw,
            still: T::zero(),
        }
    }

    /// Advances by `dt` s.
    pub fn step(&mut self, dt: T, meas: &Measurement<T>) -> LandStatus<T> {
        let c = &self.config;
        let (z, vz) = (meas.position[2], meas.velocity[2]);
        let limits = AltitudeLimits {
            max_rate: c.rate_limit(self.altitude.z()),
            max_acceleration: c.acceleration,
            max_lead: c.max_lead,
            lead: Lead::Down,
        };
        self.altitude.step(dt, -c.max_lead, &limits, z, vz);
        if z <= c.touchdown_height && vz.abs() <= c.touchdown_speed {
            self.still = self.still + dt.fmax(T::zero());
        } else {
            self.still = T::zero();
        }
        if self.still >= c.touchdown_time && self.still > T::zero() {
            LandStatus::Touchdown
        } else {
            LandStatus::Descending(self.reference())
        }
    }

    /// The current reference.
    pub fn reference(&self) -> PositionReference<T> {
        self.altitude.hold_reference(self.hold, self.yaw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meas(z: f64, vz: f64) -> Measurement<f64> {
        Measurement {
            position: [0.0, 0.0, z],
            velocity: [0.0, 0.0, vz],
            ..Default::default()
        }
    }

    struct Flight {
        touchdown_at: Option<f64>,
        ground_at: Option<f64>,
    }

    /// Lands a first-order vehicle `ż = (z_d - z) / tau` that stops on the
    /// ground `z = 0`, checking the invariants at every step.
    fn fly(config: Land<f64>, z0: f64, tau: f64) -> Flight {
        let dt = 0.01;
        let (mut z, mut vz) = (z0, 0.0);
        let mut run = LandRun::start(config, [0.0, 0.0, z0], 0.0);
        let mut prev_zd = z0;
        let mut ground_at = None;
        for k in 1..10_000 {
            let t = f64::from(k) * dt;
            match run.step(dt, &meas(z, vz)) {
                LandStatus::Touchdown => {
                    return Flight {
                        touchdown_at: Some(t),
                        ground_at,
                    };
                }
                LandStatus::Descending(r) => {
                    let zd = r.position[2];
                    assert!(
                        prev_zd - zd <= config.descent_rate * dt * (1.0 + 1e-9),
                        "t={t}"
                    );
                    assert!(-r.velocity[2] <= config.descent_rate + 1e-12);
                    assert!(
                        z - zd <= config.max_lead + 1e-12,
                        "z_d runs away below z at t={t}"
                    );
                    if zd < config.final_height - 0.05 && zd > 0.0 {
                        assert!(-r.velocity[2] <= config.final_descent_rate + 0.05, "t={t}");
                    }
                    prev_zd = zd;
                    vz = (zd - z) / tau;
                    z += vz * dt;
                    if z <= 0.0 {
                        z = 0.0;
                        vz = 0.0;
                        ground_at.get_or_insert(t);
                    }
                }
            }
        }
        Flight {
            touchdown_at: None,
            ground_at,
        }
    }

    #[test]
    fn landing_descends_within_rate_and_touches_down_after_the_still_time() {
        let config = Land::default();
        let f = fly(config, 2.0, 0.2);
        let ground = f.ground_at.expect("the vehicle reaches the ground");
        let touchdown = f.touchdown_at.expect("touchdown is detected");
        // From 2 m at no more than 0.5 m/s: at least 4 s to the ground.
        assert!(ground > 4.0, "ground at {ground}");
        // Touchdown after the vehicle is low and still for touchdown_time.
        assert!(
            touchdown >= ground + config.touchdown_time - 0.2,
            "{touchdown} vs {ground}"
        );
    }

    #[test]
    fn touchdown_is_not_detected_while_the_vehicle_hovers_low() {
        // A vehicle held at 0.2 m (above touchdown_height) by the ground effect.
        let config = Land::<f64>::default();
        let mut run = LandRun::start(config, [0.0, 0.0, 0.2], 0.0);
        for _ in 0..2000 {
            match run.step(0.01, &meas(0.2, 0.0)) {
                LandStatus::Touchdown => panic!("touchdown detected in the air"),
                LandStatus::Descending(r) => assert!(0.2 - r.position[2] <= 0.3 + 1e-12),
            }
        }
    }

    #[test]
    fn touchdown_needs_the_vehicle_still_for_the_configured_time() {
        let config = Land::<f64> {
            touchdown_time: 1.0,
            ..Default::default()
        };
        let mut run = LandRun::start(config, [0.0, 0.0, 0.0], 0.0);
        // On the ground but bouncing: never still long enough.
        for k in 0..300 {
            let vz = if k % 50 == 49 { 0.5 } else { 0.0 };
            assert!(matches!(
                run.step(0.01, &meas(0.0, vz)),
                LandStatus::Descending(_)
            ));
        }
        // Still: touchdown after 1 s, not before.
        let mut steps = 0;
        while let LandStatus::Descending(_) = run.step(0.01, &meas(0.0, 0.0)) {
            steps += 1;
            assert!(steps < 200);
        }
        assert!((99..=101).contains(&steps), "steps={steps}");
    }

    #[test]
    fn landing_runs_in_f32() {
        let mut run = LandRun::<f32>::start(Land::default(), [0.0, 0.0, 1.0], 0.0);
        let mut m = Measurement::<f32>::default();
        m.position[2] = 1.0;
        let mut touched = false;
        for _ in 0..3000 {
            match run.step(0.01, &m) {
                LandStatus::Touchdown => {
                    touched = true;
                    break;
                }
                LandStatus::Descending(r) => {
                    m.position[2] = r.position[2].fmax(0.0);
                    m.velocity[2] = if r.position[2] > 0.0 {
                        r.velocity[2]
                    } else {
                        0.0
                    };
                }
            }
        }
        assert!(touched);
    }
}
