//! Domain randomization: per-episode draws of the vehicle's parameters, a
//! constant wind and the sensor noise level, from the sweeps' laws
//! ([`Law`]) on the env's own seeded stream.

use nalgebra::Vector3;
use quad_model::Params;
use quad_model::sensors::{Noise, SensorConfig};

use super::config::EnvError;
use quad_sim::sampling::Law;
use quad_sim::sampling::Stream;

/// What is drawn at every reset, each `None` (the default) for "nominal".
/// Scale factors multiply the nominal value; a normal law is truncated at
/// three standard deviations from its mean. Draws happen in the order of
/// the fields, only for the fields that are set.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Randomization {
    /// Mass scale factor (dimensionless, > 0).
    pub mass: Option<Law>,
    /// Inertia scale factor, one draw for all three axes (> 0).
    pub inertia: Option<Law>,
    /// Thrust coefficient b scale factor (> 0).
    pub thrust_coefficient: Option<Law>,
    /// Rotor torque coefficient d scale factor (> 0).
    pub torque_coefficient: Option<Law>,
    /// Translational drag coefficients scale factor, one draw for all axes
    /// (≥ 0).
    pub drag_coefficient: Option<Law>,
    /// Motor time constant, s (≥ 0), replacing the nominal (rising) one;
    /// a vehicle with asymmetric motors keeps its falling-to-rising ratio
    /// (an ideal nominal motor becomes symmetric).
    pub motor_time_constant: Option<Law>,
    /// Speed of a constant horizontal wind, m/s (≥ 0), blowing from a
    /// direction drawn uniformly in [0, 2π).
    pub wind_speed: Option<Law>,
    /// Scale factor of every σ of the nominal sensor noise (≥ 0).
    pub sensor_noise: Option<Law>,
}

/// One episode's draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Draw {
    pub params: Params,
    pub wind: Vector3<f64>,
    pub noise: SensorConfig,
}

/// The smallest and largest value `law` can give.
fn range(law: &Law) -> Option<(f64, f64)> {
    match *law {
        Law::Uniform { low, high } | Law::LogUniform { low, high } => Some((low, high)),
        Law::Normal { mean, std } => Some((mean - 3.0 * std, mean + 3.0 * std)),
        Law::Grid(_) => None,
    }
}

fn draw(law: &Law, stream: &mut Stream) -> f64 {
    let x = law.draw(stream);
    match *law {
        Law::Normal { mean, std } => x.clamp(mean - 3.0 * std, mean + 3.0 * std),
        _ => x,
    }
}

/// A draw of `law` if there is one.
fn k(law: &Option<Law>, stream: &mut Stream) -> Option<f64> {
    law.as_ref().map(|l| draw(l, stream))
}

fn scaled(noise: &Noise, k: f64) -> Noise {
    Noise {
        sigma: noise.sigma * k,
        bias: noise.bias,
    }
}

impl Randomization {
    fn laws(&self) -> [(&'static str, Option<&Law>, f64); 8] {
        [
            ("randomize.mass", self.mass.as_ref(), f64::MIN_POSITIVE),
            (
                "randomize.inertia",
                self.inertia.as_ref(),
                f64::MIN_POSITIVE,
            ),
            (
                "randomize.thrust_coefficient",
                self.thrust_coefficient.as_ref(),
                f64::MIN_POSITIVE,
            ),
            (
                "randomize.torque_coefficient",
                self.torque_coefficient.as_ref(),
                f64::MIN_POSITIVE,
            ),
            (
                "randomize.drag_coefficient",
                self.drag_coefficient.as_ref(),
                0.0,
            ),
            (
                "randomize.motor_time_constant",
                self.motor_time_constant.as_ref(),
                0.0,
            ),
            ("randomize.wind_speed", self.wind_speed.as_ref(), 0.0),
            ("randomize.sensor_noise", self.sensor_noise.as_ref(), 0.0),
        ]
    }

    /// Checks every law (uniform, normal or log-uniform, finite, within its
    /// field's range over its whole support) and that the extreme vehicles
    /// are valid and can hover.
    pub fn validate(&self, vehicle: &Params) -> Result<(), EnvError> {
        for (key, law, least) in self.laws() {
            let Some(law) = law else { continue };
            let Some((lo, hi)) = range(law) else {
                return Err(EnvError::new(
                    key,
                    "grid",
                    "must be a uniform, normal or log-uniform law",
                ));
            };
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(EnvError::new(
                    key,
                    format!("[{lo}, {hi}]"),
                    "needs finite bounds, low ≤ high",
                ));
            }
            if lo < least {
                let rule = if least > 0.0 {
                    "must stay > 0 (a normal law over mean ± 3 std)"
                } else {
                    "must stay ≥ 0 (a normal law over mean ± 3 std)"
                };
                return Err(EnvError::new(key, lo, rule));
            }
            if let Law::LogUniform { low, .. } = law {
                if *low <= 0.0 {
                    return Err(EnvError::new(key, low, "a log-uniform law needs low > 0"));
                }
            }
        }
        // The extreme corners of the vehicle must be valid plants that can
        // hover (a thrust coefficient scaled down too far cannot).
        let lo_hi = |law: &Option<Law>, nominal: f64| {
            law.as_ref()
                .and_then(range)
                .map_or((nominal, nominal), |(a, b)| (a, b))
        };
        let (_, m_hi) = lo_hi(&self.mass, 1.0);
        let (b_lo, _) = lo_hi(&self.thrust_coefficient, 1.0);
        let mut worst = *vehicle;
        worst.mass = vehicle.mass * m_hi;
        worst.thrust_coefficient = vehicle.thrust_coefficient * b_lo;
        let max_thrust = 4.0 * worst.thrust_coefficient * worst.rotor_speed_max.powi(2);
        if max_thrust <= worst.mass * worst.gravity {
            return Err(EnvError::new(
                "randomize",
                format!("mass × {m_hi}, thrust_coefficient × {b_lo}"),
                "the heaviest, weakest vehicle drawn could not hover at rotor_speed_max",
            ));
        }
        Ok(())
    }

