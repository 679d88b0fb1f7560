"""Gymnasium environments on quadsim's Rust environments (``quad_env``).

``QuadEnv`` is a :class:`gymnasium.Env`, ``QuadVectorEnv`` a
:class:`gymnasium.vector.VectorEnv` that steps every sub-environment in one
call to Rust (the GIL released, on every core). ``quadsim/Hover-v0``,
``quadsim/Track-v0`` and ``quadsim/Recover-v0`` are registered as soon as
gymnasium is imported (the wheel's ``quadsim-gymnasium.pth`` hook; ``import
quadsim`` does it too), each with :func:`make_env` as entry point, this
module's vector env as ``vector_entry_point`` and ``max_episode_steps=500``::

    import gymnasium as gym
    env = gym.make("quadsim/Hover-v0", action_mode="attitude")
    envs = gym.make_vec("quadsim/Hover-v0", num_envs=4096)

Every keyword argument (action modes, observation layout, reward weights,
randomization laws) is documented in docs/rl.md. The dynamics, the low-level
loops, the reward, the termination and the autoreset are Rust's; this
module declares the spaces and draws frames.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ._quadsim import ArgumentError, NativeEnv, NativeVecEnv
from ._registry import ENV_IDS, MAX_EPISODE_STEPS, register

__all__ = [
    "ENV_IDS",
    "MAX_EPISODE_STEPS",
    "HoverEnv",
    "QuadEnv",
    "QuadVectorEnv",
    "RecoverEnv",
    "TrackEnv",
    "make_env",
    "make_vec",
    "register",
]

TASKS = ("hover", "track", "recover")
ACTION_MODES = ("rotor", "rates", "attitude")


_SEED_LIMIT = 2**63


def _spaces(native: Union[NativeEnv, NativeVecEnv]) -> Tuple[spaces.Box, spaces.Box]:
    low, high = native.observation_bounds
    observation = spaces.Box(low=low, high=high, dtype=np.float32)
    action = spaces.Box(low=-1.0, high=1.0, shape=(4,), dtype=np.float32)
    return observation, action


class QuadEnv(gymnasium.Env):
    """One quadrotor environment: ``task`` is ``"hover"``, ``"track"`` or
    ``"recover"``, ``action_mode`` ``"rotor"``, ``"rates"`` or
    ``"attitude"``; the other keyword arguments are those of docs/rl.md
    (``dt``, ``max_episode_steps``, ``reward={...}``, ``randomize={...}``,
    ``vehicle={...}``, ``noise={...}``, ``wind={...}``, ``disturbance=[...]``,
    ``world="scenario.toml"``, ...).

    ``render_mode="foxglove"`` streams every step to Foxglove over its
    WebSocket protocol, as ``quad run --live`` does (docs/live-view.md): the
    server starts at the first ``reset`` on 127.0.0.1:``live_port`` (8765;
    0 picks a free one; the address is printed on stderr) and sends the
    steps at ``live_speed`` (sim seconds per wall second, 1 by default, or
    ``"max"``) while the env steps at full speed; ``close()`` ends it.
    Like gymnasium's ``"human"`` mode, rendering happens in ``step`` and
    ``render()`` returns None."""

    metadata = {"render_modes": ["rgb_array", "foxglove"], "render_fps": 100}

    def __init__(
        self,
        task: str = "hover",
        action_mode: str = "rotor",
        render_mode: Optional[str] = None,
        live_port: Optional[int] = None,
        live_speed: Any = None,
        **kwargs: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ArgumentError(f"render_mode = {render_mode!r}: allowed: None, 'rgb_array', 'foxglove'")
        if render_mode != "foxglove" and (live_port is not None or live_speed is not None):
            raise ArgumentError("live_port and live_speed are options of render_mode='foxglove'")
        self._live = (live_port, live_speed)
        self.task = task
        self.action_mode = action_mode
        self.render_mode = render_mode
        self._native = NativeEnv(task, action_mode, kwargs, 0)
        self.observation_space, self.action_space = _spaces(self._native)
        # One frame per env step.
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / self._native.dt))}
        self._seeded = False
        self._figure: Any = None

    @property
    def hover_action(self) -> np.ndarray:
        """The action that hovers the nominal vehicle, level (float32, 4)."""
        return self._native.hover_action

    @property
    def dt(self) -> float:
        """The env step, s."""
        return self._native.dt

    @property
    def native(self) -> NativeEnv:
        """The Rust environment (pose, params, wind of this episode)."""
        return self._native

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """A new episode. A ``seed`` restarts the environment's stream (the
        same seed gives the same episodes); ``None`` continues it. The
        first reset without a seed draws one from ``np_random``."""
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(_SEED_LIMIT))
        if seed is not None:
            self._seeded = True
        if self.render_mode == "foxglove":
            self._native.serve_live(*self._live)
        return self._native.reset(seed), {}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Holds ``action`` (4 values in [-1, 1], float32) for ``dt`` s."""
        return self._native.step(action)

    def render(self) -> Optional[np.ndarray]:
        """An RGB frame (H, W, 3) of the vehicle and its target: top view
        (x, y) and side view (x, z)."""
        if self.render_mode != "rgb_array":
            return None
        return _frame(self)

    def close(self) -> None:
        if self.render_mode == "foxglove":
            self._native.close_live()
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure[0])
            self._figure = None


