//! `[vehicle]` to the plant's [`Params`]: the preset, the overrides, and
//! quad-model's validation, reported by TOML key.

use quad_model::{ParamError, Params};

use super::check::Context;
use crate::error::ScenarioError;
use crate::schema::Vehicle;
use crate::vehicles;

/// The plant's parameters, for a plant step of `plant_dt` s: the preset
/// of the vehicle library, then the scenario's keys.
pub(super) fn vehicle(cx: &Context, v: &Vehicle, plant_dt: f64) -> Result<Params, ScenarioError> {
    let name = v.preset.name();
    let preset = vehicles::find(name)
        .map_err(|why| cx.invalid("vehicle.preset", format!("{name:?}"), why))?
        .params;
    let mut p = preset;
    vehicles::apply(&mut p, v);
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
        let (field, value) = vehicles::param_field(&e);
        let key = vehicles::toml_field(field);
        cx.invalid(format!("vehicle.{key}"), value, e.to_string())
    })?;
    // NOTE: RK4 on the motor lag is unstable once the step exceeds about
    // 2.8 time constants; half a step keeps the lag's factor positive.
    for (key, tau) in [
        ("vehicle.motor_time_constant", p.motor_time_constant),
        (
            "vehicle.motor_time_constant_falling",
            p.falling_time_constant(),
        ),
    ] {
        if tau > 0.0 && tau < plant_dt / 2.0 {
            return Err(cx.invalid(
            key,
            format!("{tau} s"),
            format!(
                "must be 0 (ideal motors) or at least half of sim.plant_dt, {} s: a faster lag than the plant step is unstable under RK4 (real motors take 10 to 100 ms)",
                plant_dt / 2.0
            ),
        ));
        }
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

#[cfg(test)]
mod tests {
    //! quad-model's refusals come back under the `[vehicle]` key.

    use super::super::testing::{accepted, plan, refused};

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
            // The rotor aerodynamics' keys (issue 27, item 3).
            (
                "vehicle.rotor_drag_coefficient=-1e-4",
                "vehicle.rotor_drag_coefficient",
                "non-negative",
            ),
            (
                "vehicle.rotor_inflow_coefficient=nan",
                "vehicle.rotor_inflow_coefficient",
                "finite",
            ),
            (
                "vehicle.translational_lift_coefficient=inf",
                "vehicle.translational_lift_coefficient",
                "finite",
            ),
            (
                "vehicle.flapping_coefficient=1e30",
                "vehicle.flapping_coefficient",
                "from 0 to 1",
            ),
            (
                "vehicle.parasitic_drag=[0.005, 0.005, -0.01]",
                "vehicle.parasitic_drag[2]",
                "non-negative",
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

    /// Issue 27: every preset of the library by name; an unknown name
    /// lists them with a did-you-mean; keys beside a preset override it,
    /// and a preset plus overrides that break a consistency check are
    /// refused naming the keys.
    #[test]
    fn presets_by_name_overridden_and_refused_by_key() {
        for name in crate::vehicles::names() {
            let p = plan(&[&format!("vehicle.preset=\"{name}\"")]).setup.plant;
            assert_eq!(p, crate::vehicles::find(name).unwrap().params, "{name}");
        }
        let e = refused(
            &["vehicle.preset=\"crazyflie-21\""],
            "vehicle.preset",
            "did you mean `crazyflie-2.1`?",
        )
        .to_string();
        assert!(e.contains("`x500`") && e.contains("`hummingbird`"), "{e}");
        // An override keeps the rest of the preset.
        let p = plan(&["vehicle.preset=\"x500\"", "vehicle.mass=2.5"])
            .setup
            .plant;
        assert_eq!(p.mass, 2.5);
        assert_eq!(p.motor_time_constant_falling, Some(0.025));
        // `motor_time_constant` alone makes the motors symmetric.
        let p = plan(&[
            "vehicle.preset=\"x500\"",
            "vehicle.motor_time_constant=0.02",
        ])
        .setup
        .plant;
        assert_eq!(p.falling_time_constant(), 0.02);
        // The Crazyflie's rotors cannot lift a 70 g vehicle.
        refused(
            &["vehicle.preset=\"crazyflie-2.1\"", "vehicle.mass=0.07"],
            "vehicle.mass",
            "cannot lift",
        );
        // Overrides that break a consistency check with the preset's other
        // values: refused under the key, saying which check.
        refused(
            &[
                "vehicle.preset=\"hummingbird\"",
                "vehicle.inertia=[3.65e-3, 3.68e-3, 8e-3]",
            ],
            "vehicle.inertia[2]",
            "cannot exceed the sum of the other two",
        );
        refused(
            &["vehicle.preset=\"x500\"", "vehicle.rotor_speed_min=800"],
            "vehicle.rotor_speed_min",
            "hover rotor speed",
        );
        refused(
            &[
                "vehicle.preset=\"x500\"",
                "vehicle.motor_time_constant_falling=0",
            ],
            "vehicle.motor_time_constant_falling",
            "exactly when motor_time_constant",
        );
        // A time constant below half the plant step, from the preset.
        refused(
            &[
                "vehicle.preset=\"hummingbird\"",
                "sim.plant_dt=0.02",
                "sim.inner_rate=50.0",
                "sim.outer_rate=50.0",
            ],
            "vehicle.motor_time_constant",
            "at least half of sim.plant_dt",
        );
    }
}
