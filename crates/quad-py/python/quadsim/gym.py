"""A Gymnasium-style hover task on quadsim's plant (no gymnasium needed).

``HoverEnv`` has the Gymnasium interface (``reset(seed=None) -> (obs, info)``,
``step(action) -> (obs, reward, terminated, truncated, info)``): the action is
the four rotor speed commands (rad/s), held for ``dt``; the observation is the
measured state ``x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r``. The reward
is minus the distance to the target (m) minus a small tilt penalty.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from ._quadsim import Plant


class HoverEnv:
    """Hold the vehicle at ``target`` from a hover start at ``start``."""

    def __init__(
        self,
        target: Sequence[float] = (0.0, 0.0, 2.0),
        start: Sequence[float] = (0.0, 0.0, 2.0),
        dt: float = 0.005,
        max_steps: int = 2000,
        vehicle: Optional[Dict[str, Any]] = None,
        noise: Optional[Dict[str, Any]] = None,
    ) -> None:
        self.target = np.asarray(target, dtype=float)
        self.start = [float(v) for v in start]
        self.dt = dt
        self.max_steps = max_steps
        self.vehicle = vehicle
        self.noise = noise
        self._plant = self._make(0)
        self._steps = 0
        p = self._plant.params
        self.action_low = np.full(4, p["rotor_speed_min"])
        self.action_high = np.full(4, p["rotor_speed_max"])
        self.hover_action = np.full(4, np.sqrt(p["mass"] * p["gravity"] / (4 * p["thrust_coefficient"])))

    def _make(self, seed: int) -> Plant:
        state = {"position": self.start, "rotors": "hover"}
        return Plant(params=self.vehicle, state=state, noise=self.noise, seed=seed)

    def reset(self, seed: Optional[int] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Back to the start; a ``seed`` reseeds the sensor noise."""
        if seed is not None:
            self._plant = self._make(seed)
        else:
            self._plant.reset()
        self._steps = 0
        return self._plant.measure(), {"state": self._plant.state}

    def step(self, action: Sequence[float]) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Applies the rotor speed commands ``action`` (rad/s) for ``dt``."""
        command = np.clip(np.asarray(action, dtype=float), self.action_low, self.action_high)
        self._plant.step(command, self.dt)
        self._steps += 1
        state = self._plant.state
        distance = float(np.linalg.norm(state[:3] - self.target))
        tilt = float(np.arccos(np.clip(np.cos(state[6]) * np.cos(state[7]), -1.0, 1.0)))
        reward = -distance - 0.1 * tilt
        terminated = bool(distance > 10.0 or tilt > np.radians(80) or self._plant.on_ground)
        truncated = self._steps >= self.max_steps
        return self._plant.measure(), reward, terminated, truncated, {"state": state, "distance": distance}