def _frame(env: QuadEnv) -> np.ndarray:
    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if env._figure is None:
        fig = Figure(figsize=(6.4, 3.2), dpi=80)
        FigureCanvasAgg(fig)
        env._figure = (fig, fig.subplots(1, 2))
    fig, (top, side) = env._figure
    position, rotation, target = env._native.pose()
    arm = 0.23
    # Rotor positions in the body frame (ARCHITECTURE.md): 1 rear, 2 right,
    # 3 front, 4 left.
    rotors = np.array([[-arm, 0, 0], [0, -arm, 0], [arm, 0, 0], [0, arm, 0]]) @ rotation.T + position
    for ax, (i, j), name in ((top, (0, 1), "top (x, y)"), (side, (0, 2), "side (x, z)")):
        ax.clear()
        ax.set_title(name, fontsize=9)
        for a, b, colour in ((0, 2, "tab:blue"), (1, 3, "tab:gray")):
            ax.plot([rotors[a, i], rotors[b, i]], [rotors[a, j], rotors[b, j]], color=colour, lw=2)
        ax.plot(rotors[2, i], rotors[2, j], "o", color="tab:red", ms=4)  # the front rotor
        ax.plot(target[i], target[j], "x", color="tab:green", ms=8, mew=2)
        centre = (position[i] + target[i]) / 2, (position[j] + target[j]) / 2
        half = max(1.0, abs(position[i] - target[i]), abs(position[j] - target[j])) + 0.5
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_aspect("equal")
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()


class HoverEnv(QuadEnv):
    """The hover task (``quadsim/Hover-v0``)."""

    def __init__(self, action_mode: str = "rotor", render_mode: Optional[str] = None, **kwargs: Any) -> None:
        super().__init__("hover", action_mode, render_mode, **kwargs)


class TrackEnv(QuadEnv):
    """The trajectory-tracking task (``quadsim/Track-v0``)."""

    def __init__(self, action_mode: str = "rotor", render_mode: Optional[str] = None, **kwargs: Any) -> None:
        super().__init__("track", action_mode, render_mode, **kwargs)


class RecoverEnv(QuadEnv):
    """The recovery task (``quadsim/Recover-v0``)."""

    def __init__(self, action_mode: str = "rotor", render_mode: Optional[str] = None, **kwargs: Any) -> None:
        super().__init__("recover", action_mode, render_mode, **kwargs)


