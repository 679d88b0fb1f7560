"""RotorPy's controller interface in quadsim's loop (quadsim.rotorpy):
RotorPy's own SE3Control, flown unchanged through ``quadsim.run``, flies
the trajectory RotorPy's own ``Environment`` flies with the same vehicle
(``quadsim.rotorpy.quad_params``), in every control abstraction.

The scenario is one both simulators model alike: no aerodynamics (drag,
ground effect, rotor gyroscopics off), no noise, no wind, RotorPy's gravity
(9.81), the same motor time constant (RotorPy needs one above zero), the
controller at RotorPy's step (100 Hz, both loops), started at hover. What
is left is integration: quadsim's fixed-step RK4 (plant step 0.5 ms) and
RotorPy's RK45 at rtol = atol = 1e-10. Measured: 2.4e-8 m at most over
10 s (at 1 ms plant step, 3.9e-7 m: the 16-fold fall of RK4's error with
half the step, so the difference is quadsim's integration, not the
interface).
"""

from __future__ import annotations

import numpy as np
import pytest

import quadsim
import quadsim.rotorpy as qr

rotorpy = pytest.importorskip("rotorpy")
from rotorpy.controllers.quadrotor_control import SE3Control  # noqa: E402
from rotorpy.environments import Environment  # noqa: E402
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402
from rotorpy.world import World  # noqa: E402

TARGET = [1.0, -0.5, 2.5]
YAW = 0.4


def scenario(duration: float, plant_dt: float) -> str:
    return f"""
name = "rotorpy-parity"
[sim]
duration = {duration}
plant_dt = {plant_dt}
inner_rate = 100.0
outer_rate = 100.0
[vehicle]
preset = "paper"
gravity = 9.81
rotor_inertia = 0.0
drag_coefficient = [0.0, 0.0, 0.0]
ground_effect = false
motor_time_constant = 0.02
rotor_speed_max = 1000.0
[initial]
position = [0.0, 0.0, 2.0]
rotors = "hover"
[[mission]]
type = "position_step"
position = {TARGET}
yaw = {YAW}
duration = {duration}
"""


class Step:
    """RotorPy's trajectory interface: the position step quadsim's guidance flies."""

    def update(self, t: float) -> dict:
        z = np.zeros(3)
        return {"x": np.array(TARGET), "x_dot": z, "x_ddot": z, "x_dddot": z, "x_ddddot": z,
                "yaw": YAW, "yaw_dot": 0.0, "yaw_ddot": 0.0}


def rotorpy_positions(params: dict, duration: float, abstraction: str, tol: float):
    hover = np.sqrt(params["mass"] * 9.81 / (4 * params["k_eta"]))
    initial = {"x": np.array([0.0, 0.0, 2.0]), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
               "w": np.zeros(3), "wind": np.zeros(3), "rotor_speeds": np.full(4, hover)}
    vehicle = Multirotor(params, initial_state=initial, control_abstraction=abstraction, aero=False,
                         integrator_kwargs={"method": "RK45", "rtol": tol, "atol": tol})
    env = Environment(vehicle=vehicle, controller=SE3Control(params), trajectory=Step(), sim_rate=100,
                      world=World.empty((-10, 10, -10, 10, -10, 10)))
    result = env.run(t_final=duration, terminate=False)
    return result["time"], result["state"]["x"]


def largest_difference(run: quadsim.Result, times: np.ndarray, x: np.ndarray) -> float:
    # RotorPy's clock adds 0.01 s a step and overshoots the end by one; a
    # run that diverged is compared up to its end.
    keep = times <= run.t[-1] + 1e-9
    times, x = times[keep], x[keep]
    assert len(times) >= 50
    idx = np.minimum(np.searchsorted(run.t, times - 1e-9), len(run.t) - 1)
    assert np.allclose(run.t[idx], times, atol=1e-9, rtol=0.0)
    return float(np.max(np.linalg.norm(run.state[idx, :3] - x, axis=1)))


def test_se3control_flies_rotorpy_s_trajectory_to_a_micrometre_over_10_s():
    text = scenario(10.0, 0.0005)
    params = qr.quad_params(text)
    run = quadsim.run(text, controller=SE3Control(params))
    assert run.termination == "completed" and run.controller.startswith("rotorpy.")
    times, x = rotorpy_positions(params, 10.0, "cmd_motor_speeds", 1e-10)
    worst = largest_difference(run, times, x)
    assert worst < 1e-6, worst
    assert np.allclose(run.state[-1, :3], TARGET, atol=1e-5)


@pytest.mark.parametrize(
    "abstraction", ["cmd_motor_thrusts", "cmd_ctbm", "cmd_ctbr", "cmd_ctatt", "cmd_vel", "cmd_acc"]
)
def test_every_control_abstraction_is_rotorpy_s_multirotor_s(abstraction):
    """Each abstraction's low-level loops as RotorPy's Multirotor runs them
    (2 s, RK45 at 1e-9: within 1e-5 m)."""
    text = scenario(2.0, 0.0005)
    params = qr.quad_params(text)
    run = quadsim.run(text, controller=SE3Control(params), abstraction=abstraction)
    times, x = rotorpy_positions(params, 2.0, abstraction, 1e-9)
    assert largest_difference(run, times, x) < 1e-5
    assert run.termination == "completed"


def test_quad_params_is_rotorpy_s_dict_for_the_scenario_s_vehicle():
    p = qr.quad_params(scenario(1.0, 0.001))
    assert p["mass"] == 0.65 and p["Ixx"] == 0.0075 and p["k_eta"] == 3.13e-5 and p["tau_m"] == 0.02
    assert np.array_equal(p["rotor_pos"]["r3"], [0.23, 0.0, 0.0])
    assert list(p["rotor_directions"]) == [-1, 1, -1, 1]
    # RotorPy's own classes take it.
    Multirotor(p)
    SE3Control(p)


def test_an_attitude_set_point_and_an_unknown_abstraction_are_refused():
    params = qr.quad_params("scenarios/fig3-inner-loop.toml")
    with pytest.raises(quadsim.ControllerError, match="attitude set-point") as e:
        quadsim.run("scenarios/fig3-inner-loop.toml", controller=SE3Control(params), sim__duration=1.0)
    assert "rotorpy.controllers.quadrotor_control:SE3Control" in str(e.value)
    with pytest.raises(quadsim.ArgumentError, match="cmd_motor_speeds, cmd_motor_thrusts"):
        quadsim.run(scenario(1.0, 0.001), controller=SE3Control(params), abstraction="cmd_thrust_vector")


def test_a_control_dict_without_the_abstraction_s_keys_is_refused():
    class OnlySpeeds:
        def update(self, t, state, flat_output):
            return {"cmd_motor_speeds": np.full(4, 225.0)}

    with pytest.raises(quadsim.ControllerError, match="cmd_thrust, cmd_moment") as e:
        quadsim.run(scenario(1.0, 0.001), controller=OnlySpeeds(), interface="rotorpy", abstraction="cmd_ctbm")
    assert "t = 0.000 s" in str(e.value)
    assert isinstance(e.value.__cause__, KeyError)
