//! The `[controller]` table of a scenario: which controller flies
//! (`kind`, default `"smc"`) and its settings, one spec per kind, each
//! validated, by TOML key, into quad-sim's [`ControllerConfig`].
//!
//! To add a controller, see docs/extending.md.

mod model;
mod pid;
mod se3;
mod smc;

use quad_model::Params;
pub use quad_sim::controller::{ControllerConfig, ControllerKind};
use schemars::JsonSchema;
use serde::Serialize;
use serde::de::{Deserialize, Deserializer};

pub use model::ModelSpec;
pub use pid::{PidAxisSpec, PidGainsSpec, PidSpec};
pub use se3::{Se3GainsSpec, Se3Spec};
pub use smc::{
    AxisGainsSpec, GainsSpec, ReferenceDerivativeKind, SmcPreset, SmcSpec, SwitchingKind,
    SwitchingSpec, SwitchingSpecs,
};

use crate::{Context, ScenarioError};

// NOTE: the spec of each kind of quad-controllers' one list: the list
// names the spec type (`SmcSpec`, declared beside this file), and every
// match below is generated from it.
macro_rules! specs {
    ($( $(#[$doc:meta])* $variant:ident, $name:literal, $krate:ident, $spec:ident; )+) => {
        /// Deserializes the `[controller]` table of `kind` (its keys but
        /// `kind`).
        ///
        /// # Errors
        ///
        /// The deserializer's: an unknown key (for this kind), a mistyped
        /// value.
        pub fn deserialize_spec<'de, D: Deserializer<'de>>(
            kind: ControllerKind,
            d: D,
        ) -> Result<ControllerSpec, D::Error> {
            Ok(match kind {
                $(ControllerKind::$variant => ControllerSpec::$variant($spec::deserialize(d)?),)+
            })
        }

        /// `[controller]`: the controller's kind and settings, as written.
        #[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
        #[serde(tag = "kind")]
        #[schemars(transform = crate::json_schema::smc_kind_is_optional)]
        pub enum ControllerSpec {
            $(
                #[doc = concat!("`kind = \"", $name, "\"`.")]
                #[serde(rename = $name)]
                $variant($spec),
            )+
        }

        /// The `[controller]` section of `kind` in `quad init`'s starter:
        /// every key of the kind, commented out, at its default (its spec's
        /// `STARTER`); `None` for the kind the starter is written for.
        pub fn starter_section(kind: ControllerKind) -> Option<&'static str> {
            match kind {
                $(ControllerKind::$variant => $spec::STARTER,)+
            }
        }

        impl ControllerSpec {
            /// The kind.
            pub fn kind(&self) -> ControllerKind {
                match self {
                    $(Self::$variant(_) => ControllerKind::$variant,)+
                }
            }

            /// The validated configuration, with the controller's model of
            /// the vehicle taken from `plant` where `[controller.model]` is
            /// silent.
            pub(crate) fn config(
                &self,
                cx: &Context,
                plant: &Params,
            ) -> Result<ControllerConfig, ScenarioError> {
                Ok(match self {
                    $(Self::$variant(spec) => ControllerConfig::$variant(spec.config(cx, plant)?),)+
                })
            }
        }
    };
}

quad_controllers::for_each_controller!(specs);

/// A Python controller a scenario names: `[controller]` with `kind =
/// "python"`, `entry = "module:Class"` (a class of an importable module,
/// or a function that returns a controller) and `args` (the keyword
/// arguments it is called with). The controller's own model of the vehicle
/// is the vehicle's (its rotor limits bound the commands). `python -m
/// quadsim run` and `quadsim.run` fly it (docs/your-controller.md); the
/// `quad` binary, which has no Python, refuses it.
#[derive(Clone, Debug, PartialEq)]
pub struct PythonController {
    /// `module:Class`.
    pub entry: String,
    /// The keyword arguments of the class (a TOML table).
    pub args: toml::Table,
}

/// `controller.kind`'s value that names a Python controller.
pub const PYTHON_KIND: &str = "python";

impl Default for ControllerSpec {
    fn default() -> Self {
        Self::Smc(SmcSpec::default())
    }
}

/// `*slot = v` where the scenario sets `v`: a key overriding one field of
/// a controller's default configuration.
fn set<T>(slot: &mut T, v: Option<T>) {
    if let Some(v) = v {
        *slot = v;
    }
}

/// The sliding-mode controller's configuration of `plan` (tests of the
/// `smc` kind).
#[cfg(test)]
pub(crate) fn smc_config(plan: &crate::Plan) -> quad_smc::Config<f64> {
    match &plan.setup.controller {
        ControllerConfig::Smc(c) => *c,
        other => panic!("not the sliding-mode controller: {}", other.kind()),
    }
}

#[cfg(test)]
mod tests {
    //! Every kind is chosen by `controller.kind`, keeps its own keys, and
    //! takes the model a scenario gives the controller.

    use super::ControllerConfig;
    use crate::testing::{plan, refused};

    #[test]
    fn each_kind_builds_its_controller_with_its_telemetry() {
        for (kind, first) in [
            ("smc", "s_roll"),
            ("pid", "pid_vel_sp_x"),
            ("se3", "se3_e_r_x"),
        ] {
            let p = plan(&[&format!("controller.kind=\"{kind}\"")]);
            assert_eq!(p.setup.controller.kind().name(), kind);
            assert_eq!(p.setup.controller.telemetry_channels()[0].name, first);
            let c = quad_sim::controller::build(&p.setup.controller).unwrap();
            assert_eq!(c.telemetry().len(), c.telemetry_channels().len());
        }
    }

    #[test]
    fn switching_the_kind_drops_the_old_kinds_keys_and_keeps_the_model() {
        // A scenario written for the SMC (a preset, a gain), flown by the
        // PID: its keys go, the controller's model stays.
        let p = plan(&[
            "controller.preset=\"paper\"",
            "controller.gains.z.switching=2.0",
            "controller.model.mass=0.7",
            "controller.kind=\"pid\"",
            "controller.gains.roll_rate.p=18.0",
        ]);
        let ControllerConfig::Pid(c) = p.setup.controller else {
            panic!("not the PID: {}", p.setup.controller.kind())
        };
        assert_eq!(c.model.mass, 0.7);
        assert_eq!(c.gains.roll_rate.p, 18.0);
        assert_eq!(
            c.gains.pitch_rate,
            quad_pid::Config::<f64>::tuned().gains.pitch_rate
        );
        // Setting the kind it already has drops nothing.
        let p = plan(&["controller.preset=\"paper\"", "controller.kind=\"smc\""]);
        assert!(!crate::controller::smc_config(&p).feedforward);
    }

    #[test]
    fn the_baselines_keys_are_refused_by_key() {
        for (sets, key, says) in [
            (
                ["controller.kind=\"pid\"", "controller.preset=\"tuned\""],
                "controller.preset",
                "unknown",
            ),
            (
                ["controller.kind=\"pid\"", "controller.gains.roll_rate.p=-1"],
                "controller.gains.roll_rate.p",
                "positive",
            ),
            (
                ["controller.kind=\"pid\"", "controller.tilt_max=2.0"],
                "controller.tilt_max",
                "π/2",
            ),
            (
                ["controller.kind=\"se3\"", "controller.gains.attitude_yaw=0"],
                "controller.gains.attitude_yaw",
                "positive",
            ),
            (
                ["controller.kind=\"se3\"", "controller.gains.integral_z=-1"],
                "controller.gains.integral_z",
                "[0, 1e4]",
            ),
            (
                ["controller.kind=\"se3\"", "controller.model.mass=0"],
                "controller.model.mass",
                "positive",
            ),
        ] {
            refused(&sets, key, says);
        }
    }
}
