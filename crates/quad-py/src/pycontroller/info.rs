//! `quadsim._run_info`: a scenario's vehicle, controller model and timing
//! for the pure-Python adapters.

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `_run_info(scenario) -> dict`: what a pure-Python controller adapter
/// (`quadsim.rotorpy`) needs of a scenario: the plant's `vehicle`
/// (quad-model's `Params`, SI units), the controller's `model` (the
/// `[controller.model]` quad-control's `ModelParams`) and the `timing`
/// (`plant_dt`, `inner_dt`, `outer_dt`, `duration`, s).
#[pyfunction]
#[pyo3(name = "_run_info")]
pub fn run_info<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = crate::scenario::resolve(scenario, &[])?;
    let plan = scenario.plan()?;
    let p = &plan.setup.plant;
    let vehicle = PyDict::new(py);
    vehicle.set_item("mass", p.mass)?;
    vehicle.set_item("gravity", p.gravity)?;
    vehicle.set_item("arm_length", p.arm_length)?;
    vehicle.set_item("inertia", [p.inertia.x, p.inertia.y, p.inertia.z])?;
    vehicle.set_item("rotor_inertia", p.rotor_inertia)?;
    vehicle.set_item("thrust_coefficient", p.thrust_coefficient)?;
    vehicle.set_item("torque_coefficient", p.torque_coefficient)?;
    vehicle.set_item("rotor_speed_min", p.rotor_speed_min)?;
    vehicle.set_item("rotor_speed_max", p.rotor_speed_max)?;
    vehicle.set_item("motor_time_constant", p.motor_time_constant)?;
    vehicle.set_item("motor_time_constant_falling", p.falling_time_constant())?;
    vehicle.set_item(
        "drag_coefficient",
        [
            p.drag_coefficient.x,
            p.drag_coefficient.y,
            p.drag_coefficient.z,
        ],
    )?;
    vehicle.set_item("drag_area", p.drag_area)?;
    vehicle.set_item("air_density", p.air_density)?;
    vehicle.set_item("rotor_radius", p.rotor_radius)?;
    vehicle.set_item("ground_effect", p.ground_effect)?;
    let m = plan.setup.controller.model();
    let model = PyDict::new(py);
    for (k, v) in [
        ("mass", m.mass),
        ("gravity", m.gravity),
        ("arm_length", m.arm_length),
        ("ixx", m.ixx),
        ("iyy", m.iyy),
        ("izz", m.izz),
        ("rotor_inertia", m.rotor_inertia),
        ("thrust_coefficient", m.thrust_coefficient),
        ("torque_coefficient", m.torque_coefficient),
        ("rotor_speed_min", m.rotor_speed_min),
        ("rotor_speed_max", m.rotor_speed_max),
    ] {
        model.set_item(k, v)?;
    }
    let t = plan.setup.timing;
    let timing = PyDict::new(py);
    timing.set_item("plant_dt", t.plant_dt)?;
    timing.set_item("inner_dt", t.inner_dt())?;
    timing.set_item("outer_dt", t.outer_dt())?;
    timing.set_item("duration", t.duration)?;
    let d = PyDict::new(py);
    d.set_item("vehicle", vehicle)?;
    d.set_item("model", model)?;
    d.set_item("timing", timing)?;
    Ok(d)
}
