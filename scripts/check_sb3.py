#!/usr/bin/env python3
"""Stable-Baselines3's environment checker on every registered quadsim id
and action mode (opt-in: SB3 needs torch, several GB, so this is not part of
scripts/test):

    .venv/bin/pip install stable-baselines3
    .venv/bin/python scripts/check_sb3.py

Exits non-zero if SB3's `check_env` raises or warns for any of them.
"""

from __future__ import annotations

import sys
import warnings

import gymnasium as gym
from stable_baselines3.common.env_checker import check_env

import quadsim  # noqa: F401  (registers the ids)
from quadsim.gym import ENV_IDS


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
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
