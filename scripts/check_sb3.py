#!/usr/bin/env python3
"""Stable-Baselines3's environment checker on every registered quadsim id
and action mode (opt-in: SB3 needs torch, several GB, so this is not part of
scripts/test):

    .venv/bin/pip install stable-baselines3
    .venv/bin/python scripts/check_sb3.py

Exits non-zero if SB3's `check_env` raises or warns for any of them, or if
`quadsim.sb3`'s VecEnv adapter breaks SB3's vector contract (reset/step
shapes and dtypes, `terminal_observation` on every ended sub-environment,
the same episodes as single envs reset at once).
"""

from __future__ import annotations

import sys
import warnings

import gymnasium as gym
import numpy as np
from stable_baselines3.common.env_checker import check_env

import quadsim  # noqa: F401  (registers the ids)
from quadsim.gym import ENV_IDS, QuadEnv
from quadsim.sb3 import make_sb3_vec


def check_adapter() -> str:
    """'' if the adapter keeps SB3's contract, else what broke."""
    n, steps = 4, 60
    venv = make_sb3_vec("quadsim/Hover-v0", num_envs=n, max_episode_steps=25)
    singles = [QuadEnv("hover", max_episode_steps=25) for _ in range(n)]
    venv.seed(3)
    obs = venv.reset()
    want = np.stack([e.reset(seed=3 + i)[0] for i, e in enumerate(singles)])
    if obs.shape != (n, 22) or not np.array_equal(obs, want):
        return "reset: not the single envs' first observations"
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(steps):
        a = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
        obs, rewards, dones, infos = venv.step(a)
        if rewards.dtype != np.float32 or dones.dtype != np.bool_ or len(infos) != n:
            return f"step: dtypes {rewards.dtype}, {dones.dtype}, {len(infos)} infos"
        for i, e in enumerate(singles):
            o, r, te, tr, _ = e.step(a[i])
            if te or tr:
                ends += 1
                last = infos[i].get("terminal_observation")
                if last is None or not np.array_equal(last, o):
                    return f"step: env {i} ended without its last observation"
                if infos[i]["TimeLimit.truncated"] != (tr and not te):
                    return f"step: env {i} TimeLimit.truncated"
                o, _ = e.reset()
            if not np.array_equal(obs[i], o) or rewards[i] != np.float32(r) or dones[i] != (te or tr):
                return f"step: env {i} differs from the single env"
    return "" if ends >= n else "no episode ended"


def main() -> int:
    failed = 0
    for env_id in sorted(ENV_IDS):
        for mode in ("rotor", "rates", "attitude"):
            env = gym.make(env_id, action_mode=mode)
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                try:
                    check_env(env.unwrapped, warn=True)
                except Exception as e:  # noqa: BLE001  (report every failure)
                    print(f"FAIL {env_id} {mode}: {e}")
                    failed += 1
                    continue
            if caught:
                print(f"WARN {env_id} {mode}: " + "; ".join(str(w.message) for w in caught))
                failed += 1
            else:
                print(f"ok   {env_id} {mode}")
            env.close()
    broken = check_adapter()
    if broken:
        print(f"FAIL quadsim.sb3 adapter: {broken}")
        failed += 1
    else:
        print("ok   quadsim.sb3 adapter (SB3 VecEnv contract, same episodes as single envs)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
