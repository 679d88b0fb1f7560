"""quad-se3 against an independent implementation of Lee et al. 2010:
RotorPy's ``SE3Control`` (rotorpy/controllers/quadrotor_control.py).

With ``angular_feedforward = False`` quad-se3's law reduces to RotorPy's:
``F_des = m (−k_x e_x − k_v e_v + ẍ_d + g e3)``, ``f = F_des · R e3``,
``R_d = [b2_d × b3_d, b2_d, b3_d]`` from ``b3_d = F_des / |F_des|`` and the
heading ``[cos ψ_d, sin ψ_d, 0]``, ``e_R = ½ (R_dᵀR − RᵀR_d)^∨``,
``e_Ω = Ω − [0, 0, ψ̇_d]`` and ``M = J (−k_R e_R − k_Ω e_Ω) + Ω × JΩ``.
Both are built for the same vehicle and gains, fed the same random states
and flat outputs (chosen so that no rotor saturates, the desired thrust is
tilted less than ``tilt_max`` and above quad-se3's thrust floor, where
quad-se3's limits do not act), and must agree on the thrust, the moments,
the rotor speeds and the desired attitude.

Convention mapping (ARCHITECTURE.md against RotorPy):

- Frames: both world z up, body x forward, y left, z up (RotorPy's FLU).
  RotorPy's ``state["w"]`` is the body rate ``(p, q, r)``, as quad-se3's.
- Attitude: quad-se3 takes Z-Y-X Euler angles ``(roll, pitch, yaw)``,
  ``R = Rz(ψ) Ry(θ) Rx(φ)``; RotorPy a unit quaternion in scipy's scalar-last
  order ``[x, y, z, w]``: ``Rotation.from_euler("ZYX", [yaw, pitch, roll])``
  (upper case: intrinsic) is the same rotation.
- Vehicle: ``k_eta`` = ``thrust_coefficient`` b, ``k_m`` =
  ``torque_coefficient`` d. Rotor ``i`` of ARCHITECTURE.md sits at
  ``−l x_b, −l y_b, +l x_b, +l y_b`` for ``i = 1..4``; rotors 1 and 3 spin
  counter-clockwise, so their drag torque on the body is ``−d ω²`` about
  ``z_b``: RotorPy's ``rotor_directions = [−1, 1, −1, 1]``. RotorPy's
  allocation then is quadsim's eq. (8), and the rotor speeds compare one to
  one.
- Gravity: RotorPy's controller hard-codes ``g = 9.81``; the vehicle here has
  ``gravity = 9.81``.
- Gains: RotorPy's ``kp_pos``, ``kd_pos`` (per axis, acceleration-scaled:
  ``F_des = m (...)``) are quad-se3's ``position_xy, position_xy,
  position_z`` and ``velocity_*``; ``kp_att``, ``kd_att`` (multiplied by the
  inertia matrix) are ``attitude_roll_pitch, attitude_roll_pitch,
  attitude_yaw`` and ``rate_*``. RotorPy reads scalars from the vehicle dict;
  arrays work the same (its products are element-wise), so yaw gets its own.

Tolerance: both sides evaluate the same few dozen double-precision
operations, each rounded to half an ulp, so the results agree to about
1e-14 relative; the Euler-angle (quad-se3) and quaternion (RotorPy, scipy)
routes to R differ by a few ulps of its entries, and quad-se3's reported
``u`` is recomputed from its rotor speeds (``ω = √F``, ``u = b ω²``), which
adds absolute errors of order ``b · ulp(ω²) ≈ 1e-16`` N. Measured: at
most 1.3e-12 relative (on the smallest moments) and 7e-15 absolute over the
1187 comparable cases of the seed below. Relative 1e-9 (with 1e-12 absolute
for values near zero) leaves three orders of magnitude for these and fails
for any real difference of the law (a sign, a missing term, a gain on the
wrong axis: Lee's transport term alone, which the RotorPy mode omits,
changes the moments of the first comparable case by 0.5 % to 30 %).
"""

from __future__ import annotations


import numpy as np

import quadsim
import rotorpy  # noqa: F401  (required: the reference implementation)
from rotorpy.controllers.quadrotor_control import SE3Control
from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie_params
from scipy.spatial.transform import Rotation

from conftest import rotorpy_vehicle

RTOL = 1e-9
ATOL = 1e-12

