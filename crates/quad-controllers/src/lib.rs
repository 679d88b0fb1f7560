//! The one list of quadsim's built-in flight controllers.
//!
//! [`Kind`] names them (a scenario's `controller.kind`), [`Config`] holds
//! one's validated configuration and [`Controller`] one built controller,
//! which is a [`FlightController`] itself. All three are generated from the
//! list in this file, and every crate that handles the kinds (quad-sim's
//! closed loop, the scenario's specs, the PIL wire and the board's
//! dispatch, quad-pil-host, the Python classes, `quad init`) matches on them
//! exhaustively: a controller added to the list compiles nowhere until every
//! place handles it, and one missing from it flies nowhere.
//!
//! Adding a built-in controller is its crate (exporting `Config<T>`,
//! `Controller<T>` with `Controller::new(Config<T>)`, and `TELEMETRY`), its
//! scenario spec, and one entry in [`for_each_controller`]
//! (docs/extending.md).
//!
//! Generic over `f32`/`f64`, `no_std`, no heap.

#![cfg_attr(not(any(test, feature = "std")), no_std)]

pub use quad_pid;
pub use quad_se3;
pub use quad_smc;

use quad_control::{Channel, Command, FlightController, Measurement, ModelParams, Real, Setpoint};

/// Calls `$callback! { ... }` with the list of built-in controllers, one
/// entry each: its doc line, its `Kind` variant, its `controller.kind`
/// name, its crate (re-exported here: `quad_controllers::quad_smc`) and
/// the type of its scenario spec (named in quad-scenario's `controller`
/// module).
///
/// The order is the docs' and the wire's: [`Config`]'s variant index is
/// its tag on the PIL link, so append, never reorder.
#[macro_export]
macro_rules! for_each_controller {
    ($callback:ident) => {
        $callback! {
            /// The paper's cascaded sliding-mode controller (quad-smc).
            Smc, "smc", quad_smc, SmcSpec;
            /// PX4-style cascaded PID (quad-pid).
            Pid, "pid", quad_pid, PidSpec;
            /// Geometric tracking on SE(3), Lee et al. 2010 (quad-se3).
            Se3, "se3", quad_se3, Se3Spec;
        }
    };
}