    /// This episode's vehicle, wind and noise, drawn from `stream`.
    pub(crate) fn draw(&self, vehicle: &Params, noise: &SensorConfig, stream: &mut Stream) -> Draw {
        let mut p = *vehicle;
        if let Some(s) = k(&self.mass, stream) {
            p.mass *= s;
        }
        if let Some(s) = k(&self.inertia, stream) {
            p.inertia *= s;
        }
        if let Some(s) = k(&self.thrust_coefficient, stream) {
            p.thrust_coefficient *= s;
        }
        if let Some(s) = k(&self.torque_coefficient, stream) {
            p.torque_coefficient *= s;
        }
        if let Some(s) = k(&self.drag_coefficient, stream) {
            p.drag_coefficient *= s;
        }
        if let Some(t) = k(&self.motor_time_constant, stream) {
            let rising = vehicle.motor_time_constant;
            p.motor_time_constant = t;
            p.motor_time_constant_falling = match vehicle.motor_time_constant_falling {
                Some(f) if rising > 0.0 && t > 0.0 => Some(f * (t / rising)),
                _ => None,
            };
        }
        let wind = match k(&self.wind_speed, stream) {
            Some(speed) => {
                let heading = stream.unit() * std::f64::consts::TAU;
                Vector3::new(speed * heading.cos(), speed * heading.sin(), 0.0)
            }
            None => Vector3::zeros(),
        };
        let noise = match k(&self.sensor_noise, stream) {
            Some(s) => SensorConfig {
                position: scaled(&noise.position, s),
                velocity: scaled(&noise.velocity, s),
                attitude: scaled(&noise.attitude, s),
                body_rate: scaled(&noise.body_rate, s),
            },
            None => *noise,
        };
        Draw {
            params: p,
            wind,
            noise,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_follow_their_laws_and_the_seed() {
        let r = Randomization {
            mass: Some(Law::Uniform {
                low: 0.8,
                high: 1.2,
            }),
            wind_speed: Some(Law::Normal {
                mean: 2.0,
                std: 0.5,
            }),
            ..Randomization::default()
        };
        let v = Params::paper();
        r.validate(&v).unwrap();
        let mut a = Stream::for_run(7, 0);
        let mut b = Stream::for_run(7, 0);
        let mut masses = Vec::new();
        for _ in 0..2000 {
            let d = r.draw(&v, &SensorConfig::PERFECT, &mut a);
            assert_eq!(d, r.draw(&v, &SensorConfig::PERFECT, &mut b));
            assert!((0.8 * v.mass..=1.2 * v.mass).contains(&d.params.mass));
            let speed = d.wind.norm();
            assert!(
                (0.5 - 1e-12..=3.5 + 1e-12).contains(&speed),
                "{speed}: mean ± 3 std"
            );
            assert_eq!(d.wind.z, 0.0);
            masses.push(d.params.mass);
        }
        let mean = masses.iter().sum::<f64>() / masses.len() as f64;
        assert!((mean / v.mass - 1.0).abs() < 0.01, "{mean}");
    }

    #[test]
    fn laws_that_leave_the_field_range_are_refused_by_name() {
        let v = Params::paper();
        let r = Randomization {
            mass: Some(Law::Normal {
                mean: 1.0,
                std: 0.4,
            }),
            ..Randomization::default()
        };
        let e = r.validate(&v).unwrap_err();
        assert_eq!(e.key, "randomize.mass");
        let r = Randomization {
            thrust_coefficient: Some(Law::Uniform {
                low: 0.1,
                high: 1.0,
            }),
            ..Randomization::default()
        };
        let e = r.validate(&v).unwrap_err();
        assert!(e.rule.contains("could not hover"), "{e}");
        let r = Randomization {
            inertia: Some(Law::Grid(vec![1.0])),
            ..Randomization::default()
        };
        assert_eq!(r.validate(&v).unwrap_err().key, "randomize.inertia");
    }
}
