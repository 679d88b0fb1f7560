//! A cascaded PD flight controller: the fixture of docs/extending.md's
//! controller recipe (tests/extending builds it into a copy of the
//! workspace as the fourth built-in controller and flies it).
//!
//! Outer loop (position or altitude): the desired acceleration
//! `a = a_ref + k_p (r − p) + k_d (v_ref − v)`, the collective thrust
//! `U1 = m (g + a_z) / (cos φ cos θ)` and, for small angles of the Z-Y-X
//! Euler attitude (ARCHITECTURE.md), the roll and pitch that tilt the
//! thrust towards `a`: `θ_d = (a_x cos ψ + a_y sin ψ) / g`,
//! `φ_d = (a_x sin ψ − a_y cos ψ) / g`, each clipped to `tilt_max`. Inner
//! loop: the torques `τ = I (k_att e − k_rate ω)` per axis (the yaw error
//! wrapped to (−π, π]), allocated by quad-control's eq. (8) inverse.

#![cfg_attr(not(any(test, feature = "std")), no_std)]

use core::fmt;

use quad_control::allocation::allocate;
use quad_control::{
    Channel, Command, FlightController, Measurement, ModelError, ModelParams, Real, Setpoint,
    Status, clip,
};

/// The controller's configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Config<T> {
    /// Position gain, 1/s².
    pub position: T,
    /// Velocity gain, 1/s.
    pub velocity: T,
    /// Attitude gain, 1/s².
    pub attitude: T,
    /// Body-rate gain, 1/s.
    pub rate: T,
    /// Largest roll and pitch commanded, rad, in (0, π/2).
    pub tilt_max: T,
    /// The controller's model of the vehicle.
    pub model: ModelParams<T>,
}

impl<T: Real> Config<T> {
    /// A critically damped tuning on the paper's vehicle.
    pub fn tuned() -> Self {
        Self {
            position: T::lit(4.0),
            velocity: T::lit(4.0),
            attitude: T::lit(400.0),
            rate: T::lit(40.0),
            tilt_max: T::lit(0.5),
            model: ModelParams::paper(),
        }
    }

    /// Checks every gain (finite, > 0), the tilt limit and the model.
    ///
    /// # Errors
    ///
    /// [`ConfigError`] naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (field, v) in [
            ("position", self.position),
            ("velocity", self.velocity),
            ("attitude", self.attitude),
            ("rate", self.rate),
        ] {
            if !(v > T::zero() && v.is_finite()) {
                return Err(ConfigError::Gain {
                    field,
                    value: v.to_f64_lossy(),
                });
            }
        }
        let t = self.tilt_max;
        if !(t > T::zero() && t < T::FRAC_PI_2()) {
            return Err(ConfigError::Tilt {
                value: t.to_f64_lossy(),
            });
        }
        self.model.validate().map_err(ConfigError::Model)
    }
}

/// Why a [`Config`] was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConfigError {
    /// A gain that is not finite and positive.
    Gain {
        /// The field, e.g. `position`.
        field: &'static str,
        /// The refused value.
        value: f64,
    },
    /// `tilt_max` outside (0, π/2).
    Tilt {
        /// The refused value.
        value: f64,
    },
    /// The model of the vehicle.
    Model(ModelError),
}

impl ConfigError {
    /// The refused field, as the scenario's key under `controller.`.
    pub fn field(&self) -> &'static str {
        match self {
            Self::Gain { field, .. } => field,
            Self::Tilt { .. } => "tilt_max",
            Self::Model(e) => e.field(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Gain { field, value } => {
                write!(f, "gain `{field}` must be finite and > 0, got {value}")
            }
            Self::Tilt { value } => write!(f, "`tilt_max` must be in (0, π/2) rad, got {value}"),
            Self::Model(e) => write!(f, "{e}"),
        }
    }
}

/// The telemetry: the desired acceleration of the outer loop.
pub static TELEMETRY: [Channel; 3] = [
    Channel::new("pd_acc_x", "m/s^2", "desired acceleration, world x"),
    Channel::new("pd_acc_y", "m/s^2", "desired acceleration, world y"),
    Channel::new("pd_acc_z", "m/s^2", "desired acceleration, world z"),
];

