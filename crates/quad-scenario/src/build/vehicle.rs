//! `[vehicle]` to the plant's [`Params`]: the preset, the overrides, and
//! quad-model's validation, reported by TOML key.

use nalgebra::Vector3;
use quad_model::{ParamError, Params};

use super::check::Context;
use crate::error::ScenarioError;
use crate::schema::{Vehicle, VehiclePreset};

/// The plant's parameters, for a plant step of `plant_dt` s.
pub(super) fn vehicle(cx: &Context, v: &Vehicle, plant_dt: f64) -> Result<Params, ScenarioError> {
    let preset = match v.preset {
        VehiclePreset::Paper => Params::paper(),
        VehiclePreset::Os4 => Params::os4(),
    };
    let mut p = preset;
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
        if let ParamError::Inconsistent {
            field: "rotor_speed_max",
            reason,
            ..
        } = e
        {
            if reason.contains("cannot lift") {
                return cannot_lift(cx, v, &preset, &p);
            }
        }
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

/// A vehicle its rotors cannot lift: a cross-key check, reported under the
/// key most likely wrong (of those the scenario sets, the one furthest from
/// the preset, in the direction that makes the vehicle too heavy), naming
/// every key involved and what each would need.
fn cannot_lift(cx: &Context, v: &Vehicle, preset: &Params, p: &Params) -> ScenarioError {
    let weight = p.mass * p.gravity;
    let lift = 4.0 * p.thrust_coefficient * p.rotor_speed_max * p.rotor_speed_max;
    // How far each set key moved the vehicle towards not flying (a ratio
    // > 1 makes it heavier or weaker).
    let candidates = [
        ("mass", v.mass.is_some(), p.mass / preset.mass, p.mass),
        (
            "gravity",
            v.gravity.is_some(),
            p.gravity / preset.gravity,
            p.gravity,
        ),
        (
            "thrust_coefficient",
            v.thrust_coefficient.is_some(),
            preset.thrust_coefficient / p.thrust_coefficient,
            p.thrust_coefficient,
        ),
        (
            "rotor_speed_max",
            v.rotor_speed_max.is_some(),
            (preset.rotor_speed_max / p.rotor_speed_max).powi(2),
            p.rotor_speed_max,
        ),
    ];
    let (key, _, _, value) = candidates
        .iter()
        .filter(|c| c.1)
        .max_by(|a, b| a.2.total_cmp(&b.2))
        .copied()
        .unwrap_or(candidates[3]);
    let needed_speed = (weight / (4.0 * p.thrust_coefficient)).sqrt();
    let max_mass = lift / p.gravity;
    let mut message = format!(
        "four rotors cannot lift the vehicle: its weight m g = {} kg × {} m/s² = {:.4} N is at \
         least their most thrust 4 b ω_max² = 4 × {} N·s² × ({} rad/s)² = {:.4} N \
         (vehicle.mass, vehicle.gravity, vehicle.thrust_coefficient, vehicle.rotor_speed_max); \
         it flies with a mass below {:.4} kg, or rotor_speed_max above {:.1} rad/s",
        p.mass,
        p.gravity,
        weight,
        p.thrust_coefficient,
        p.rotor_speed_max,
        lift,
        max_mass,
        needed_speed
    );
    if key == "mass" && p.mass / 1000.0 < max_mass {
        message.push_str(&format!(
            " (a mass in grams? {} g is {} kg)",
            p.mass,
            p.mass / 1000.0
        ));
    }
    cx.invalid(format!("vehicle.{key}"), value, message)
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
        // A cross-key refusal under the key most likely wrong, naming
        // every key involved (issue "first hour, second round", item 6).
        let e = refused(&["vehicle.mass=650"], "vehicle.mass", "cannot lift").to_string();
        for says in [
            "vehicle.rotor_speed_max",
            "vehicle.thrust_coefficient",
            "a mass in grams? 650 g is 0.65 kg",
            "rotor_speed_max above",
        ] {
            assert!(e.contains(says), "{says}: {e}");
        }
        refused(
            &["vehicle.mass=0.8", "vehicle.thrust_coefficient=1e-6"],
            "vehicle.thrust_coefficient",
            "cannot lift",
        );
        accepted(&[
            "vehicle.preset=\"os4\"",
            "vehicle.mass=0.8",
            "vehicle.ground_effect=false",
        ]);
    }
}
