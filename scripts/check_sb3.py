#!/usr/bin/env python3
"""Stable-Baselines3's environment checker on every registered quadsim id
and action mode (opt-in: SB3 needs torch, several GB, so this is not part of
scripts/test):

    .venv/bin/pip install stable-baselines3
    .venv/bin/python scripts/check_sb3.py

Exits non-zero if SB3's `check_env` raises or warns for any of them, or if
`quadsim.sb3`'s VecEnv adapter breaks SB3's vector contract (reset/step
shapes and dtypes, `terminal_observation` on every ended sub-environment,
the same episodes as single envs reset at once), or if the training-only
wrappers of scripts/train_hover.py (`HoverOffset`, `PrecisionBonus`) do not
do what docs/rl.md says.
"""

from __future__ import annotations

import importlib.util
import pathlib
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


def check_recipe_wrappers() -> str:
    """'' if scripts/train_hover.py's wrappers keep their documented
    meaning, else what broke: with `HoverOffset` a zero action holds the
    nominal vehicle started at rest on the target (without it, the same
    action climbs at about 5.6 m/s²), and `PrecisionBonus` adds exactly
    weight * exp(-|e_p| / scale) to Hover-v0's reward, episode ends included."""
    spec = importlib.util.spec_from_file_location("train_hover", pathlib.Path(__file__).with_name("train_hover.py"))
    train_hover = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(train_hover)
    at_rest = {"init_position": 0.0, "init_velocity": 0.0, "init_tilt": 0.0, "init_yaw": 0.0, "init_body_rate": 0.0}
    hover = gym.make("quadsim/Hover-v0", action_mode="attitude").unwrapped.hover_action
    for offset, lo, hi in ((True, 0.0, 0.01), (False, 2.0, 3.5)):
        venv = make_sb3_vec("quadsim/Hover-v0", num_envs=2, action_mode="attitude", **at_rest)
        if offset:
            venv = train_hover.HoverOffset(venv, hover)
        venv.seed(0)
        venv.reset()
        for _ in range(100):  # 1 s
            obs, _, dones, _ = venv.step(np.zeros((2, 4), dtype=np.float32))
            if dones.any():
                return f"HoverOffset={offset}: an episode ended within 1 s"
        d = float(np.abs(obs[:, 0:3]).max())
        if not lo <= d <= hi:
            return f"HoverOffset={offset}: position error {d:.3f} m after 1 s of zero actions, expected {lo} to {hi} m"
    n, weight, scale = 8, 3.0, 0.05
    plain = make_sb3_vec("quadsim/Hover-v0", num_envs=n, action_mode="attitude", max_episode_steps=20)
    shaped = train_hover.PrecisionBonus(
        make_sb3_vec("quadsim/Hover-v0", num_envs=n, action_mode="attitude", max_episode_steps=20), weight, scale
    )
    for v in (plain, shaped):
        v.seed(5)
        v.reset()
    rng = np.random.default_rng(1)
    ends = 0
    for _ in range(50):
        a = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
        _, r0, _, _ = plain.step(a)
        obs, r1, dones, infos = shaped.step(a)
        position = obs[:, 0:3].astype(np.float64)
        for i in np.flatnonzero(dones):
            ends += 1
            position[i] = infos[i]["terminal_observation"][0:3]
        want = r0 + (weight * np.exp(-np.linalg.norm(position, axis=1) / scale)).astype(np.float32)
        if not np.allclose(r1, want, rtol=0, atol=1e-5):
            return f"PrecisionBonus: reward {r1} where {want} was expected"
    return "" if ends >= n else "PrecisionBonus: no episode ended"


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
    broken = check_recipe_wrappers()
    if broken:
        print(f"FAIL scripts/train_hover.py wrappers: {broken}")
        failed += 1
    else:
        print("ok   scripts/train_hover.py wrappers (HoverOffset holds hover at rest, PrecisionBonus adds its term)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
