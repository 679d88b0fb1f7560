//! The scenario's controller configuration and mission, f64 on the host,
//! as the board's f32 messages.

use quad_guidance::Segment;
use quad_pil::wire::{Configure, ControllerSetup, Down, MISSION_CAPACITY, TELEMETRY_MAX, VERSION};
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::PilError;
use quad_sim::controller::ControllerConfig;
use quad_sim::setup::{RunMission, Timing};

/// `value` with every f64 rounded to the nearest f32: through a TOML value,
/// whose floats keep infinities (a JSON value would not), so the types need
/// no conversion code of their own.
fn to_f32<A: Serialize, B: DeserializeOwned>(what: &str, value: &A) -> Result<B, PilError> {
    let fail = |e: &dyn std::fmt::Display| PilError::Config(format!("{what}: {e}"));
    toml::Value::try_from(value)
        .map_err(|e| fail(&e))?
        .try_into()
        .map_err(|e| fail(&e))
}

/// The scenario's controller as the board builds it: its configuration
/// rounded to f32, checked here by the same constructor the board calls,
/// so that a value that is valid in f64 but not once rounded (a
/// `min_thrust_ratio` of 1 - 1e-12 becomes 1) is refused before the board
/// starts, by name. Any kind of quad-controllers' list: the configuration
/// crosses as the list's enum.
fn controller(config: &ControllerConfig) -> Result<ControllerSetup, PilError> {
    let kind = config.kind();
    let channels = config.telemetry_channels().len();
    if channels > TELEMETRY_MAX {
        return Err(PilError::Config(format!(
            "controller.kind = \"{kind}\" has {channels} telemetry channels, a reply carries {TELEMETRY_MAX}"
        )));
    }
    let setup: ControllerSetup = to_f32("controller", config)?;
    setup.build().map_err(|e| {
        PilError::Config(format!(
            "the [controller] (kind \"{kind}\") rounded to f32, the board's precision, is refused: {e}; choose values that stay in range once rounded to f32"
        ))
    })?;
    Ok(setup)
}

/// The messages that configure the board, in order: the configuration,
/// one per segment, `Start`.
///
/// # Errors
///
/// [`PilError::Config`]: the mission is longer than the board holds, or
/// the controller refuses its f32 configuration.
pub(super) fn session(
    config: &ControllerConfig,
    mission: &RunMission,
    timing: &Timing,
) -> Result<Vec<Down>, PilError> {
    if mission.len() > MISSION_CAPACITY {
        return Err(PilError::Config(format!(
            "the mission has {} segments, the board holds {MISSION_CAPACITY}",
            mission.len()
        )));
    }
    let mut messages = vec![Down::Configure(Configure {
        version: VERSION,
        controller: controller(config)?,
        segments: mission.len() as u16,
        outer_every: timing.outer_every,
        inner_dt: timing.inner_dt() as f32,
        outer_dt: timing.outer_dt() as f32,
    })];
    for (index, segment) in mission.iter().enumerate() {
        let segment: Segment<f32> = to_f32(&format!("mission segment {index}"), segment)?;
        messages.push(Down::Segment {
            index: index as u16,
            segment,
        });
    }
    messages.push(Down::Start);
    Ok(messages)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every f64 of the configuration becomes the nearest f32, infinite
    /// limits included.
    #[test]
    fn the_f32_configuration_is_the_f64_one_rounded() {
        let c64 = quad_smc::Config::<f64>::tuned();
        let c32: quad_smc::Config<f32> = to_f32("controller", &c64).unwrap();
        assert_eq!(c32.model.mass, c64.model.mass as f32);
        assert_eq!(c32.model.rotor_speed_max, c64.model.rotor_speed_max as f32);
        let mut odd = c64;
        odd.model.rotor_speed_max = f64::INFINITY;
        let c32: quad_smc::Config<f32> = to_f32("controller", &odd).unwrap();
        assert_eq!(c32.model.rotor_speed_max, f32::INFINITY);
    }

    /// Each kind crosses as its own configuration, every value the f64
    /// one rounded: the PID's integral limits and the SE(3)'s gains.
    #[test]
    fn every_kind_crosses_as_its_own_setup() {
        let pid = quad_pid::Config::<f64>::tuned();
        let ControllerSetup::Pid(c) = controller(&ControllerConfig::Pid(pid)).unwrap() else {
            panic!("not the PID's setup")
        };
        assert_eq!(
            c.gains.roll_rate.integral_limit,
            pid.gains.roll_rate.integral_limit as f32
        );
        assert_eq!(c.tilt_max, pid.tilt_max as f32);
        assert_eq!(c.feedforward, pid.feedforward);
        let se3 = quad_se3::Config::<f64>::tuned();
        let ControllerSetup::Se3(c) = controller(&ControllerConfig::Se3(se3)).unwrap() else {
            panic!("not the SE(3)'s setup")
        };
        assert_eq!(
            c.gains.attitude_roll_pitch,
            se3.gains.attitude_roll_pitch as f32
        );
        assert_eq!(c.integral_limit, se3.integral_limit as f32);
        let smc = quad_smc::Config::<f64>::tuned();
        assert!(matches!(
            controller(&ControllerConfig::Smc(smc)).unwrap(),
            ControllerSetup::Smc(_)
        ));
    }

    /// A value valid in f64 that rounds out of range in f32 is refused on
    /// the host, naming the field, before a board is started.
    #[test]
    fn a_configuration_invalid_in_f32_is_refused_by_name() {
        let mut pid = quad_pid::Config::<f64>::tuned();
        pid.min_thrust_ratio = 1.0 - 1e-12;
        pid.validate().unwrap();
        let e = controller(&ControllerConfig::Pid(pid)).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, PilError::Config(_)), "{text}");
        assert!(
            text.contains("kind \"pid\"")
                && text.contains("`min_thrust_ratio` must be in [0, 1), got 1"),
            "{text}"
        );
    }
}
