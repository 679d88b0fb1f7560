//! The flight controllers a run can fly, behind quad-control's
//! `FlightController` trait: quad-controllers' one list, in f64. Their
//! kinds ([`ControllerKind`], the values of a scenario's `controller.kind`)
//! and their validated configurations ([`ControllerConfig`]), which
//! [`build`] makes into the boxed controller the closed loop steps. The
//! closed loop, the setup and the outputs only see the trait; quad-scenario
//! reads the `[controller]` table into a configuration.

use quad_control::FlightController;

pub use quad_controllers::{ConfigError, Kind as ControllerKind};

/// A validated controller configuration of any kind, ready to build.
pub type ControllerConfig = quad_controllers::Config<f64>;

/// A controller as the closed loop runs it.
pub type DynController = Box<dyn FlightController<f64> + Send + Sync>;

// NOTE: each kind's own controller is boxed (one virtual call per update,
// straight into it), rather than quad-controllers' `Controller` enum, which
// would add a match on the kind to every call.
macro_rules! boxed {
    ($( $(#[$doc:meta])* $variant:ident, $name:literal, $krate:ident, $spec:ident; )+) => {
        /// Builds the controller `config` configures.
        ///
        /// # Errors
        ///
        /// The controller's own [`ConfigError`] (which a validated scenario
        /// does not have).
        pub fn build(config: &ControllerConfig) -> Result<DynController, ConfigError> {
            Ok(match config {
                $(
                    ControllerConfig::$variant(c) => Box::new(
                        quad_controllers::$krate::Controller::new(*c).map_err(ConfigError::$variant)?,
                    ),
                )+
            })
        }
    };
}

quad_controllers::for_each_controller!(boxed);
