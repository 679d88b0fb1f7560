"""quad-model's rotor aerodynamics against RotorPy's: the plant with
``rotor_drag_coefficient``, ``rotor_inflow_coefficient``,
``translational_lift_coefficient``, ``flapping_coefficient`` and
``parasitic_drag`` set is RotorPy 3.0's ``Multirotor`` with ``aero=True``
and the same ``k_d``, ``k_z``, ``k_h``, ``k_flap`` and ``c_D*``
(rotorpy/vehicles/multirotor.py, ``Multirotor._s_dot_fn`` and
``compute_body_wrench``; docs/model.md, "Rotor aerodynamics").

The vehicle is RotorPy's Hummingbird (its ``hummingbird_params``: mass,
inertia, arm, ``k_eta``, ``k_m``, ``tau_m``, and all of its aerodynamic
coefficients), with a made-up ``k_flap`` (RotorPy's vehicles set 0, which
would leave the term untested). Convention mapping (as
test_se3_rotorpy.py documents it): both frames are FLU with z up, RotorPy's
quaternion is scalar-last ``[x, y, z, w]`` body → world, quadsim's ``[w, x,
y, z]``; RotorPy's rotors are placed at quadsim's "+" positions
``r1..r4 = −l x_b, −l y_b, +l x_b, +l y_b`` with ``rotor_directions = [−1,
1, −1, 1]`` (rotors 1 and 3 counter-clockwise); what RotorPy does not model
is off in quadsim: ``rotor_inertia = 0`` (no gyroscopic term),
``ground_effect = false``, the paper's world-axis drag ``drag_area = 0``;
RotorPy hard-codes ``g = 9.81``, the vehicle's gravity. Both motors are
RotorPy's symmetric first-order lag ``ω̇ = (ω_cmd − ω) / τ_m`` with the
same ``τ_m`` (quadsim's ``motor_time_constant``, no falling constant). The
wind is RotorPy's wind state (held, ``wind_dot = 0``), quadsim's held
``wind`` argument.

(a) State derivatives on 500 random states (airspeeds up to 12 m/s per axis, body
rates up to 4 rad/s per axis, random attitudes, rotor speeds and commands, random
wind): quadsim's ``Plant.derivative`` against ``_s_dot_fn``, each group
(velocity, quaternion, body rates, rotor rates) to 1e-9 of its largest
component. Measured: at most 6.1e-15 relative (body rates; velocity
1.3e-15, quaternion 4.3e-16, position and rotors exact): quadsim sums the
four rotors in closed form, RotorPy rotor by rotor. What each term contributes on these
states, as the largest change of v̇ or ω̇ when RotorPy's coefficient is
zeroed, relative to that group's largest component: ``k_d`` 0.68, ``k_z``
1.7, ``k_h`` 0.38, ``k_flap`` 0.036, ``c_D`` 0.43. The test recomputes
them and requires each above 1e-5, four orders of magnitude over the
tolerance: with any term dropped the comparison fails.

(b) 2 s of open-loop flight at quadsim's plant step (1 ms) on
piecewise-constant rotor commands within ±0.5 % of hover (a new one every
10 ms), in a constant (3, −2, 0.5) m/s wind: ``Plant.step`` against
RotorPy's ``_s_dot_fn`` integrated by the classical RK4 below at the same
step (the quaternion renormalised after each step, as both do), so that the
comparison is of the models, not of the integrators. Measured: at most
5.3e-15 m apart (tolerance 1e-6 m). The wind carries the vehicle 2.1 m
(it ends tilted 0.1 rad); leaving one term out of RotorPy's side moves the
end position by ``k_d`` 2.5 m, ``k_z`` 0.56 m, ``k_h`` 0.25 m, ``k_flap``
0.48 m, ``c_D`` 0.13 m (the test requires each above 1e-3 m). RotorPy's own
``Multirotor.step`` (scipy's ``solve_ivp``, RK45 at its default
tolerances, one call per 1 ms step) ends 3.9e-9 m from quadsim (the same
with rtol = atol = 1e-12: quadsim's RK4 truncation on the 5 ms motor lag);
the test holds it to 1e-6 m too.
"""

from __future__ import annotations


import numpy as np
import pytest

import quadsim

pytest.importorskip("rotorpy")
from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird  # noqa: E402
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402

from conftest import rotorpy_vehicle  # noqa: E402

RTOL = 1e-9
DT = 1e-3  # s, quadsim's default plant step
K_FLAP = 1e-7  # N·s², made up: RotorPy's vehicles set 0

# The aerodynamic keys of quadsim's [vehicle] and RotorPy's names.
AERO = {
    "rotor_drag_coefficient": "k_d",
    "rotor_inflow_coefficient": "k_z",
    "translational_lift_coefficient": "k_h",
    "flapping_coefficient": "k_flap",
}


