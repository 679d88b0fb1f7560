"""Stable-Baselines3's ``VecEnv`` on quadsim's Rust vector env (opt-in: it
imports ``stable_baselines3``, which needs torch; nothing else in quadsim
imports this module)::

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    from quadsim.sb3 import make_sb3_vec

    venv = VecMonitor(make_sb3_vec("quadsim/Hover-v0", num_envs=64, action_mode="attitude"))
    PPO("MlpPolicy", venv).learn(100_000)

SB3's vector envs reset an ended sub-environment in the same step and put
its last observation in ``infos[i]["terminal_observation"]``; this adapter
drives :class:`quadsim.gym.QuadVectorEnv` in Gymnasium's
``AutoresetMode.SAME_STEP``, which steps the same episodes (the same
streams, sub-environment ``i`` seeded ``seed + i`` as SB3 seeds its own),
and converts. It holds no dynamics: every step is one call to Rust.
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence, Type

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from .gym import QuadVectorEnv

__all__ = ["QuadSB3VecEnv", "make_sb3_vec"]


class QuadSB3VecEnv(VecEnv):
    """A :class:`QuadVectorEnv` (in ``AutoresetMode.SAME_STEP``) as an SB3
    ``VecEnv``. Rewards are returned as float32, SB3's dtype."""

    def __init__(self, env: QuadVectorEnv) -> None:
        if env.autoreset_mode != AutoresetMode.SAME_STEP:
            raise ValueError(
                "env: SB3 needs the same-step autoreset: make it with autoreset_mode=AutoresetMode.SAME_STEP"
            )
        self.env = env
        self._actions: Optional[np.ndarray] = None
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)

    def reset(self) -> VecEnvObs:
        # SB3's seed(s) stores s + i for sub-environment i: the vector env's
        # own seeding from s.
        seed = self._seeds[0]
        obs, _ = self.env.reset(seed=seed)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, terminated, truncated, info = self.env.step(self._actions)
        dones = terminated | truncated
        infos: List[dict] = [{} for _ in range(self.num_envs)]
        if info:
            final = info["final_obs"]
            for i in np.flatnonzero(dones):
                infos[i] = {
                    "terminal_observation": final[i],
                    "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                }
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.env.close()

    def _indices(self, indices: VecEnvIndices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> List[Any]:
        """The vector env's attribute (every sub-environment shares its
        configuration), once per index."""
        value = getattr(self.env, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"set_attr({attr_name!r}): the quadsim vector env's sub-environments are Rust's")

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any) -> List[Any]:
        raise AttributeError(f"env_method({method_name!r}): the quadsim vector env's sub-environments are Rust's")

    def env_is_wrapped(self, wrapper_class: Type[gymnasium.Wrapper], indices: VecEnvIndices = None) -> List[bool]:
        return [False for _ in self._indices(indices)]


def make_sb3_vec(env_id: str = "quadsim/Hover-v0", num_envs: int = 1, **kwargs: Any) -> QuadSB3VecEnv:
    """``gymnasium.make_vec(env_id, num_envs, autoreset_mode=SAME_STEP,
    **kwargs)`` (quadsim's Rust vector env) as an SB3 ``VecEnv``."""
    env = gymnasium.make_vec(env_id, num_envs=num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
    if not isinstance(env, QuadVectorEnv):
        raise ValueError(f"env_id = {env_id!r}: not a quadsim id (its vector env is {type(env).__name__})")
    return QuadSB3VecEnv(env)
