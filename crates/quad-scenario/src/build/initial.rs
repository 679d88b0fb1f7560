//! `[initial]` to the plant's initial [`State`].

use quad_model::{Params, State};

use super::check::Context;
use crate::error::ScenarioError;
use crate::schema::{Initial, InitialRotors};

/// The initial state, above the ground, every component finite.
pub(super) fn initial_state(
    cx: &Context,
    i: &Initial,
    plant: &Params,
) -> Result<State, ScenarioError> {
    let position = cx.within3(
        "initial.position",
        i.position,
        1e6,
        "must be a finite position within ±1e6 m (1000 km) of the origin",
    )?;
    if position.z < 0.0 {
        return Err(cx.invalid(
            "initial.position[2]",
            position.z,
            "must be ≥ 0: the ground is z = 0 and z points up",
        ));
    }
    let velocity = cx.within3(
        "initial.velocity",
        i.velocity,
        100.0,
        "must be a finite speed within ±100 m/s per axis",
    )?;
    let a = cx.within3(
        "initial.attitude",
        i.attitude,
        100.0,
        "must be a finite angle within ±100 rad",
    )?;
    let body_rate = cx.within3(
        "initial.body_rate",
        i.body_rate,
        100.0,
        "must be a finite rate within ±100 rad/s per axis (about 16 turns per second)",
    )?;
    let mut state = State::at_rest(position).with_euler(a.x, a.y, a.z);
    state.velocity = velocity;
    state.body_rate = body_rate;
    if i.rotors == InitialRotors::Hover {
        let w = plant.hover_rotor_speed();
        state.rotor_speed = [w; 4];
    }
    Ok(state)
}

#[cfg(test)]
mod tests {
    //! The initial state is finite and above the ground.

    use super::super::testing::{accepted, refused};

    #[test]
    fn initial_state_is_finite_and_above_the_ground() {
        for (set, key) in [
            ("initial.position=[0.0, nan, 1.0]", "initial.position[1]"),
            ("initial.velocity=[inf, 0.0, 0.0]", "initial.velocity[0]"),
            ("initial.attitude=[0.0, 0.0, nan]", "initial.attitude[2]"),
            ("initial.body_rate=[0.0, -inf, 0.0]", "initial.body_rate[1]"),
        ] {
            refused(&[set], key, "finite");
        }
        refused(
            &["initial.position=[0.0, 0.0, -0.1]"],
            "initial.position[2]",
            "ground is z = 0",
        );
        accepted(&[
            "initial.position=[1.0, 2.0, 3.0]",
            "initial.rotors=\"hover\"",
        ]);
    }
}
