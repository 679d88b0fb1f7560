//! `quadsim.Plant`: quad-model's plant and sensors, stepped from Python.

use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quad_model::sensors::Sensors;
use quad_model::{Environment, Params};

use crate::convert;
use crate::errors;

/// The quadrotor plant (quad-model): 6-DOF rigid body, rotors, drag, ground,
/// RK4, with its sensors.
///
/// `params` takes the keys of a scenario's `[vehicle]` table (`preset`,
/// `mass`, `inertia`, `motor_time_constant`, ...), `state` those of
/// `[initial]` (`position`, `velocity`, `attitude` as Z-Y-X Euler angles,
/// `body_rate`, `rotors = "stopped" | "hover"`), `noise` those of `[noise]`;
/// `seed` seeds the sensor noise.
#[pyclass(module = "quadsim")]
pub struct Plant {
    plant: quad_model::Plant,
    sensors: Sensors,
    sensor_config: quad_model::sensors::SensorConfig,
    seed: u64,
}

/// A 3-vector argument (zeros when absent), every component finite.
fn vec3(value: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Vector3<f64>> {
    match value.filter(|v| !v.is_none()) {
        None => Ok(Vector3::zeros()),
        Some(v) => {
            let v = convert::floats::<3>(v, what)?;
            if v.iter().any(|x| !x.is_finite()) {
                return Err(errors::scenario(format!(
                    "{what} = {v:?}: every component must be finite"
                )));
            }
            Ok(Vector3::from(v))
        }
    }
}

pub(crate) fn params_dict<'py>(py: Python<'py>, p: &Params) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mass", p.mass)?;
    d.set_item("gravity", p.gravity)?;
    d.set_item("arm_length", p.arm_length)?;
    d.set_item("inertia", [p.inertia.x, p.inertia.y, p.inertia.z])?;
    d.set_item("rotor_inertia", p.rotor_inertia)?;
    d.set_item("thrust_coefficient", p.thrust_coefficient)?;
    d.set_item("torque_coefficient", p.torque_coefficient)?;
    d.set_item("rotor_speed_min", p.rotor_speed_min)?;
    d.set_item("rotor_speed_max", p.rotor_speed_max)?;
    d.set_item("motor_time_constant", p.motor_time_constant)?;
    d.set_item("motor_time_constant_falling", p.falling_time_constant())?;
    let c = p.drag_coefficient;
    d.set_item("drag_coefficient", [c.x, c.y, c.z])?;
    d.set_item("drag_area", p.drag_area)?;
    d.set_item("air_density", p.air_density)?;
    d.set_item("rotor_radius", p.rotor_radius)?;
    d.set_item("ground_effect", p.ground_effect)?;
    d.set_item("ground_effect_max_gain", p.ground_effect_max_gain)?;
    d.set_item("rotor_drag_coefficient", p.rotor_drag_coefficient)?;
    d.set_item("rotor_inflow_coefficient", p.rotor_inflow_coefficient)?;
    d.set_item(
        "translational_lift_coefficient",
        p.translational_lift_coefficient,
    )?;
    d.set_item("flapping_coefficient", p.flapping_coefficient)?;
    let c = p.parasitic_drag;
    d.set_item("parasitic_drag", [c.x, c.y, c.z])?;
    Ok(d)
}

#[pymethods]
impl Plant {
    #[new]
    #[pyo3(signature = (params = None, state = None, noise = None, seed = None))]
    fn new(
        params: Option<&Bound<'_, PyAny>>,
        state: Option<&Bound<'_, PyAny>>,
        noise: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let seed = convert::seed(seed, "seed")?.unwrap_or(0);
        let plan = convert::partial_plan(
            "<Plant>",
            &[("vehicle", params), ("initial", state), ("noise", noise)],
        )?;
        let setup = plan.setup;
        let plant = quad_model::Plant::new(setup.plant, setup.initial)
            .map_err(|e| errors::simulation(format!("<Plant>: {e}")))?;
        let sensors = Sensors::new(&setup.sensors, seed)
            .map_err(|e| errors::simulation(format!("<Plant>: noise: {e}")))?;
        Ok(Self {
            plant,
            sensors,
            sensor_config: setup.sensors,
            seed,
        })
    }

    /// Back to the initial state, time 0 and the sensors' first sample.
    fn reset(&mut self) -> PyResult<()> {
        self.plant.reset();
        self.sensors = Sensors::new(&self.sensor_config, self.seed)
            .map_err(|e| errors::simulation(format!("<Plant>: noise: {e}")))?;
        Ok(())
    }

    /// One RK4 step of `dt` s (in (0, 0.05]) with the rotor speed commands
    /// (4,) rad/s, the wind (world, m/s), the disturbance force (world, N)
    /// and torque (body, N·m), all held over the step. Raises
    /// `ScenarioError` for a bad argument (named), `SimulationError` when the
    /// step would leave a non-finite state; the plant then keeps its state.
    #[pyo3(signature = (rotor_commands, dt, wind = None, force = None, torque = None))]
    fn step(
        &mut self,
        rotor_commands: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
        wind: Option<&Bound<'_, PyAny>>,
        force: Option<&Bound<'_, PyAny>>,
        torque: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let command = convert::floats::<4>(rotor_commands, "rotor_commands")?;
        let dt = crate::args::number(dt, "dt")?;
        let max = quad_scenario::MAX_PLANT_DT;
        if !(dt > 0.0 && dt <= max) {
            return Err(errors::argument(format!(
                "dt = {dt}: must be in (0, {max}] s (a scenario's sim.plant_dt bound)"
            )));
        }
        let env = Environment {
            wind: vec3(wind, "wind")?,
            force: vec3(force, "force")?,
            torque: vec3(torque, "torque")?,
        };
        // NOTE: finite inputs can still be absurd (a 1e300 m/s wind); the
        // step is taken on a copy and kept only if the state stays finite.
        let mut next = self.plant.clone();
        next.step(&command, &env, dt);
        if !next.state().is_finite() {
            return Err(errors::simulation(format!(
                "the step diverged (the state is no longer finite) with rotor_commands = {command:?}, \
                 wind = {:?}, force = {:?}, torque = {:?}, dt = {dt}; the plant keeps its previous state",
                env.wind.as_slice(),
                env.force.as_slice(),
                env.torque.as_slice()
            )));
        }
        self.plant = next;
        Ok(())
    }

