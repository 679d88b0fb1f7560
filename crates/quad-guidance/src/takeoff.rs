//! Autonomous take-off: the altitude reference climbs from the measured
//! altitude to the take-off altitude and adapts to the vehicle
//! ([`AdaptiveAltitude`] with the leash above the vehicle), while the
//! horizontal reference and the yaw hold the take-off point.

use super::altitude::{AdaptiveAltitude, AltitudeLimits, Lead};
use super::mission::{MissionError, check_finite, check_non_negative, check_positive};
use quad_control::PositionReference;
use quad_control::{Measurement, Real};

/// Parameters of a take-off segment.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TakeOff<T> {
    /// Take-off altitude z, m (finite; typically 0.5 to 3).
    pub altitude: T,
    /// Largest climb rate ż_d, m/s (> 0; default 0.5 m/s).
    pub climb_rate: T,
    /// Largest |z̈_d| at the start and end of the climb, m/s² (> 0; default
    /// 1 m/s²).
    pub acceleration: T,
    /// Leash: the most z_d may lead the measured altitude, m (> 0; default
    /// 0.3 m, larger than the steady lag of a vehicle following at the climb
    /// rate, yet small enough to bound the altitude error, and thus the
    /// thrust burst, while the ground effect or low thrust holds the vehicle
    /// back).
    pub max_lead: T,
    /// The take-off ends once `|z - altitude| ≤ tolerance`, m (> 0; default
    /// 0.05 m) ...
    pub tolerance: T,
    /// ... has held for `settle_time` s (≥ 0; default 0.5 s) with z_d at the
    /// take-off altitude.
    pub settle_time: T,
}

impl<T: Real> TakeOff<T> {
    /// A take-off to `altitude` (m) with the default limits.
    pub fn to(altitude: T) -> Self {
        Self {
            altitude,
            climb_rate: T::lit(0.5),
            acceleration: T::one(),
            max_lead: T::lit(0.3),
            tolerance: T::lit(0.05),
            settle_time: T::lit(0.5),
        }
    }

    pub(crate) fn validate(&self) -> Result<(), MissionError> {
        check_finite("TakeOff.altitude", self.altitude)?;
        check_positive("TakeOff.climb_rate", self.climb_rate)?;
        check_positive("TakeOff.acceleration", self.acceleration)?;
        check_positive("TakeOff.max_lead", self.max_lead)?;
        check_positive("TakeOff.tolerance", self.tolerance)?;
        check_non_negative("TakeOff.settle_time", self.settle_time)
    }

    fn limits(&self) -> AltitudeLimits<T> {
        AltitudeLimits {
            max_rate: self.climb_rate,
            max_acceleration: self.acceleration,
            max_lead: self.max_lead,
            lead: Lead::Up,
        }
    }
}

/// A take-off in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TakeOffRun<T> {
    config: TakeOff<T>,
    altitude: AdaptiveAltitude<T>,
    hold: [T; 2],
    yaw: T,
    settled: T,
}

impl<T: Real> TakeOffRun<T> {
    /// Starts from the measured state: z_d at the measured altitude, at rest;
    /// x, y and yaw held where they were measured.
    pub fn start(config: TakeOff<T>, meas: &Measurement<T>) -> Self {
        Self {
            config,
            altitude: AdaptiveAltitude::new(meas.position[2], T::zero()),
            hold: [meas.position[0], meas.position[1]],
            yaw: meas.attitude[2],
            settled: T::zero(),
        }
    }

    /// Advances by `dt` s and returns the reference and whether the take-off
    /// is complete.
    pub fn step(&mut self, dt: T, meas: &Measurement<T>) -> (PositionReference<T>, bool) {
        let c = &self.config;
        self.altitude.step(
            dt,
            c.altitude,
            &c.limits(),
            meas.position[2],
            meas.velocity[2],
        );
        let near = (meas.position[2] - c.altitude).abs() <= c.tolerance;
        if near && self.altitude.z() == c.altitude {
            self.settled = self.settled + dt.fmax(T::zero());
        } else {
            self.settled = T::zero();
        }
        (self.reference(), self.settled >= c.settle_time)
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
            position: [1.0, -1.0, z],
            velocity: [0.0, 0.0, vz],
            attitude: [0.0, 0.0, 0.4],
            ..Default::default()
        }
    }

    /// Flies a take-off against a first-order vehicle `ż = (z_d - z) / tau`
    /// that cannot leave the ground before `stuck_until` s. Returns the
    /// completion time and checks the invariants at every step.
    fn fly(config: TakeOff<f64>, tau: f64, stuck_until: f64) -> Option<f64> {
        let dt = 0.01;
        let (mut z, mut vz) = (0.0, 0.0);
        let mut run = TakeOffRun::start(config, &meas(z, vz));
        let mut prev_zd = run.reference().position[2];
        for k in 1..5000 {
            let t = f64::from(k) * dt;
            let m = meas(z, vz);
            let (r, done) = run.step(dt, &m);
            let zd = r.position[2];
            assert!(
                zd - z <= config.max_lead + 1e-12,
                "t={t}: z_d={zd} leads z={z}"
            );
            assert!(
                zd - prev_zd <= config.climb_rate * dt * (1.0 + 1e-9),
                "t={t}"
            );
            assert!(r.velocity[2] <= config.climb_rate + 1e-12);
            assert!(r.acceleration[2].abs() <= config.acceleration + 1e-12);
            assert_eq!((r.position[0], r.position[1], r.yaw), (1.0, -1.0, 0.4));
            prev_zd = zd;
            if done {
                assert_eq!(zd, config.altitude);
                assert!((z - config.altitude).abs() <= config.tolerance);
                return Some(t);
            }
            vz = if t < stuck_until { 0.0 } else { (zd - z) / tau };
            z += vz * dt;
        }
        None
    }

    #[test]
    fn take_off_with_a_following_vehicle_completes_at_the_target_altitude() {
        let config = TakeOff::to(2.0);
        let t = fly(config, 0.2, 0.0).expect("take-off completes");
        // At 0.5 m/s the 2 m climb takes at least 4 s (+ settling).
        assert!(t > 4.0 && t < 10.0, "t={t}");
    }

    #[test]
    fn reference_never_leads_a_vehicle_stuck_on_the_ground_by_more_than_max_lead() {
        let config = TakeOff::to(1.5);
        let t = fly(config, 0.3, 5.0).expect("take-off completes once the vehicle lifts");
        assert!(t > 5.0 + 1.5 / 0.5, "t={t}");
    }

    #[test]
    fn slow_vehicle_slows_the_climb_but_stays_within_the_leash() {
        let mut config = TakeOff::to(1.0);
        config.max_lead = 0.1;
        assert!(fly(config, 1.0, 0.0).is_some());
    }

    #[test]
    fn take_off_runs_in_f32() {
        let config = TakeOff::<f32>::to(1.0);
        let mut m = Measurement::<f32>::default();
        let mut run = TakeOffRun::start(config, &m);
        let mut done = false;
        for _ in 0..2000 {
            let (r, d) = run.step(0.01, &m);
            m.position[2] = r.position[2];
            m.velocity[2] = r.velocity[2];
            done = d;
            if d {
                break;
            }
        }
        assert!(done);
        assert_eq!(run.reference().position[2], 1.0);
    }
}
