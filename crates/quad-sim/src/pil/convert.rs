//! The scenario's controller configuration and mission, f64 on the host,
//! as the board's f32 messages.

use quad_guidance::Segment;
use quad_pil::wire::{Configure, ControllerSetup, Down, MISSION_CAPACITY, VERSION};
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::PilError;
use crate::setup::{RunMission, Timing};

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

/// The messages that configure the board, in order: the configuration,
/// one per segment, `Start`.
pub(super) fn session(
    config: &quad_smc::Config<f64>,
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
        controller: ControllerSetup::Smc(to_f32("controller", config)?),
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
}
