"""RotorPy's controller interface in quadsim's loop (docs/your-controller.md).

A RotorPy controller is an object with ``update(t, state, flat_output)``
returning a control dict (rotorpy/controllers/quadrotor_control.py).
``quadsim.run(scenario, controller=obj)`` flies one unchanged (automatically
for a class of a ``rotorpy`` module, else with ``interface="rotorpy"``),
through :func:`adapt`, and ``quad_params(scenario)`` is RotorPy's vehicle
dict for the scenario's vehicle, so that::

    from rotorpy.controllers.quadrotor_control import SE3Control
    quadsim.run(scenario, controller=SE3Control(quadsim.rotorpy.quad_params(scenario)))

``state`` and ``flat_output`` are built as RotorPy's ``simulate`` builds
them (rotorpy/simulate.py, rotorpy/vehicles/multirotor.py):

- ``state["x"]``, ``["v"]``: position and velocity, world frame (z up, as
  quadsim's), m and m/s; ``["q"]`` the attitude, body to world, as a unit
  quaternion in RotorPy's (scipy's) scalar-last order ``[x, y, z, w]``;
  ``["w"]`` the body rates ``(p, q, r)``, rad/s (both body frames are
  x forward, y left, z up). These are what quadsim's controllers measure
  (the sensors of the scenario; the true state without noise).
- ``state["wind"]`` is zero and ``state["rotor_speeds"]`` the last rotor
  speed command (rad/s, quadsim's rotor order): a quadsim controller
  measures neither the wind nor its rotors (RotorPy hands its controllers
  the simulator's own, which RotorPy's controllers do not read).
- ``flat_output``: ``x``, ``x_dot``, ``x_ddot`` (guidance's position,
  velocity and acceleration set-point), ``x_dddot``, ``x_ddddot`` (zero:
  quadsim's guidance gives no jerk or snap), ``yaw``, ``yaw_dot``,
  ``yaw_ddot``.

The control ``abstraction`` is one of RotorPy's ``Multirotor``'s
(``cmd_motor_speeds``, the default, ``cmd_motor_thrusts``, ``cmd_ctbm``,
``cmd_ctbr``, ``cmd_ctatt``, ``cmd_vel``, ``cmd_acc``), turned into rotor
speed commands exactly as ``Multirotor.get_cmd_motor_speeds`` does (its
low-level body-rate, attitude and velocity loops with the gains ``k_w``,
``k_v``, ``kp_att``, ``kd_att`` of ``quad_params``, RotorPy's defaults when
absent), then limited by quadsim's plant. A mission with an attitude
set-point (the paper's inner-loop experiments) has no flat outputs: it is
refused, as is an abstraction not in this list.

Rotors: ``quad_params`` places rotor ``i`` of RotorPy's dict (``r1`` ..
``r4``) where quadsim's rotor ``i`` is (ARCHITECTURE.md: ``-l x_b``, ``-l
y_b``, ``+l x_b``, ``+l y_b``, the "+" layout), with
``rotor_directions = [-1, 1, -1, 1]``, so RotorPy's rotor speeds are
quadsim's one to one (RotorPy's own vehicles are "x" layouts).
"""

from __future__ import annotations

import math
from typing import Any, Dict

import numpy as np

from . import _quadsim

ABSTRACTIONS = (
    "cmd_motor_speeds",
    "cmd_motor_thrusts",
    "cmd_ctbm",
    "cmd_ctbr",
    "cmd_ctatt",
    "cmd_vel",
    "cmd_acc",
)

# The control dict's keys each abstraction reads (Multirotor.get_cmd_motor_speeds).
_KEYS = {
    "cmd_motor_speeds": ("cmd_motor_speeds",),
    "cmd_motor_thrusts": ("cmd_motor_thrusts",),
    "cmd_ctbm": ("cmd_thrust", "cmd_moment"),
    "cmd_ctbr": ("cmd_thrust", "cmd_w"),
    "cmd_ctatt": ("cmd_thrust", "cmd_q"),
    "cmd_vel": ("cmd_v",),
    "cmd_acc": ("cmd_acc",),
}

# RotorPy's gravity (hard-coded in Multirotor and SE3Control).
G = 9.81


