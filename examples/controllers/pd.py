"""A cascaded PD controller in quadsim's interface (docs/your-controller.md).

``update(t, measurement, setpoint)`` is called at the inner rate with the
measurement (x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r; world frame
z up, Z-Y-X Euler angles, body rates) and guidance's set-point; it returns
the collective thrust (N) and the body moments (N·m), which quadsim's
allocation turns into rotor speeds, the attitude it steers to (logged as
``roll_ref``, ``pitch_ref``, ``yaw_ref``) and three signals of its own,
logged after ``wind_z``.

The defaults are the paper's vehicle (Table 1: 0.65 kg, inertia 0.0075,
0.007, 0.013 kg·m²); ``python -m quadsim run scenarios/full-mission.toml
--controller pd:PD`` flies the full mission with them.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class PD:
    """Position PD → tilt and thrust; attitude PD → moments."""

    channels = (("pd_e_x", "m", "position error x"), ("pd_e_y", "m", "position error y"), ("pd_e_z", "m", "position error z"))

    def __init__(
        self,
        mass: float = 0.65,
        gravity: float = 9.8,
        inertia: Sequence[float] = (0.0075, 0.007, 0.013),
        kp: Sequence[float] = (3.0, 3.0, 12.0),
        kd: Sequence[float] = (3.0, 3.0, 6.0),
        kr: Sequence[float] = (90.0, 90.0, 25.0),
        kw: Sequence[float] = (16.0, 16.0, 8.0),
        tilt_max: float = 0.6,
    ) -> None:
        self.mass = float(mass)
        self.g = float(gravity)
        self.inertia = np.asarray(inertia, dtype=float)
        self.kp = np.asarray(kp, dtype=float)
        self.kd = np.asarray(kd, dtype=float)
        self.kr = np.asarray(kr, dtype=float)
        self.kw = np.asarray(kw, dtype=float)
        self.tilt_max = float(tilt_max)

    def update(self, t: float, m: np.ndarray, sp: Any) -> dict:
        roll, pitch, yaw = m[6], m[7], m[8]
        if sp.mode == "position":
            e = sp.position - m[0:3]
            a = self.kp * e + self.kd * (sp.velocity - m[3:6]) + sp.acceleration
            az = max(self.g + a[2], 0.2 * self.g)
            psi = sp.yaw
            c, s = math.cos(psi), math.sin(psi)
            # ẍ ∝ +sin θ, ÿ ∝ −sin φ at zero yaw (ARCHITECTURE.md).
            pitch_d = math.atan2(a[0] * c + a[1] * s, az)
            roll_d = math.atan2((a[0] * s - a[1] * c) * math.cos(pitch_d), az)
            pitch_d = max(-self.tilt_max, min(self.tilt_max, pitch_d))
            roll_d = max(-self.tilt_max, min(self.tilt_max, roll_d))
            yaw_rate = sp.yaw_rate
        else:  # an attitude set-point: the inner loops alone
            e = np.array([0.0, 0.0, sp.z - m[2]])
            az = max(self.g + self.kp[2] * e[2] + self.kd[2] * (sp.z_rate - m[5]) + sp.z_acceleration, 0.2 * self.g)
            roll_d, pitch_d, psi = sp.attitude
            yaw_rate = sp.attitude_rate[2]
        thrust = self.mass * az / max(math.cos(roll) * math.cos(pitch), 0.3)
        err = np.array([roll_d - roll, pitch_d - pitch, _wrap(psi - yaw)])
        rate_err = np.array([0.0, 0.0, yaw_rate]) - m[9:12]
        moments = self.inertia * (self.kr * err + self.kw * rate_err)
        return {
            "thrust": thrust,
            "moments": moments,
            "attitude_reference": (roll_d, pitch_d, psi),
            "signals": {"pd_e_x": float(e[0]), "pd_e_y": float(e[1]), "pd_e_z": float(e[2])},
        }
