//! The flight controllers a scenario can fly, behind quad-control's
//! `FlightController` trait: the one place that names them. A scenario's
//! `[controller]` says which by `kind` (default `"smc"`); the closed loop,
//! the setup and the outputs only see the trait.
//!
//! To add a controller (ARCHITECTURE.md, "Extension points"): implement
//! `FlightController<T>` for `T: Real` in its crate (quad-sim builds the
//! `f64` one); add its `[controller]` schema and validation in a file beside
//! `smc.rs`; here, its `mod` and `pub use` lines and a variant, with its
//! arms, in [`ControllerKind`], [`ControllerSpec`] and [`ControllerConfig`].

mod model;
mod smc;

use quad_control::{Channel, FlightController};
use quad_model::Params;
use serde::de::Deserializer;
use serde::{Deserialize, Serialize};

pub use model::ModelSpec;
pub use smc::{
    AxisGainsSpec, GainsSpec, ReferenceDerivativeKind, SmcPreset, SmcSpec, SwitchingKind,
    SwitchingSpec, SwitchingSpecs,
};

use crate::scenario::{Context, ScenarioError};

/// The kinds of controller: the values of `controller.kind`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The paper's cascaded sliding-mode controller (quad-smc).
    #[default]
    Smc,
}

impl ControllerKind {
    /// The `kind` value: `"smc"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Smc => "smc",
        }
    }

    /// Deserializes the `[controller]` table of this kind (its keys but
    /// `kind`).
    ///
    /// # Errors
    ///
    /// The deserializer's: an unknown key (for this kind), a mistyped value.
    pub fn deserialize<'de, D: Deserializer<'de>>(self, d: D) -> Result<ControllerSpec, D::Error> {
        Ok(match self {
            Self::Smc => ControllerSpec::Smc(SmcSpec::deserialize(d)?),
        })
    }
}

/// `[controller]`: the controller's kind and settings, as written.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ControllerSpec {
    /// `kind = "smc"`.
    Smc(SmcSpec),
}

impl Default for ControllerSpec {
    fn default() -> Self {
        Self::Smc(SmcSpec::default())
    }
}

impl ControllerSpec {
    /// The kind.
    pub fn kind(&self) -> ControllerKind {
        match self {
            Self::Smc(_) => ControllerKind::Smc,
        }
    }

    /// The validated configuration, with the controller's model of the
    /// vehicle taken from `plant` where `[controller.model]` is silent.
    pub(crate) fn config(
        &self,
        cx: &Context,
        plant: &Params,
    ) -> Result<ControllerConfig, ScenarioError> {
        Ok(match self {
            Self::Smc(spec) => ControllerConfig::Smc(spec.config(cx, plant)?),
        })
    }
}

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
            Self::Smc(_) => ControllerKind::Smc.name(),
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

/// The sliding-mode controller's configuration of `plan` (tests of the
/// `smc` kind).
#[cfg(test)]
pub(crate) fn smc_config(plan: &crate::Plan) -> quad_smc::Config<f64> {
    match &plan.setup.controller {
        ControllerConfig::Smc(c) => *c,
        #[allow(unreachable_patterns)] // one kind today
        other => panic!("not the sliding-mode controller: {}", other.kind()),
    }
}
