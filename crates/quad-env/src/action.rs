//! The action modes: how the four components of an action (each in
//! [-1, 1]) become rotor speed commands at every plant step.

use std::f64::consts::PI;

use quad_control::{AttitudeReference, Measurement, ModelParams, Setpoint};
use quad_pid::BodyRateController;
use quad_smc::controller::COS_TILT_FLOOR;

use super::config::{EnvConfig, EnvError};
use quad_sim::controller::{ControllerConfig, DynController};

/// How an action drives the vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionMode {
    /// `a[i]` sets rotor `i + 1`'s speed command linearly over
    /// [`rotor_speed_min`, `rotor_speed_max`] (rad/s): -1 is the minimum,
    /// +1 the maximum (`"rotor"`).
    RotorSpeeds,
    /// `a[0]` is the collective thrust over [0, 4 b ω_max²] (N), `a[1..4]`
    /// the body rates p, q, r over ±[`EnvConfig::max_body_rate`] (rad/s),
    /// tracked by quad-pid's body-rate PIDs ([`BodyRateController`], PX4's
    /// rate loop) and the shared allocation (`"rates"`).
    ThrustRates,
    /// `a[0]` is the collective thrust as above, `a[1]`, `a[2]` roll and
    /// pitch over ±[`EnvConfig::max_tilt`] (rad), `a[3]` yaw over ±π (rad),
    /// tracked by the sliding-mode controller's attitude loop through the
    /// [`FlightController`](quad_control::FlightController) trait (`"attitude"`).
    AttitudeThrust,
}

impl ActionMode {
    /// Its name: `"rotor"`, `"rates"` or `"attitude"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::RotorSpeeds => "rotor",
            Self::ThrustRates => "rates",
            Self::AttitudeThrust => "attitude",
        }
    }

    /// The mode called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "rotor" => Some(Self::RotorSpeeds),
            "rates" => Some(Self::ThrustRates),
            "attitude" => Some(Self::AttitudeThrust),
            _ => None,
        }
    }

    /// Plant steps per env step by default: 1, 5 and 10.
    pub fn default_substeps(self) -> usize {
        match self {
            Self::RotorSpeeds => 1,
            Self::ThrustRates => 5,
            Self::AttitudeThrust => 10,
        }
    }
}

/// The low level of an action mode: nothing, the rate loop, or the SMC.
enum Low {
    Rotor,
    Rates(Box<BodyRateController<f64>>),
    Attitude(DynController),
}

/// An action mode with its low-level loop and the nominal model it maps
/// actions with. No heap after construction.
pub struct Actuator {
    mode: ActionMode,
    model: ModelParams<f64>,
    max_body_rate: f64,
    max_tilt: f64,
    low: Low,
}

/// `a` clipped to [-1, 1]; NaN becomes 0.
#[inline]
pub(crate) fn clip_action(a: f64) -> f64 {
    if a.is_nan() { 0.0 } else { a.clamp(-1.0, 1.0) }
}

impl Actuator {
    /// The actuator of `config` (its action mode, its nominal vehicle).
    pub fn new(config: &EnvConfig) -> Result<Self, EnvError> {
        let v = &config.vehicle;
        let model = ModelParams {
            mass: v.mass,
            gravity: v.gravity,
            arm_length: v.arm_length,
            ixx: v.inertia.x,
            iyy: v.inertia.y,
            izz: v.inertia.z,
            rotor_inertia: v.rotor_inertia,
            thrust_coefficient: v.thrust_coefficient,
            torque_coefficient: v.torque_coefficient,
            rotor_speed_min: v.rotor_speed_min,
            rotor_speed_max: v.rotor_speed_max,
        };
        let bad = |e: &dyn std::fmt::Display| EnvError::new("vehicle", "", e.to_string());
        let low = match config.action {
            ActionMode::RotorSpeeds => Low::Rotor,
            ActionMode::ThrustRates => {
                let pid = quad_pid::Config {
                    model,
                    ..quad_pid::Config::tuned()
                };
                Low::Rates(Box::new(
                    BodyRateController::new(&pid).map_err(|e| bad(&e))?,
                ))
            }
            ActionMode::AttitudeThrust => {
                // The tuned preset without its yaw/thrust trade and yaw
                // braking surface (both serve its own altitude loop's step
                // responses): the agent's thrust is delivered as
                // commanded (docs/rl.md), and the env's dynamics stay those
                // its training results were measured with.
                let smc = quad_smc::Config {
                    model,
                    yaw_trade_lower: 0.0,
                    yaw_trade_raise: 0.0,
                    yaw_braking: 0.0,
                    ..quad_smc::Config::tuned()
                };
                Low::Attitude(
                    quad_sim::controller::build(&ControllerConfig::Smc(smc))
                        .map_err(|e| bad(&e))?,
                )
            }
        };
        Ok(Self {
            mode: config.action,
            model,
            max_body_rate: config.max_body_rate,
            max_tilt: config.max_tilt,
            low,
        })
    }

