//! `[vehicle]` to the plant's [`Params`]: the preset, the overrides, and
//! quad-model's validation, reported by TOML key.

use nalgebra::Vector3;
use quad_model::{ParamError, Params};

use super::check::Context;
use crate::error::ScenarioError;
use crate::schema::{Vehicle, VehiclePreset};

/// The plant's parameters, for a plant step of `plant_dt` s.
pub(super) fn vehicle(cx: &Context, v: &Vehicle, plant_dt: f64) -> Result<Params, ScenarioError> {
    let mut p = match v.preset {
        VehiclePreset::Paper => Params::paper(),
        VehiclePreset::Os4 => Params::os4(),
    };
    macro_rules! set {
        ($($field:ident),*) => { $( if let Some(x) = v.$field { p.$field = x.into(); } )* };
    }
    set!(
        mass,
        gravity,
        arm_length,
        rotor_inertia,
        thrust_coefficient,
        torque_coefficient,
        rotor_speed_min,
        rotor_speed_max,
        motor_time_constant,
        drag_area,
        air_density,
        rotor_radius,
        ground_effect,
        ground_effect_max_gain
    );
    if let Some(i) = v.inertia {
        p.inertia = Vector3::from(i);
    }
    if let Some(c) = v.drag_coefficient {
        p.drag_coefficient = Vector3::from(c);
    }
    p.validate().map_err(|e| {
        let (field, value) = match e {
            ParamError::NotFinite { field, value }
            | ParamError::OutOfRange { field, value, .. }
            | ParamError::Inconsistent { field, value, .. } => (field, value),
            _ => ("", f64::NAN),
        };
        cx.invalid(
            format!("vehicle.{}", toml_field(field)),
            value,
            e.to_string(),
        )
    })?;
    // NOTE: RK4 on the motor lag is unstable once the step exceeds about
    // 2.8 time constants; half a step keeps the lag's factor positive.
    let tau = p.motor_time_constant;
    if tau > 0.0 && tau < plant_dt / 2.0 {
        return Err(cx.invalid(
            "vehicle.motor_time_constant",
            format!("{tau} s"),
            format!(
                "must be 0 (ideal motors) or at least half of sim.plant_dt, {} s: a faster lag than the plant step is unstable under RK4 (real motors take 10 to 100 ms)",
                plant_dt / 2.0
            ),
        ));
    }
    Ok(p)
}

/// Maps a library field name (`inertia.x`) to its TOML form (`inertia[0]`).
fn toml_field(field: &str) -> String {
    field
        .replace(".x", "[0]")
        .replace(".y", "[1]")
        .replace(".z", "[2]")
}

#[cfg(test)]
mod tests {
    //! quad-model's refusals come back under the `[vehicle]` key.

    use super::super::testing::{accepted, refused};

    #[test]
    fn plant_parameters_are_refused_by_key() {
        for (set, key, says) in [
            ("vehicle.mass=-0.65", "vehicle.mass", "positive"),
            ("vehicle.gravity=0", "vehicle.gravity", "positive"),
            (
                "vehicle.inertia=[0.0075, -0.007, 0.013]",
                "vehicle.inertia[1]",
                "positive",
            ),
            (
                "vehicle.inertia=[0.0075, 0.007, 0.03]",
                "vehicle.inertia[2]",
                "inconsistent",
            ),
            (
                "vehicle.rotor_speed_max=150",
                "vehicle.rotor_speed_max",
                "cannot lift",
            ),
            (
                "vehicle.motor_time_constant=-1",
                "vehicle.motor_time_constant",
                "non-negative",
            ),
            (
                "vehicle.ground_effect_max_gain=0.5",
                "vehicle.ground_effect_max_gain",
                "at least 1",
            ),
            (
                "vehicle.drag_coefficient=[1.0, 1.0, -1.0]",
                "vehicle.drag_coefficient[2]",
                "non-negative",
            ),
            (
                "vehicle.rotor_speed_min=500",
                "vehicle.rotor_speed_min",
                "below rotor_speed_max",
            ),
        ] {
            refused(&[set], key, says);
        }
        accepted(&[
            "vehicle.preset=\"os4\"",
            "vehicle.mass=0.8",
            "vehicle.ground_effect=false",
        ]);
    }
}