macro_rules! define {
    ($( $(#[$doc:meta])* $variant:ident, $name:literal, $krate:ident, $spec:ident; )+) => {
        /// The kinds of controller: the values of a scenario's
        /// `controller.kind`.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
        pub enum Kind {
            $(
                $(#[$doc])*
                #[cfg_attr(feature = "serde", serde(rename = $name))]
                $variant,
            )+
        }

        impl Kind {
            /// Every kind, in the order of the docs.
            pub const ALL: [Kind; [$($name),+].len()] = [$(Kind::$variant),+];

            /// The `controller.kind` value, e.g. `"smc"`.
            pub fn name(self) -> &'static str {
                match self {
                    $(Kind::$variant => $name,)+
                }
            }

            /// The kind called `name`, if any.
            pub fn from_name(name: &str) -> Option<Self> {
                Self::ALL.iter().copied().find(|k| k.name() == name)
            }

            /// The channels of the kind's telemetry.
            pub fn telemetry_channels(self) -> &'static [Channel] {
                match self {
                    $(Kind::$variant => &$krate::TELEMETRY,)+
                }
            }
        }

        /// A controller refused its configuration: its crate's own error.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub enum ConfigError {
            $(
                $(#[$doc])*
                $variant($krate::ConfigError),
            )+
        }

        impl core::fmt::Display for ConfigError {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                match self {
                    $(ConfigError::$variant(e) => e.fmt(f),)+
                }
            }
        }

        /// A validated configuration of one controller, ready to build.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
        #[cfg_attr(feature = "serde", serde(bound = "T: serde::Serialize + serde::de::DeserializeOwned"))]
        pub enum Config<T: Real> {
            $(
                $(#[$doc])*
                $variant($krate::Config<T>),
            )+
        }

        impl<T: Real> Config<T> {
            /// Its kind.
            pub fn kind(&self) -> Kind {
                match self {
                    $(Config::$variant(_) => Kind::$variant,)+
                }
            }

            /// The channels of its controller's telemetry.
            pub fn telemetry_channels(&self) -> &'static [Channel] {
                self.kind().telemetry_channels()
            }

            /// The controller's model of the vehicle.
            pub fn model(&self) -> &ModelParams<T> {
                match self {
                    $(Config::$variant(c) => &c.model,)+
                }
            }

            /// Builds the controller.
            ///
            /// # Errors
            ///
            /// [`ConfigError`], the controller's refusal of its
            /// configuration (which a validated scenario does not have).
            pub fn build(&self) -> Result<Controller<T>, ConfigError> {
                match self {
                    $(
                        Config::$variant(c) => $krate::Controller::new(*c)
                            .map(Controller::$variant)
                            .map_err(ConfigError::$variant),
                    )+
                }
            }
        }

        /// One built controller of any kind, itself a [`FlightController`]
        /// (each update a match on the kind).
        #[derive(Clone, Debug)]
        #[allow(clippy::large_enum_variant)]
        pub enum Controller<T: Real> {
            $(
                $(#[$doc])*
                $variant($krate::Controller<T>),
            )+
        }

        impl<T: Real> Controller<T> {
            /// Its kind.
            pub fn kind(&self) -> Kind {
                match self {
                    $(Controller::$variant(_) => Kind::$variant,)+
                }
            }

            /// The controller as the trait.
            #[inline]
            pub fn as_dyn(&mut self) -> &mut dyn FlightController<T> {
                match self {
                    $(Controller::$variant(c) => c,)+
                }
            }

            #[inline]
            fn as_ref(&self) -> &dyn FlightController<T> {
                match self {
                    $(Controller::$variant(c) => c,)+
                }
            }
        }
    };
}

for_each_controller!(define);

/// Its `controller.kind` name.
impl core::fmt::Display for Kind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// The kind a scenario flies when it names none: the paper's controller.
impl Default for Kind {
    fn default() -> Self {
        Kind::Smc
    }
}

impl<T: Real> FlightController<T> for Controller<T> {
    #[inline]
    fn update_outer(&mut self, meas: &Measurement<T>, setpoint: &Setpoint<T>, dt: T) {
        self.as_dyn().update_outer(meas, setpoint, dt);
    }

    #[inline]
    fn update_inner(&mut self, meas: &Measurement<T>, dt: T) -> Command<T> {
        self.as_dyn().update_inner(meas, dt)
    }

    fn reset(&mut self) {
        self.as_dyn().reset();
    }

    fn model(&self) -> &ModelParams<T> {
        self.as_ref().model()
    }

    fn telemetry_channels(&self) -> &'static [Channel] {
        self.as_ref().telemetry_channels()
    }

    fn telemetry(&self) -> &[T] {
        self.as_ref().telemetry()
    }
}

impl core::error::Error for ConfigError {}

#[cfg(test)]
mod tests {
    //! The list's kinds have distinct names that read back, and each kind's
    //! configuration builds the controller of that kind, whose telemetry
    //! is its crate's.

    use super::*;

    fn tuned(kind: Kind) -> Config<f64> {
        match kind {
            Kind::Smc => Config::Smc(quad_smc::Config::tuned()),
            Kind::Pid => Config::Pid(quad_pid::Config::tuned()),
            Kind::Se3 => Config::Se3(quad_se3::Config::tuned()),
        }
    }

    #[test]
    fn every_kind_has_its_own_name_and_reads_back() {
        for (i, a) in Kind::ALL.iter().enumerate() {
            assert_eq!(Kind::from_name(a.name()), Some(*a));
            for b in &Kind::ALL[i + 1..] {
                assert_ne!(a.name(), b.name());
            }
        }
        assert_eq!(Kind::from_name("lqr"), None);
        assert_eq!(Kind::default(), Kind::Smc);
    }

    #[test]
    fn each_configuration_builds_its_kind_with_its_crates_telemetry() {
        for kind in Kind::ALL {
            let config = tuned(kind);
            assert_eq!(config.kind(), kind);
            let controller = config.build().unwrap();
            assert_eq!(controller.kind(), kind);
            assert_eq!(controller.telemetry_channels(), kind.telemetry_channels());
            assert_eq!(
                controller.telemetry().len(),
                kind.telemetry_channels().len()
            );
            assert_eq!(controller.model(), config.model());
        }
        let mut bad = quad_pid::Config::<f64>::tuned();
        bad.model.mass = -1.0;
        assert!(matches!(Config::Pid(bad).build(), Err(ConfigError::Pid(_))));
    }
}