def quad_params(scenario: Any) -> Dict[str, Any]:
    """RotorPy's ``quad_params`` dict (the format of
    rotorpy/vehicles/*_params.py) for the vehicle of ``scenario`` (a path,
    TOML text, a dict or a ``quadsim.Scenario``): mass, inertia, rotor
    placement ("+", ARCHITECTURE.md's), thrust and torque coefficients,
    rotor limits, ``tau_m`` = ``motor_time_constant`` (RotorPy needs one
    above zero), parasitic drag ``c_D = ½ c A ρ`` per axis of quadsim's
    drag, no rotor aerodynamics (``k_d = k_z = k_h = k_flap = 0``; quadsim
    has none), no motor noise, and RotorPy's low-level gains ``k_w = 1``,
    ``k_v = 10``, ``kp_att = 310``, ``kd_att = 57`` (SE3Control's defaults,
    which its attitude law and Multirotor's low-level loops both read).

    RotorPy's gravity is 9.81 m/s², fixed: a scenario flown for a
    comparison with RotorPy sets ``vehicle.gravity = 9.81``."""
    v = _quadsim._run_info(scenario)["vehicle"]
    l = v["arm_length"]
    ixx, iyy, izz = v["inertia"]
    half = 0.5 * v["drag_area"] * v["air_density"]
    cx, cy, cz = v["drag_coefficient"]
    return {
        "mass": v["mass"],
        "Ixx": ixx,
        "Iyy": iyy,
        "Izz": izz,
        "Ixy": 0.0,
        "Ixz": 0.0,
        "Iyz": 0.0,
        "num_rotors": 4,
        "rotor_radius": v["rotor_radius"],
        "rotor_pos": {
            "r1": np.array([-l, 0.0, 0.0]),
            "r2": np.array([0.0, -l, 0.0]),
            "r3": np.array([l, 0.0, 0.0]),
            "r4": np.array([0.0, l, 0.0]),
        },
        "rotor_directions": np.array([-1, 1, -1, 1]),
        "rI": np.array([0.0, 0.0, 0.0]),
        "c_Dx": half * cx,
        "c_Dy": half * cy,
        "c_Dz": half * cz,
        "k_eta": v["thrust_coefficient"],
        "k_m": v["torque_coefficient"],
        "k_d": 0.0,
        "k_z": 0.0,
        "k_h": 0.0,
        "k_flap": 0.0,
        "tau_m": v["motor_time_constant"],
        "rotor_speed_min": v["rotor_speed_min"],
        "rotor_speed_max": v["rotor_speed_max"],
        "motor_noise_std": 0.0,
        "k_w": 1,
        "k_v": 10,
        # NOTE: SE3Control's own defaults; Multirotor's (3000, 360), meant
        # for its fast simulation rates, lose the vehicle at 100 Hz.
        "kp_att": 310.0,
        "kd_att": 57.0,
    }


