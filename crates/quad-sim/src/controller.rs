//! The flight controllers a run can fly, behind quad-control's
//! `FlightController` trait: their kinds ([`ControllerKind`], the values of
//! a scenario's `controller.kind`) and their validated configurations
//! ([`ControllerConfig`], which builds the `f64` controller the closed loop
//! steps). The closed loop, the setup and the outputs only see the trait;
//! quad-scenario reads the `[controller]` table into a configuration.

use quad_control::{Channel, FlightController};
use serde::{Deserialize, Serialize};

/// The kinds of controller: the values of `controller.kind`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The paper's cascaded sliding-mode controller (quad-smc).
    #[default]
    Smc,
    /// PX4-style cascaded PID (quad-pid).
    Pid,
    /// Geometric tracking on SE(3), Lee et al. 2010 (quad-se3).
    Se3,
}

impl ControllerKind {
    /// Every kind, in the order of the docs.
    pub const ALL: [Self; 3] = [Self::Smc, Self::Pid, Self::Se3];

    /// The `kind` value: `"smc"`, `"pid"` or `"se3"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Smc => "smc",
            Self::Pid => "pid",
            Self::Se3 => "se3",
        }
    }
}

/// A validated controller configuration, ready to build.
#[derive(Clone, Debug, PartialEq)]
pub enum ControllerConfig {
    /// The paper's cascaded sliding-mode controller (quad-smc).
    Smc(quad_smc::Config<f64>),
    /// PX4-style cascaded PID (quad-pid).
    Pid(quad_pid::Config<f64>),
    /// Geometric tracking on SE(3) (quad-se3).
    Se3(quad_se3::Config<f64>),
}

/// A controller as the closed loop runs it.
pub type DynController = Box<dyn FlightController<f64> + Send + Sync>;

impl ControllerConfig {
    /// The `controller.kind` of a scenario: `"smc"`, `"pid"` or `"se3"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Smc(_) => ControllerKind::Smc.name(),
            Self::Pid(_) => ControllerKind::Pid.name(),
            Self::Se3(_) => ControllerKind::Se3.name(),
        }
    }

    /// The channels of the controller's telemetry, logged after `wind_z`.
    pub fn telemetry_channels(&self) -> &'static [Channel] {
        match self {
            Self::Smc(_) => &quad_smc::TELEMETRY,
            Self::Pid(_) => &quad_pid::TELEMETRY,
            Self::Se3(_) => &quad_se3::TELEMETRY,
        }
    }

    /// Builds the controller.
    ///
    /// # Errors
    ///
    /// The controller's own configuration error (which a validated scenario
    /// does not have).
    pub fn build(&self) -> Result<DynController, Box<dyn std::error::Error + Send + Sync>> {
        Ok(match self {
            Self::Smc(config) => Box::new(quad_smc::Controller::new(*config)?),
            Self::Pid(config) => Box::new(quad_pid::Controller::new(*config)?),
            Self::Se3(config) => Box::new(quad_se3::Controller::new(*config)?),
        })
    }
}
