//! The flight controllers a scenario can fly (`[controller]`), behind
//! quad-control's `FlightController` trait: the one place that names them.
//! The closed loop, the setup and the outputs only see the trait.
//!
//! To add a controller: implement `FlightController<f64>` in its crate,
//! add a variant to [`ControllerConfig`] and its arms below, and its
//! scenario schema and validation beside `smc.rs` (ARCHITECTURE.md,
//! "Extension points").

use quad_control::{Channel, FlightController};

/// A validated controller configuration, ready to build.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ControllerConfig {
    /// The paper's cascaded sliding-mode controller (quad-smc).
    Smc(quad_smc::Config<f64>),
}

/// A controller as the closed loop runs it.
pub type DynController = Box<dyn FlightController<f64> + Send>;

impl ControllerConfig {
    /// The `controller.kind` of a scenario: `"smc"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Smc(_) => "smc",
        }
    }

    /// The channels of the controller's telemetry, logged after `wind_z`.
    pub fn telemetry_channels(&self) -> &'static [Channel] {
        match self {
            Self::Smc(_) => &quad_smc::TELEMETRY,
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
        })
    }
}