    /// Replaces the whole state: `position` (m) and `velocity` (m/s), world
    /// frame; `quaternion` body → world `[w, x, y, z]` (renormalised; its
    /// norm must be 1 within 1e-6); `body_rate` (rad/s, body frame);
    /// `rotor_speeds` (4,) rad/s within the limits. The clock runs on.
    /// Raises `ArgumentError` for a malformed argument and `ScenarioError`
    /// naming the component that is not finite, below the ground or outside
    /// the limits; the plant then keeps its state.
    fn set_state(
        &mut self,
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        quaternion: &Bound<'_, PyAny>,
        body_rate: &Bound<'_, PyAny>,
        rotor_speeds: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let q = convert::floats::<4>(quaternion, "quaternion")?;
        let state = quad_model::State {
            position: Vector3::from(convert::floats::<3>(position, "position")?),
            velocity: Vector3::from(convert::floats::<3>(velocity, "velocity")?),
            attitude: nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
                q[0], q[1], q[2], q[3],
            )),
            body_rate: Vector3::from(convert::floats::<3>(body_rate, "body_rate")?),
            rotor_speed: convert::floats::<4>(rotor_speeds, "rotor_speeds")?,
        };
        self.plant
            .set_state(state)
            .map_err(|e| errors::scenario(format!("<Plant>.set_state: {e}")))
    }

    /// The time derivative of the state now (quad-model's
    /// `dynamics::derivative`, rotor aerodynamics included where the
    /// vehicle has them) for the rotor speed commands (4,) rad/s (clamped
    /// to the limits), the wind (world, m/s), the disturbance force (world,
    /// N) and torque (body, N·m): (17,) `[ẋ, ẏ, ż, v̇x, v̇y, v̇z, q̇w, q̇x, q̇y,
    /// q̇z, ṗ, q̇, ṙ, ω̇1..ω̇4]` (m/s, m/s², 1/s, rad/s², rad/s²). No ground
    /// contact (a constraint between steps, not part of the derivative).
    #[pyo3(signature = (rotor_commands, wind = None, force = None, torque = None))]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        rotor_commands: &Bound<'_, PyAny>,
        wind: Option<&Bound<'_, PyAny>>,
        force: Option<&Bound<'_, PyAny>>,
        torque: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let command = convert::floats::<4>(rotor_commands, "rotor_commands")?;
        let env = Environment {
            wind: vec3(wind, "wind")?,
            force: vec3(force, "force")?,
            torque: vec3(torque, "torque")?,
        };
        let d = self.plant.derivative(&command, &env);
        let mut v = Vec::with_capacity(17);
        v.extend_from_slice(d.position.as_slice());
        v.extend_from_slice(d.velocity.as_slice());
        let q = d.attitude;
        v.extend_from_slice(&[q.w, q.i, q.j, q.k]);
        v.extend_from_slice(d.body_rate.as_slice());
        v.extend_from_slice(&d.rotor_speed);
        Ok(PyArray1::from_vec(py, v))
    }

    /// The true state `x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r` (m,
    /// m/s, rad, rad/s), the CSV's order.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let s = self.plant.state();
        let e = s.euler();
        let mut v = Vec::with_capacity(12);
        v.extend_from_slice(s.position.as_slice());
        v.extend_from_slice(s.velocity.as_slice());
        v.extend_from_slice(&[e.roll, e.pitch, e.yaw]);
        v.extend_from_slice(s.body_rate.as_slice());
        PyArray1::from_vec(py, v)
    }

    /// The attitude quaternion body → world, `[w, x, y, z]`.
    #[getter]
    fn quaternion<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let q = self.plant.state().attitude.quaternion();
        PyArray1::from_vec(py, vec![q.w, q.i, q.j, q.k])
    }

    /// Rotor speeds `w1..w4`, rad/s.
    #[getter]
    fn rotor_speeds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.plant.state().rotor_speed)
    }

    /// Simulated time since the start or the last reset, s.
    #[getter]
    fn time(&self) -> f64 {
        self.plant.time()
    }

    /// True when the vehicle rests on the ground.
    #[getter]
    fn on_ground(&self) -> bool {
        self.plant.on_ground()
    }

    /// The physical parameters, validated, as a dict (SI units).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_dict(py, self.plant.params())
    }

    /// What the sensors report now, in the order of `state` (noise and bias
    /// as configured; exact without `noise`). Each call draws new noise.
    fn measure<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let m = self.sensors.measure(self.plant.state());
        let mut v = Vec::with_capacity(12);
        for part in [m.position, m.velocity, m.attitude, m.body_rate] {
            v.extend_from_slice(part.as_slice());
        }
        PyArray1::from_vec(py, v)
    }

    fn __repr__(&self) -> String {
        let s = self.plant.state();
        format!(
            "Plant(t={:.4}, position=[{:.4}, {:.4}, {:.4}])",
            self.plant.time(),
            s.position.x,
            s.position.y,
            s.position.z
        )
    }
}