def vehicle() -> dict:
    """quadsim's [vehicle]: the hummingbird preset (RotorPy's values) with
    what RotorPy does not model switched off."""
    h = hummingbird
    return {
        "preset": "hummingbird",
        "mass": h["mass"],
        "gravity": 9.81,
        "arm_length": 0.17,
        "inertia": [h["Ixx"], h["Iyy"], h["Izz"]],
        "rotor_inertia": 0.0,
        "thrust_coefficient": h["k_eta"],
        "torque_coefficient": h["k_m"],
        "rotor_speed_min": 0.0,
        "rotor_speed_max": float(h["rotor_speed_max"]),
        "motor_time_constant": h["tau_m"],
        "ground_effect": False,
        "drag_area": 0.0,
        "rotor_drag_coefficient": h["k_d"],
        "rotor_inflow_coefficient": h["k_z"],
        "translational_lift_coefficient": h["k_h"],
        "flapping_coefficient": K_FLAP,
        "parasitic_drag": [h["c_Dx"], h["c_Dy"], h["c_Dz"]],
    }


def rotorpy_params(v: dict, drop: str = "") -> dict:
    """RotorPy's vehicle dict for quadsim's [vehicle] `v`, rotors at
    quadsim's "+" positions; `drop` zeroes one RotorPy coefficient
    (`k_d`, `k_z`, `k_h`, `k_flap` or `c_D`)."""
    p = rotorpy_vehicle(hummingbird, v)
    p.update(
        {
            "tau_m": v["motor_time_constant"],
            "motor_noise_std": 0.0,
            "c_Dx": v["parasitic_drag"][0],
            "c_Dy": v["parasitic_drag"][1],
            "c_Dz": v["parasitic_drag"][2],
        }
    )
    for ours, theirs in AERO.items():
        p[theirs] = v[ours]
    if drop == "c_D":
        p.update({"c_Dx": 0.0, "c_Dy": 0.0, "c_Dz": 0.0})
    elif drop:
        p[drop] = 0.0
    return p


def rotorpy(v: dict, drop: str = "") -> Multirotor:
    m = Multirotor(rotorpy_params(v, drop), aero=True, enable_ground=False)
    assert m.g == v["gravity"], "RotorPy's g is hard-coded; match the vehicle's"
    return m


def pack(x, vel, q_wxyz, w, wind, rotors) -> np.ndarray:
    """RotorPy's state vector: x, v, q [i, j, k, w], body rates, wind,
    rotor speeds."""
    q = np.asarray(q_wxyz)
    return np.concatenate([x, vel, [q[1], q[2], q[3], q[0]], w, wind, rotors])


def theirs_derivative(m: Multirotor, s: np.ndarray, cmd: np.ndarray) -> np.ndarray:
    """RotorPy's s_dot, reordered as quadsim's `Plant.derivative` (17,):
    position, velocity, quaternion [w, x, y, z], body rates, rotors."""
    d = m._s_dot_fn(0.0, s, cmd)
    return np.concatenate([d[0:3], d[3:6], [d[9], d[6], d[7], d[8]], d[10:13], d[16:20]])


GROUPS = {"position": slice(0, 3), "velocity": slice(3, 6), "quaternion": slice(6, 10), "body_rate": slice(10, 13), "rotors": slice(13, 17)}


def random_state(rng: np.random.Generator, v: dict):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return (
        np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(10, 100)]),
        rng.uniform(-7.0, 7.0, 3),  # velocity, m/s: airspeed up to 12 m/s with the wind
        q,  # [w, x, y, z]
        rng.uniform(-4.0, 4.0, 3),
        rng.uniform(0.2, 0.9, 4) * v["rotor_speed_max"],
        rng.uniform(0.1, 0.95, 4) * v["rotor_speed_max"],
        rng.uniform(-5.0, 5.0, 3),
    )