class QuadVectorEnv(VectorEnv):
    """``num_envs`` environments of one task stepped in one call to Rust:
    sub-environment ``i`` is the :class:`QuadEnv` seeded with ``seed + i``.
    ``autoreset_mode`` is Gymnasium's ``AutoresetMode.NEXT_STEP`` (the
    default) or ``AutoresetMode.SAME_STEP`` (the last observation of an
    ended episode in ``info["final_obs"]``, as ``SyncVectorEnv`` gives it;
    Stable-Baselines3's semantics). With ``copy=True`` (the default, as
    ``SyncVectorEnv``) the returned arrays are copies; with ``copy=False``
    they are the preallocated buffers, overwritten by the next call."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "hover",
        action_mode: str = "rotor",
        copy: bool = True,
        render_mode: Optional[str] = None,
        autoreset_mode: Union[str, AutoresetMode] = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ) -> None:
        if render_mode is not None:
            raise ArgumentError("the vector env does not render; make single envs with render_mode='rgb_array'")
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            mode = None
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ArgumentError(
                f"autoreset_mode = {autoreset_mode!r}: allowed: AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP"
            )
        self.autoreset_mode = mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self._native = NativeVecEnv(num_envs, task, action_mode, kwargs, 0)
        self.num_envs = self._native.num_envs
        self.task = task
        self.action_mode = action_mode
        self.copy = copy
        self.render_mode = None
        self.single_observation_space, self.single_action_space = _spaces(self._native)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        n = self.num_envs
        self._obs = np.zeros((n, self.single_observation_space.shape[0]), dtype=np.float32)
        self._rewards = np.zeros(n, dtype=np.float64)
        self._terminated = np.zeros(n, dtype=np.bool_)
        self._truncated = np.zeros(n, dtype=np.bool_)
        self._final_obs = np.zeros_like(self._obs)
        self._seeded = False

    @property
    def dt(self) -> float:
        """The env step, s."""
        return self._native.dt

    def reset(
        self,
        *,
        seed: Optional[Union[int, Sequence[int]]] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Resets every sub-environment; an int ``seed`` seeds
        sub-environment ``i`` with ``seed + i``, a sequence of ``num_envs``
        ints or Nones (Gymnasium's list) sub-environment ``i`` with
        ``seed[i]`` (None: it continues its stream). ``options`` may hold
        Gymnasium's ``reset_mask`` (bool, (num_envs,)): only the
        sub-environments where it is true reset, the others keep their
        episodes and rows; any other option is refused by name."""
        seeds: Optional[list] = None
        if seed is not None and not isinstance(seed, (int, np.integer)):
            if isinstance(seed, (str, bytes)) or not isinstance(seed, Sequence) and not isinstance(seed, np.ndarray):
                raise ArgumentError(
                    f"seed = {seed!r}: expected None, an int (sub-environment i gets seed + i) "
                    f"or a sequence of {self.num_envs} ints or Nones"
                )
            seeds = [None if s is None else int(s) if isinstance(s, np.integer) else s for s in seed]
            if len(seeds) != self.num_envs:
                raise ArgumentError(
                    f"seed: a list of {len(seeds)} seeds for {self.num_envs} sub-environments; "
                    f"give one per sub-environment (None keeps its stream)"
                )
        mask = None
        if options is not None:
            if not isinstance(options, dict):
                raise ArgumentError(f"options = {options!r}: expected a dict or None")
            unknown = sorted(str(k) for k in options if k != "reset_mask")
            if unknown:
                raise ArgumentError(
                    f"options: unknown option{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))}; "
                    "allowed: 'reset_mask'"
                )
            if "reset_mask" in options:
                mask = np.asarray(options["reset_mask"])
                if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
                    raise ArgumentError(
                        f"options['reset_mask']: expected a bool array of shape ({self.num_envs},), "
                        f"got dtype {mask.dtype} and shape {mask.shape}"
                    )
                mask = np.ascontiguousarray(mask)
        if seeds is not None:
            # Gymnasium's list of seeds: sub-environment i reset with
            # seeds[i]; on the first reset a None draws its seed as an
            # unseeded int reset would.
            super().reset(seed=None)
            if not self._seeded:
                seeds = [int(self.np_random.integers(_SEED_LIMIT)) if s is None else s for s in seeds]
            self._seeded = True
            self._native.reset(self._obs, seeds, mask)
            return (self._obs.copy() if self.copy else self._obs), {}
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(_SEED_LIMIT))
        if seed is not None:
            self._seeded = True
        self._native.reset(self._obs, None if seed is None else int(seed), mask)
        return (self._obs.copy() if self.copy else self._obs), {}

    def step(self, actions: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        """One step of every sub-environment (actions (num_envs, 4) in
        [-1, 1], float32)."""
        a = np.ascontiguousarray(actions, dtype=np.float32)
        if a.shape != (self.num_envs, 4):
            raise ArgumentError(f"actions: expected shape ({self.num_envs}, 4), got {a.shape}")
        info: Dict[str, Any] = {}
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            self._native.step_same_step(
                a, self._obs, self._final_obs, self._rewards, self._terminated, self._truncated
            )
            ended = self._terminated | self._truncated
            if ended.any():
                # SyncVectorEnv's layout: an object array of the ended rows
                # (None elsewhere) and its mask; the env infos are empty.
                final = np.full(self.num_envs, None, dtype=object)
                for i in np.flatnonzero(ended):
                    final[i] = self._final_obs[i].copy()
                info = {"final_obs": final, "_final_obs": ended.copy(), "final_info": {}, "_final_info": ended.copy()}
        else:
            self._native.step(a, self._obs, self._rewards, self._terminated, self._truncated)
        if self.copy:
            return (
                self._obs.copy(),
                self._rewards.copy(),
                self._terminated.copy(),
                self._truncated.copy(),
                info,
            )
        return self._obs, self._rewards, self._terminated, self._truncated, info


#: The Rust env's own episode length under ``gym.make``, where Gymnasium's
#: ``TimeLimit`` cuts the episodes: never reached.
_NO_TIME_LIMIT = 2**64 - 1


def make_env(task: str = "hover", **kwargs: Any) -> QuadEnv:
    """The entry point of ``gym.make`` for the registered ids: a
    :class:`QuadEnv` whose episodes Gymnasium's ``TimeLimit`` wrapper cuts,
    at ``spec.max_episode_steps`` (500) or at ``make``'s own
    ``max_episode_steps`` (``-1``: never), so the Rust env's limit is off
    and the two never disagree. ``gym.make`` consumes
    ``max_episode_steps``; it never reaches this function."""
    kwargs["max_episode_steps"] = _NO_TIME_LIMIT
    return QuadEnv(task, **kwargs)


def make_vec(num_envs: int = 1, task: str = "hover", **kwargs: Any) -> QuadVectorEnv:
    """The vector entry point of the registered ids (``gym.make_vec`` passes
    ``max_episode_steps``, the spec's 500 unless given, to the Rust vector
    env, which cuts the episodes itself)."""
    return QuadVectorEnv(num_envs=num_envs, task=task, **kwargs)