# The paper's vehicle (quad-model's `paper` preset) with RotorPy's gravity
# and rotors fast enough for the random states below.
VEHICLE = {
    "mass": 0.65,
    "gravity": 9.81,
    "arm_length": 0.23,
    "inertia": [0.0075, 0.007, 0.013],
    "rotor_inertia": 6e-6,
    "thrust_coefficient": 3.13e-5,
    "torque_coefficient": 7.5e-7,
    "rotor_speed_min": 0.0,
    "rotor_speed_max": 1000.0,
}

# Not quad-se3's defaults, and a different yaw: a gain on the wrong axis
# shows.
GAINS = {
    "position_xy": 6.5,
    "position_z": 15.0,
    "velocity_xy": 4.0,
    "velocity_z": 9.0,
    "attitude_roll_pitch": 310.0,
    "attitude_yaw": 150.0,
    "rate_roll_pitch": 57.0,
    "rate_yaw": 25.0,
}

# RotorPy's SE3Control has no integral term: quad-se3's (Goodarzi, Lee and
# Leok 2013) is off, which leaves Lee et al. 2010's law.
LEE_GAINS = {**GAINS, "integral_xy": 0.0, "integral_z": 0.0}

TILT_MAX = 1.5  # rad
DT = 0.005  # s


def rotorpy_params(vehicle: dict, gains: dict) -> dict:
    """RotorPy's vehicle dict (the format of rotorpy/vehicles/*_params.py)
    for quadsim's `[vehicle]` keys, rotors placed as ARCHITECTURE.md's."""
    p = rotorpy_vehicle(crazyflie_params, vehicle)
    p.update(
        {
            "c_Dx": 0.0,
            "c_Dy": 0.0,
            "c_Dz": 0.0,
            "kp_att": np.array([gains["attitude_roll_pitch"]] * 2 + [gains["attitude_yaw"]]),
            "kd_att": np.array([gains["rate_roll_pitch"]] * 2 + [gains["rate_yaw"]]),
        }
    )
    return p


def rotorpy_controller(vehicle: dict, gains: dict) -> SE3Control:
    c = SE3Control(rotorpy_params(vehicle, gains))
    c.kp_pos = np.array([gains["position_xy"]] * 2 + [gains["position_z"]])
    c.kd_pos = np.array([gains["velocity_xy"]] * 2 + [gains["velocity_z"]])
    assert c.g == vehicle["gravity"], "RotorPy's g is hard-coded; match the vehicle's"
    return c


def random_case(rng: np.random.Generator):
    """A state (position, velocity, Euler angles, body rates) and flat
    outputs near it. The reference climbs (z̈_d of 3..12 m/s²), so that the
    collective thrust leaves the rotors room for the moments of these
    attitude errors (RotorPy's allocation has no limits to compare)."""
    x = rng.uniform(-2.0, 2.0, 3) + [0.0, 0.0, 3.0]
    v = rng.uniform(-1.0, 1.0, 3)
    euler = np.array([rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), rng.uniform(-np.pi, np.pi)])
    w = rng.uniform(-0.5, 0.5, 3)
    flat = {
        "x": x + rng.uniform(-0.2, 0.2, 3),
        "x_dot": v + rng.uniform(-0.3, 0.3, 3),
        "x_ddot": np.array([rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(3.0, 12.0)]),
        "x_dddot": np.zeros(3),
        "x_ddddot": np.zeros(3),
        "yaw": euler[2] + rng.uniform(-0.1, 0.1),
        "yaw_dot": rng.uniform(-1.0, 1.0),
    }
    return x, v, euler, w, flat


def feasible(vehicle: dict, rp: dict, our: dict) -> bool:
    """RotorPy's rotor thrusts within the rotor limits and quad-se3 nominal
    (no limit acted): the two laws are then comparable."""
    b = vehicle["thrust_coefficient"]
    lo = b * vehicle["rotor_speed_min"] ** 2
    hi = b * vehicle["rotor_speed_max"] ** 2
    f = rp["cmd_motor_thrusts"]
    return bool(np.all(f > lo) and np.all(f < hi)) and not any(our["status"].values())


def close(a, b) -> bool:
    return bool(np.allclose(a, b, rtol=RTOL, atol=ATOL))