/// The cascaded PD controller.
#[derive(Clone, Debug)]
pub struct Controller<T> {
    config: Config<T>,
    /// `[U1, φ_d, θ_d, ψ_d]` of the last outer update.
    demand: [T; 4],
    off: bool,
    acceleration: [T; 3],
}

impl<T: Real> Controller<T> {
    /// A controller of a validated `config`.
    ///
    /// # Errors
    ///
    /// [`ConfigError`] naming the refused field.
    pub fn new(config: Config<T>) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            config,
            demand: [T::zero(); 4],
            off: true,
            acceleration: [T::zero(); 3],
        })
    }
}

impl<T: Real> FlightController<T> for Controller<T> {
    fn update_outer(&mut self, meas: &Measurement<T>, setpoint: &Setpoint<T>, _dt: T) {
        let c = &self.config;
        let g = c.model.gravity;
        let [phi, theta, _] = meas.attitude;
        let (a, yaw) = match setpoint {
            Setpoint::MotorsOff => {
                self.off = true;
                return;
            }
            Setpoint::Position(r) => {
                let a: [T; 3] = core::array::from_fn(|i| {
                    r.acceleration[i]
                        + c.position * (r.position[i] - meas.position[i])
                        + c.velocity * (r.velocity[i] - meas.velocity[i])
                });
                (a, r.yaw)
            }
            Setpoint::Attitude(r) => {
                let az = r.z_acceleration
                    + c.position * (r.z - meas.position[2])
                    + c.velocity * (r.z_rate - meas.velocity[2]);
                self.off = false;
                self.acceleration = [T::zero(), T::zero(), az];
                let tilt = (phi.cos() * theta.cos()).fmax(T::lit(0.5));
                self.demand = [
                    c.model.mass * (g + az) / tilt,
                    r.attitude[0],
                    r.attitude[1],
                    r.attitude[2],
                ];
                return;
            }
        };
        self.off = false;
        self.acceleration = a;
        let (s, co) = yaw.sincos();
        let roll = clip((a[0] * s - a[1] * co) / g, c.tilt_max);
        let pitch = clip((a[0] * co + a[1] * s) / g, c.tilt_max);
        let tilt = (phi.cos() * theta.cos()).fmax(T::lit(0.5));
        self.demand = [c.model.mass * (g + a[2]) / tilt, roll, pitch, yaw];
    }

    fn update_inner(&mut self, meas: &Measurement<T>, _dt: T) -> Command<T> {
        let m = &self.config.model;
        if self.off {
            return Command {
                rotor_speed: [m.rotor_speed_min; 4],
                status: Status {
                    motors_off: true,
                    ..Status::default()
                },
                ..Command::default()
            };
        }
        let c = &self.config;
        let pi = T::PI();
        let mut error: [T; 3] = core::array::from_fn(|i| self.demand[i + 1] - meas.attitude[i]);
        // The yaw error the short way round.
        if error[2] > pi {
            error[2] = error[2] - T::lit(2.0) * pi;
        } else if error[2] < -pi {
            error[2] = error[2] + T::lit(2.0) * pi;
        }
        let inertia = [m.ixx, m.iyy, m.izz];
        let torque: [T; 3] = core::array::from_fn(|i| {
            inertia[i] * (c.attitude * error[i] - c.rate * meas.body_rate[i])
        });
        let a = allocate(m, [self.demand[0], torque[0], torque[1], torque[2]]);
        Command {
            rotor_speed: a.rotor_speed,
            u: a.u,
            attitude_reference: [self.demand[1], self.demand[2], self.demand[3]],
            status: Status {
                thrust_saturated: a.thrust_saturated,
                rotor_saturated: a.rotor_saturated,
                roll_pitch_reduced: a.roll_pitch_reduced,
                yaw_reduced: a.yaw_reduced,
                ..Status::default()
            },
        }
    }

    fn reset(&mut self) {
        *self = Self {
            config: self.config,
            demand: [T::zero(); 4],
            off: true,
            acceleration: [T::zero(); 3],
        };
    }

    fn model(&self) -> &ModelParams<T> {
        &self.config.model
    }

    fn telemetry_channels(&self) -> &'static [Channel] {
        &TELEMETRY
    }

    fn telemetry(&self) -> &[T] {
        &self.acceleration
    }
}