def quaternion(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """The unit quaternion ``[x, y, z, w]`` (RotorPy's, scipy's order) of
    Z-Y-X Euler angles, ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (ARCHITECTURE.md):
    scipy's ``Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_quat()``."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    q = np.array(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ]
    )
    return q if q[3] >= 0.0 else -q


def _rotation(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


class RotorPyController:
    """A RotorPy controller in quadsim's interface: ``update(t,
    measurement, setpoint)`` builds RotorPy's ``state`` and ``flat_output``,
    calls the controller's ``update(t, state, flat_output)`` and turns its
    control dict into rotor speeds by ``abstraction`` (module doc)."""

    def __init__(self, controller: Any, params: Dict[str, Any], abstraction: str = "cmd_motor_speeds") -> None:
        if abstraction not in ABSTRACTIONS:
            raise _quadsim.ArgumentError(
                f"abstraction = {abstraction!r}: RotorPy's Multirotor accepts {', '.join(ABSTRACTIONS)}"
            )
        if not callable(getattr(controller, "update", None)):
            raise _quadsim.ArgumentError(
                f"controller {type(controller).__qualname__}: RotorPy's interface needs update(t, state, flat_output)"
            )
        self.controller = controller
        self.abstraction = abstraction
        self.keys = _KEYS[abstraction]
        self.mass = params["mass"]
        self.k_eta = params["k_eta"]
        self.inertia = np.array(
            [
                [params["Ixx"], params["Ixy"], params["Ixz"]],
                [params["Ixy"], params["Iyy"], params["Iyz"]],
                [params["Ixz"], params["Iyz"], params["Izz"]],
            ]
        )
        # Multirotor's defaults where the dict is silent.
        self.k_w = params.get("k_w", 1)
        self.k_v = params.get("k_v", 10)
        self.kp_att = params.get("kp_att", 3000.0)
        self.kd_att = params.get("kd_att", 360.0)
        k = params["k_m"] / params["k_eta"]
        rotor_dir = params["rotor_directions"]
        f_to_tm = np.vstack(
            (
                np.ones((1, 4)),
                np.hstack(
                    [
                        np.cross(params["rotor_pos"][key], np.array([0, 0, 1])).reshape(-1, 1)[0:2]
                        for key in params["rotor_pos"]
                    ]
                ),
                (k * rotor_dir).reshape(1, -1),
            )
        )
        self.tm_to_f = np.linalg.inv(f_to_tm)
        self.rotor_speeds = np.zeros(4)
        self.zeros = np.zeros(3)

    def update(self, t: float, measurement: np.ndarray, setpoint: Any) -> np.ndarray:
        if setpoint.mode != "position":
            raise _quadsim.ArgumentError(
                f"RotorPy's interface takes flat outputs (a position set-point); the scenario's mission "
                f"gives an attitude set-point here: fly it with quadsim's interface"
            )
        q = quaternion(measurement[6], measurement[7], measurement[8])
        state = {
            "x": measurement[0:3].copy(),
            "v": measurement[3:6].copy(),
            "q": q,
            "w": measurement[9:12].copy(),
            "wind": np.zeros(3),
            "rotor_speeds": self.rotor_speeds.copy(),
        }
        flat = {
            "x": setpoint.position,
            "x_dot": setpoint.velocity,
            "x_ddot": setpoint.acceleration,
            "x_dddot": np.zeros(3),
            "x_ddddot": np.zeros(3),
            "yaw": setpoint.yaw,
            "yaw_dot": setpoint.yaw_rate,
            "yaw_ddot": setpoint.yaw_acceleration,
        }
        control = self.controller.update(t, state, flat)
        speeds = self.motor_speeds(state, control)
        self.rotor_speeds = speeds
        return speeds

    def motor_speeds(self, state: Dict[str, np.ndarray], control: Any) -> np.ndarray:
        """Multirotor.get_cmd_motor_speeds, for ``self.abstraction``."""
        if not isinstance(control, dict):
            raise TypeError(f"returned {type(control).__name__}, not RotorPy's control dict")
        missing = [k for k in self.keys if k not in control]
        if missing:
            raise KeyError(
                f"returned a control dict without {', '.join(missing)}, which the abstraction "
                f"{self.abstraction!r} reads (its keys: {sorted(control)}); choose the abstraction "
                f"the controller gives with abstraction="
            )
        a = self.abstraction
        if a == "cmd_motor_speeds":
            return np.asarray(control["cmd_motor_speeds"], dtype=float)
        if a == "cmd_motor_thrusts":
            s = np.asarray(control["cmd_motor_thrusts"], dtype=float) / self.k_eta
            return np.sign(s) * np.sqrt(np.abs(s))
        w = state["w"]
        if a == "cmd_ctbm":
            thrust = control["cmd_thrust"]
            moment = control["cmd_moment"]
        elif a == "cmd_ctbr":
            thrust = control["cmd_thrust"]
            moment = self.inertia @ (-self.k_w * (w - control["cmd_w"]))
        elif a == "cmd_ctatt":
            thrust = control["cmd_thrust"]
            r = _rotation(state["q"])
            r_des = _rotation(np.asarray(control["cmd_q"], dtype=float) / np.linalg.norm(control["cmd_q"]))
            moment = self._attitude_moment(r, r_des, w)
        else:
            if a == "cmd_vel":
                f_des = self.mass * (-self.k_v * (state["v"] - control["cmd_v"]) + np.array([0, 0, G]))
            else:
                f_des = np.asarray(control["cmd_acc"], dtype=float) * self.mass
            r = _rotation(state["q"])
            thrust = np.dot(f_des, r @ np.array([0, 0, 1]))
            b3_des = f_des / np.linalg.norm(f_des)
            c1_des = np.array([1, 0, 0])
            b2_des = np.cross(b3_des, c1_des) / np.linalg.norm(np.cross(b3_des, c1_des))
            b1_des = np.cross(b2_des, b3_des)
            r_des = np.stack([b1_des, b2_des, b3_des]).T
            moment = self._attitude_moment(r, r_des, w)
        tm = np.concatenate(([thrust], moment))
        s = (self.tm_to_f @ tm) / self.k_eta
        return np.sign(s) * np.sqrt(np.abs(s))

    def _attitude_moment(self, r: np.ndarray, r_des: np.ndarray, w: np.ndarray) -> np.ndarray:
        s_err = 0.5 * (r_des.T @ r - r.T @ r_des)
        att_err = np.array([-s_err[1, 2], s_err[0, 2], -s_err[0, 1]])
        return self.inertia @ (-self.kp_att * att_err - self.kd_att * w) + np.cross(w, self.inertia @ w)


def adapt(controller: Any, scenario: Any, abstraction: str = "cmd_motor_speeds") -> RotorPyController:
    """``controller`` (RotorPy's interface) in quadsim's, for a run of
    ``scenario``: what ``quadsim.run(..., interface="rotorpy")`` flies."""
    return RotorPyController(controller, quad_params(scenario), abstraction)
