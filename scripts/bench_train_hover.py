#!/usr/bin/env python3
"""Env steps per second of PPO training on quadsim/Hover-v0 (attitude
actions), for the old and the new recipe of scripts/train_hover.py, in one
process, interleaved, so the host's load moves them alike; opt-in, it needs
torch (docs/rl-training.md, "Where a training second goes"):

    .venv-sb3/bin/python scripts/bench_train_hover.py --steps 65536 --repeats 2
    .venv-sb3/bin/python scripts/bench_train_hover.py --profile new

Each configuration is warmed up with one rollout, then timed over
``--steps`` env steps of ``model.learn`` (rollout collection and the PPO
update together), ``--repeats`` times in turn. ``--profile NAME`` instead
runs one configuration under cProfile and prints where the time went:
rollout collection (its Rust env step, the Python wrappers, the policy's
forward pass) and the PPO update. torch and rayon one thread each, as in
training.
"""

from __future__ import annotations

import argparse
import cProfile
import importlib.util
import os
import pathlib
import pstats
import sys
import time

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize  # noqa: E402

import quadsim  # noqa: E402,F401
from quadsim.sb3 import make_sb3_vec  # noqa: E402

_spec = importlib.util.spec_from_file_location("train_hover", pathlib.Path(__file__).with_name("train_hover.py"))
train_hover = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(train_hover)

# name: (sub-envs, steps per rollout, minibatch, epochs, new recipe's wrappers)
CONFIGS = {
    "old": (64, 256, 4096, 10, False),  # the recipe before this change
    "old-256x64": (256, 64, 4096, 10, False),  # the same rollout size, 4x the sub-envs
    "new": (256, 64, 1024, 10, True),  # the recipe of the ten seeds (K17)
    "new-5x512": (256, 64, 512, 5, True),  # the faster variant (K18): the same Adam steps, half the epochs
}


def build(name: str) -> PPO:
    n_envs, n_steps, batch, epochs, wrapped = CONFIGS[name]
    env = make_sb3_vec("quadsim/Hover-v0", num_envs=n_envs, action_mode="attitude", reward=train_hover.REWARD)
    log_std = -0.5
    if wrapped:
        hover = gym.make("quadsim/Hover-v0", action_mode="attitude").unwrapped.hover_action.astype(np.float32)
        env = train_hover.PrecisionBonus(train_hover.HoverOffset(env, hover), 3.0, 0.05)
        log_std = -1.5
    venv = VecNormalize(VecMonitor(env), norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=0.99)
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=n_steps,
        batch_size=batch,
        n_epochs=epochs,
        learning_rate=1e-3 if wrapped else 3e-4,
        policy_kwargs={"net_arch": [64, 64], "log_std_init": log_std},
        seed=0,
        device="cpu",
    )
    model.learn(n_envs * n_steps)  # warm-up: one rollout and one update
    return model


def profile(name: str, steps: int) -> None:
    model = build(name)
    pr = cProfile.Profile()
    t0 = time.perf_counter()
    pr.enable()
    model.learn(steps, reset_num_timesteps=False)
    pr.disable()
    wall = time.perf_counter() - t0
    stats = pstats.Stats(pr).stats  # {(file, line, fn): (cc, nc, tottime, cumtime, callers)}

    def cum(fn_name: str, file_part: str = "") -> float:
        return sum(v[3] for k, v in stats.items() if k[2] == fn_name and file_part in k[0])

    def tot(fn_part: str) -> float:
        # A method of an extension type is keyed "<method 'name' of ...>".
        return sum(v[2] for k, v in stats.items() if fn_part in k[2])

    collect, train = cum("collect_rollouts"), cum("train", "ppo.py")
    rust = tot("step_same_step")
    wrappers = cum("step_wait", "vec_normalize.py") - rust
    forward = cum("forward", "policies.py")
    print(f"{name}: {steps / wall:,.0f} env steps/s under cProfile ({wall:.1f} s for {steps} env steps)")
    rows = [
        ("rollout collection", collect),
        ("  the Rust vector env step (NativeVecEnv.step_same_step)", rust),
        ("  the Python layers around it (VecNormalize, VecMonitor, recipe wrappers, adapters)", wrappers),
        ("  the policy's forward pass (actions and values)", forward),
        ("  the rest of collection (rollout buffer, tensors, callbacks)", collect - rust - wrappers - forward),
        ("PPO update (minibatches, backward, Adam)", train),
    ]
    for label, seconds in rows:
        print(f"| {label} | {seconds:.2f} s | {100 * seconds / wall:.0f} % | {1e6 * seconds / steps:.1f} µs |")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=65_536, help="env steps timed per configuration and repeat")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--profile", choices=sorted(CONFIGS), help="profile one configuration instead")
    a = p.parse_args()
    if a.steps <= 0 or a.repeats <= 0:
        p.error("--steps and --repeats must be positive")
    torch.set_num_threads(1)
    if a.profile:
        profile(a.profile, a.steps)
        return 0
    models = {name: build(name) for name in CONFIGS}
    rates: dict = {name: [] for name in CONFIGS}
    for _ in range(a.repeats):
        for name, model in models.items():
            t0 = time.perf_counter()
            model.learn(a.steps, reset_num_timesteps=False)
            rates[name].append(a.steps / (time.perf_counter() - t0))
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print("| configuration | sub-envs x steps, minibatch, epochs | env steps/s (each repeat) | ratio to old |")
    print("|---|---|---|---|")
    base = np.mean(rates["old"])
    for name, r in rates.items():
        n_envs, n_steps, batch, epochs, _ = CONFIGS[name]
        each = ", ".join(f"{x:,.0f}" for x in r)
        print(f"| {name} | {n_envs} x {n_steps}, {batch}, {epochs} | {each} | {np.mean(r) / base:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
