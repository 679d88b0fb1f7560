"""quad-se3 (crates/quad-se3, docs/se3.md) re-implemented in Python, in
quadsim's interface at both rates: Lee et al.'s geometric controller with
quad-se3's thrust limits, in its Lee mode (``angular_feedforward = false``,
no integral: ``integral_xy = integral_z = 0``).

Every operation is quad-se3's, in its order (IEEE double either way, and
``math``'s sin, cos, atan2 and asin are the platform's, as quad-se3's are
in f64), so a run of this class and a run of the built-in with the same
configuration agree to rounding: tests/python/test_controller_parity.py.
The collective thrust and moments go through quadsim's allocation, the one
quad-se3 calls.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Sequence

ERROR_LIMIT = 1.0e6
REFERENCE_ACCELERATION_LIMIT = 1.0e6
RATE_LIMIT = 1.0e3
BODY_RATE_LIMIT = 1.0e3
COS_TILT_FLOOR = 0.1
DIRECTION_FLOOR = 1.0e-3
PARALLEL = 1.0e-6

Vec = List[float]
Mat = List[List[float]]


def clip(x: float, limit: float) -> float:
    return min(max(x, -limit), limit)


def dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Sequence[float], b: Sequence[float]) -> Vec:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalized(v: Vec, min_norm: float):
    n = math.sqrt(dot(v, v))
    if math.isfinite(n) and n > min_norm:
        return [v[0] / n, v[1] / n, v[2] / n]
    return None


def matrix_from_euler(e: Sequence[float]) -> Mat:
    sf, cf = math.sin(e[0]), math.cos(e[0])
    st, ct = math.sin(e[1]), math.cos(e[1])
    sp, cp = math.sin(e[2]), math.cos(e[2])
    return [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]


def euler_from_matrix(r: Mat) -> Vec:
    return [math.atan2(r[2][1], r[2][2]), math.asin(clip(-r[2][0], 1.0)), math.atan2(r[1][0], r[0][0])]


def from_columns(a: Vec, b: Vec, c: Vec) -> Mat:
    return [[a[0], b[0], c[0]], [a[1], b[1], c[1]], [a[2], b[2], c[2]]]


def mul(a: Mat, b: Mat) -> Mat:
    return [[a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] for j in range(3)] for i in range(3)]


def transpose(m: Mat) -> Mat:
    return [[m[j][i] for j in range(3)] for i in range(3)]


def vee_skew(m: Mat) -> Vec:
    return [0.5 * (m[2][1] - m[1][2]), 0.5 * (m[0][2] - m[2][0]), 0.5 * (m[1][0] - m[0][1])]


def desired_attitude(b3: Vec, yaw: float) -> Mat:
    s, c = math.sin(yaw), math.cos(yaw)
    b1c = [c, s, 0.0]
    b2 = normalized(cross(b3, b1c), PARALLEL)
    if b2 is not None:
        return from_columns(cross(b2, b3), b2, b3)
    b2c = [-s, c, 0.0]
    b1 = normalized(cross(b2c, b3), PARALLEL)
    if b1 is not None:
        return from_columns(b1, cross(b3, b1), b3)
    return matrix_from_euler([0.0, 0.0, yaw])


class Se3:
    """quad-se3's law; ``model`` the ``[controller.model]`` keys (mass,
    gravity, ixx, iyy, izz, thrust_coefficient, rotor_speed_min,
    rotor_speed_max), ``gains`` the ``[controller.gains]`` (quad-se3's tuned
    ones by default, integral off)."""

    channels = (
        ("se3_e_r_x", "1", "attitude error e_R, body x"),
        ("se3_e_r_y", "1", "attitude error e_R, body y"),
        ("se3_e_r_z", "1", "attitude error e_R, body z"),
        ("se3_e_omega_x", "rad/s", "angular velocity error e_Ω, body x"),
        ("se3_e_omega_y", "rad/s", "angular velocity error e_Ω, body y"),
        ("se3_e_omega_z", "rad/s", "angular velocity error e_Ω, body z"),
    )

    def __init__(self, model: Dict[str, float], gains: Dict[str, float] = {}, tilt_max: float = math.radians(30.0),
                 min_thrust_ratio: float = 0.2) -> None:
        g = {"position_xy": 7.0, "position_z": 24.0, "velocity_xy": 4.8, "velocity_z": 8.8,
             "attitude_roll_pitch": 400.0, "attitude_yaw": 100.0, "rate_roll_pitch": 36.0, "rate_yaw": 18.0}
        g.update(gains)
        self.g = g
        self.m = model
        m, grav = model["mass"], model["gravity"]
        b = model["thrust_coefficient"]
        self.a_max = 4.0 * b * model["rotor_speed_max"] * model["rotor_speed_max"] / m
        min_thrust = 4.0 * b * model["rotor_speed_min"] * model["rotor_speed_min"]
        self.a_floor = min(max(max(min_thrust_ratio * grav, min_thrust / m), DIRECTION_FLOOR * grav), self.a_max)
        self.tan_tilt = math.sin(tilt_max) / math.cos(tilt_max)
        self.thrust_floor = min_thrust_ratio * (m * grav)
        self.reset()

    def reset(self) -> None:
        self.force = None
        self.rd = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        self.rate = [0.0, 0.0, 0.0]
        self.attitude_reference = [0.0, 0.0, 0.0]
        self.flags: Dict[str, bool] = {}

    def _vertical(self, a_z: float):
        v = min(max(a_z, self.a_floor), self.a_max)
        return v, v != a_z

    def update_outer(self, t: float, meas: Any, sp: Any) -> None:
        g, grav = self.g, self.m["gravity"]
        if sp.mode != "position":
            raise ValueError("this re-implementation flies position set-points only")
        pos, vel, acc_ref = sp.position, sp.velocity, sp.acceleration
        a = [0.0, 0.0, 0.0]
        for i in range(3):
            kx, kv = (g["position_xy"], g["velocity_xy"]) if i < 2 else (g["position_z"], g["velocity_z"])
            e_x = clip(float(meas[i]) - float(pos[i]), ERROR_LIMIT)
            e_v = clip(float(meas[3 + i]) - float(vel[i]), ERROR_LIMIT)
            acc = clip(float(acc_ref[i]), REFERENCE_ACCELERATION_LIMIT)
            a[i] = -kx * e_x - kv * e_v - 0.0 + acc
        a[2] = a[2] + grav
        a_z, thrust_limited = self._vertical(a[2])
        tilt_room = a_z * self.tan_tilt
        magnitude_room = math.sqrt(max(self.a_max * self.a_max - a_z * a_z, 0.0))
        h = math.sqrt(a[0] * a[0] + a[1] * a[1])
        tilt_limited, k = False, 1.0
        if h > min(tilt_room, magnitude_room):
            if tilt_room <= magnitude_room:
                k, tilt_limited = tilt_room / h, True
            else:
                k, thrust_limited = magnitude_room / h, True
        acc = [a[0] * k, a[1] * k, a_z]
        b3 = normalized(acc, 0.0) or [0.0, 0.0, 1.0]
        self.rd = desired_attitude(b3, float(sp.yaw))
        self.rate = [0.0, 0.0, clip(float(sp.yaw_rate), RATE_LIMIT)]
        m = self.m["mass"]
        self.force = [m * acc[0], m * acc[1], m * acc[2]]
        self.attitude_reference = euler_from_matrix(self.rd)
        self.flags = {"tilt_limited": tilt_limited, "thrust_saturated": thrust_limited}

    def update_inner(self, t: float, meas: Any) -> dict:
        model, g = self.m, self.g
        omega = [clip(float(meas[9 + i]), BODY_RATE_LIMIT) for i in range(3)]
        r = matrix_from_euler([float(meas[6]), float(meas[7]), float(meas[8])])
        u1 = dot(self.force, [r[0][2], r[1][2], r[2][2]])
        flags = dict(self.flags)
        if u1 < self.thrust_floor:
            flags["thrust_saturated"] = True
        e_r = vee_skew(mul(transpose(self.rd), r))
        e_omega = [omega[i] - self.rate[i] for i in range(3)]
        k_r = [g["attitude_roll_pitch"], g["attitude_roll_pitch"], g["attitude_yaw"]]
        k_w = [g["rate_roll_pitch"], g["rate_roll_pitch"], g["rate_yaw"]]
        j = [model["ixx"], model["iyy"], model["izz"]]
        j_omega = [j[0] * omega[0], j[1] * omega[1], j[2] * omega[2]]
        gyro = cross(omega, j_omega)
        moment = [j[i] * (-k_r[i] * e_r[i] - k_w[i] * e_omega[i] + 0.0) + gyro[i] for i in range(3)]
        names = [c[0] for c in self.channels]
        return {
            "thrust": max(u1, self.thrust_floor),
            "moments": moment,
            "attitude_reference": self.attitude_reference,
            "status": flags,
            "signals": dict(zip(names, e_r + e_omega)),
        }