def test_state_derivatives_with_aerodynamics_are_rotorpy_s():
    v = vehicle()
    plant = quadsim.Plant(params=v, state={"position": [0.0, 0.0, 50.0], "rotors": "hover"})
    p = plant.params
    for ours, _ in AERO.items():
        assert p[ours] == v[ours], ours
    assert p["drag_area"] == 0.0 and p["rotor_inertia"] == 0.0 and p["ground_effect"] is False
    m = rotorpy(v)
    dropped = {d: rotorpy(v, d) for d in ["k_d", "k_z", "k_h", "k_flap", "c_D"]}
    rng = np.random.default_rng(27)
    worst = 0.0
    contribution = dict.fromkeys(dropped, 0.0)
    for _ in range(500):
        x, vel, q, w, rotors, cmd, wind = random_state(rng, v)
        plant.set_state(x, vel, q, w, rotors)
        ours = plant.derivative(cmd, wind=wind)
        s = pack(x, vel, q, w, wind, rotors)
        want = theirs_derivative(m, s, cmd)
        for name, g in GROUPS.items():
            scale = np.max(np.abs(want[g]))
            err = np.max(np.abs(ours[g] - want[g])) / scale
            assert err < RTOL, f"{name}: {ours[g]} vs RotorPy {want[g]} (relative {err:.2e})"
            worst = max(worst, err)
        for d, other in dropped.items():
            without = theirs_derivative(other, s, cmd)
            for g in (GROUPS["velocity"], GROUPS["body_rate"]):
                change = np.max(np.abs(without[g] - want[g])) / np.max(np.abs(want[g]))
                contribution[d] = max(contribution[d], change)
    assert worst < RTOL
    # Each term moves the derivative far beyond the tolerance: a dropped
    # term fails the comparison above.
    for d, c in contribution.items():
        assert c > 1e-5, f"{d} contributes only {c:.2e}"


def rk4(f, y: np.ndarray, h: float) -> np.ndarray:
    k1 = f(y)
    k2 = f(y + 0.5 * h * k1)
    k3 = f(y + 0.5 * h * k2)
    k4 = f(y + h * k3)
    return y + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)


def fly_rotorpy(m: Multirotor, s: np.ndarray, commands) -> np.ndarray:
    """RotorPy's model integrated by RK4 at DT, one command per step;
    positions (n + 1, 3)."""
    out = [s[0:3].copy()]
    for cmd in commands:
        s = rk4(lambda y: m._s_dot_fn(0.0, y, cmd), s, DT)
        s[6:10] /= np.linalg.norm(s[6:10])
        out.append(s[0:3].copy())
    return np.array(out)


def test_two_seconds_of_open_loop_flight_in_wind_are_rotorpy_s():
    v = vehicle()
    wind = np.array([3.0, -2.0, 0.5])
    start = [0.0, 0.0, 50.0]
    plant = quadsim.Plant(params=v, state={"position": start, "rotors": "hover"})
    hover = plant.rotor_speeds.copy()
    rng = np.random.default_rng(2)
    commands = []
    for _ in range(200):  # a new command every 10 ms
        commands += [hover * (1.0 + rng.uniform(-0.005, 0.005, 4))] * 10
    ours = [np.array(start)]
    for cmd in commands:
        plant.step(cmd, DT, wind=wind)
        ours.append(plant.state[0:3].copy())
    ours = np.array(ours)
    s0 = pack(start, np.zeros(3), [1.0, 0.0, 0.0, 0.0], np.zeros(3), wind, hover)
    theirs = fly_rotorpy(rotorpy(v), s0, commands)
    err = np.max(np.abs(ours - theirs))
    assert err < 1e-6, f"{err:.2e} m apart; end {ours[-1]} vs RotorPy {theirs[-1]}"
    # RotorPy's own step (solve_ivp, RK45) flies the same flight.
    m = rotorpy(v)
    st = {"x": np.array(start), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3),
          "wind": wind, "rotor_speeds": hover.copy()}
    for cmd in commands:
        st = m.step(st, {"cmd_motor_speeds": cmd}, DT)
    err = np.max(np.abs(st["x"] - ours[-1]))
    assert err < 1e-6, f"RotorPy's Multirotor.step ends {err:.2e} m away: {st['x']} vs {ours[-1]}"
    # The flight went somewhere, and each term moved it.
    assert np.linalg.norm(ours[-1] - ours[0]) > 0.5
    for d in ["k_d", "k_z", "k_h", "k_flap", "c_D"]:
        other = fly_rotorpy(rotorpy(v, d), s0, commands)
        moved = np.linalg.norm(other[-1] - theirs[-1])
        assert moved > 1e-3, f"{d} moves the end position by only {moved:.2e} m"


def test_aerodynamic_keys_out_of_range_are_refused_by_name():
    for key, bad in [
        ("rotor_drag_coefficient", -1e-4),
        ("rotor_inflow_coefficient", float("nan")),
        ("translational_lift_coefficient", float("inf")),
        ("flapping_coefficient", -1.0),
    ]:
        with pytest.raises(quadsim.ScenarioError, match=f"vehicle.{key}"):
            quadsim.Plant(params={"preset": "hummingbird", key: bad})
    with pytest.raises(quadsim.ScenarioError, match=r"vehicle.parasitic_drag\[2\]"):
        quadsim.Plant(params={"preset": "hummingbird", "parasitic_drag": [0.005, 0.005, -0.01]})