    /// The mode.
    pub fn mode(&self) -> ActionMode {
        self.mode
    }

    /// Back to the state after construction (integrators, filters).
    pub fn reset(&mut self) {
        match &mut self.low {
            Low::Rotor => {}
            Low::Rates(c) => c.reset(),
            Low::Attitude(c) => c.reset(),
        }
    }

    /// The collective thrust of action component `a` in [-1, 1], N.
    #[inline]
    fn thrust(&self, a: f64) -> f64 {
        0.5 * (a + 1.0) * self.model.max_thrust()
    }

    /// The action that hovers the nominal vehicle at rest, level, facing
    /// +x (out of ground effect).
    pub fn hover_action(&self) -> [f64; 4] {
        let m = &self.model;
        match self.mode {
            ActionMode::RotorSpeeds => {
                let a = 2.0 * (m.hover_rotor_speed() - m.rotor_speed_min)
                    / (m.rotor_speed_max - m.rotor_speed_min)
                    - 1.0;
                [a; 4]
            }
            ActionMode::ThrustRates | ActionMode::AttitudeThrust => {
                [2.0 * m.hover_thrust() / m.max_thrust() - 1.0, 0.0, 0.0, 0.0]
            }
        }
    }

    /// The rotor speed commands (rad/s) for the clipped action `a` now,
    /// given the measurement `meas` and the plant step `dt` (s). Rotor
    /// speeds need no measurement; the thrust modes run their loop once.
    #[inline]
    pub fn command(&mut self, a: &[f64; 4], meas: &Measurement<f64>, dt: f64) -> [f64; 4] {
        let m = self.model;
        match &mut self.low {
            Low::Rotor => {
                let span = m.rotor_speed_max - m.rotor_speed_min;
                a.map(|ai| m.rotor_speed_min + 0.5 * (ai + 1.0) * span)
            }
            Low::Rates(c) => {
                let thrust = 0.5 * (a[0] + 1.0) * m.max_thrust();
                let w = self.max_body_rate;
                c.update(thrust, [a[1] * w, a[2] * w, a[3] * w], meas.body_rate, dt)
                    .rotor_speed
            }
            Low::Attitude(c) => {
                let thrust = 0.5 * (a[0] + 1.0) * m.max_thrust();
                // The SMC's altitude channel with zero error passes its
                // feed-forward z̈_d through, and its eq. (27) gives
                // U1 = m (g + z̈_d) / (cφ cθ): this z̈_d makes U1 the
                // commanded thrust.
                let [phi, theta, _] = meas.attitude;
                let cos_tilt = (phi.cos() * theta.cos()).max(COS_TILT_FLOOR);
                let z_acceleration = thrust * cos_tilt / m.mass - m.gravity;
                let tilt = self.max_tilt;
                let reference = AttitudeReference {
                    attitude: [a[1] * tilt, a[2] * tilt, a[3] * PI],
                    z: meas.position[2],
                    z_rate: meas.velocity[2],
                    z_acceleration,
                    ..AttitudeReference::default()
                };
                c.update(meas, &Setpoint::Attitude(reference), dt)
                    .rotor_speed
            }
        }
    }

    /// Whether [`Actuator::command`] reads the measurement.
    pub fn needs_measurement(&self) -> bool {
        !matches!(self.low, Low::Rotor)
    }

    /// The thrust a full-range action component maps to, N (for docs).
    pub fn max_thrust(&self) -> f64 {
        self.thrust(1.0)
    }
}