def test_se3_without_angular_feedforward_is_rotorpy_s_se3control():
    rng = np.random.default_rng(20100)
    ours = quadsim.Se3(
        config={"gains": LEE_GAINS, "angular_feedforward": False, "tilt_max": TILT_MAX},
        vehicle=VEHICLE,
    )
    theirs = rotorpy_controller(VEHICLE, GAINS)
    n, compared = 2000, 0
    worst = 0.0
    for _ in range(n):
        x, v, euler, w, flat = random_case(rng)
        roll, pitch, yaw = euler
        q = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_quat()  # [x, y, z, w]
        rp = theirs.update(0.0, {"x": x, "v": v, "q": q, "w": w}, flat)
        measurement = [*x, *v, roll, pitch, yaw, *w]
        reference = {
            "position": list(flat["x"]),
            "velocity": list(flat["x_dot"]),
            "acceleration": list(flat["x_ddot"]),
            "yaw": float(flat["yaw"]),
            "yaw_rate": float(flat["yaw_dot"]),
        }
        out = ours.update(measurement, reference, DT)
        if not feasible(VEHICLE, rp, out):
            continue
        compared += 1
        expected = np.array([rp["cmd_thrust"], *rp["cmd_moment"]])
        u = np.asarray(out["u"])
        assert close(u, expected), f"u {u} vs RotorPy {expected} (state {measurement}, flat {reference})"
        assert close(out["rotor_speeds"], rp["cmd_motor_speeds"]), (
            f"rotor speeds {out['rotor_speeds']} vs RotorPy {rp['cmd_motor_speeds']}"
        )
        # The desired attitude: RotorPy's cmd_q against quad-se3's Euler
        # angles of R_d, compared as rotation matrices.
        r_theirs = Rotation.from_quat(rp["cmd_q"]).as_matrix()
        r_ours = Rotation.from_euler("ZYX", np.asarray(out["attitude_reference"])[::-1]).as_matrix()
        assert np.allclose(r_ours, r_theirs, rtol=0.0, atol=1e-12), f"R_d {r_ours} vs {r_theirs}"
        scale = np.maximum(np.abs(expected), ATOL / RTOL)
        worst = max(worst, float(np.max(np.abs(u - expected) / scale)))
    # Most random cases are comparable; every one of them agreed.
    assert compared >= n // 3, f"only {compared} of {n} cases without saturation"
    assert worst < RTOL


def test_se3_telemetry_is_rotorpy_s_attitude_and_rate_errors():
    """The `se3_e_r_*` telemetry is e_R = ½ (R_dᵀR − RᵀR_d)^∨, RotorPy's
    `att_err` (recomputed from its cmd_q with its `vee_map`), and
    `se3_e_omega_*` is RotorPy's `w_err` = Ω − [0, 0, ψ̇_d]; saturated or
    not (the errors come before the allocation)."""
    rng = np.random.default_rng(7)
    ours = quadsim.Se3(
        config={"gains": LEE_GAINS, "angular_feedforward": False, "tilt_max": TILT_MAX},
        vehicle=VEHICLE,
    )
    theirs = rotorpy_controller(VEHICLE, GAINS)
    compared = 0
    for _ in range(200):
        x, v, euler, w, flat = random_case(rng)
        roll, pitch, yaw = euler
        rot = Rotation.from_euler("ZYX", [yaw, pitch, roll])
        rp = theirs.update(0.0, {"x": x, "v": v, "q": rot.as_quat(), "w": w}, flat)
        reference = {
            "position": list(flat["x"]),
            "velocity": list(flat["x_dot"]),
            "acceleration": list(flat["x_ddot"]),
            "yaw": float(flat["yaw"]),
            "yaw_rate": float(flat["yaw_dot"]),
        }
        out = ours.update([*x, *v, roll, pitch, yaw, *w], reference, DT)
        if out["status"]["tilt_limited"] or out["status"]["thrust_saturated"]:
            continue  # quad-se3's limits changed F_des, hence R_d
        compared += 1
        r_d = Rotation.from_quat(rp["cmd_q"]).as_matrix()
        r = rot.as_matrix()
        s = 0.5 * (r_d.T @ r - r.T @ r_d)
        att_err = np.array([-s[1, 2], s[0, 2], -s[0, 1]])  # RotorPy's vee_map
        t = out["telemetry"]
        e_r = np.array([t["se3_e_r_x"], t["se3_e_r_y"], t["se3_e_r_z"]])
        assert np.allclose(e_r, att_err, rtol=0.0, atol=1e-12), f"{e_r} vs {att_err}"
        e_w = np.array([t["se3_e_omega_x"], t["se3_e_omega_y"], t["se3_e_omega_z"]])
        assert np.allclose(e_w, w - [0.0, 0.0, flat["yaw_dot"]], rtol=0.0, atol=1e-12)
    assert compared >= 150, compared
