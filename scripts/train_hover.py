#!/usr/bin/env python3
"""Stable-Baselines3 PPO learns hover on quadsim's Rust vector env
(``gymnasium.make_vec("quadsim/Hover-v0", ...)`` through
``quadsim.sb3.QuadSB3VecEnv``); opt-in, it needs torch (docs/rl-training.md,
"Training"):

    .venv-sb3/bin/python scripts/train_hover.py --seed 0 --out runs/hover

The hover criterion (docs/rl-training.md): an evaluation episode succeeds if it runs
its 5 s (500 env steps of 10 ms) without terminating and the mean distance
to the target over its last second (the last 100 observations) is below
0.1 m; a trained policy reaches hover if at least 95 of 100 evaluation
episodes succeed, from Hover-v0's randomized initial states (seeds
1,000,000 + k, never seen in training) with the deterministic (mean)
action. The policy is evaluated every ``--eval-every`` env steps; the
curve, the wall time and the final figures go to ``OUT/seed-S.json``.
Single-threaded on purpose (torch and rayon one thread each), so that two
seeds can run side by side on a 2-core host.

The defaults are the recipe of docs/rl-training.md: 256 sub-environments x 64 steps
per rollout, minibatch 1,024, 10 epochs, Adam 1e-3 decayed linearly to 1e-4
over the budget, initial log std -1.5 (yaw -3), actions relative to the
hover action (`HoverOffset`) and the precision term 3 exp(-|e_p| / 0.05 m)
(`PrecisionBonus`) added to Hover-v0's reward in training. Evaluation uses
the env's own reward-free criterion, so the shaping cannot make it easier.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

# Before quadsim is imported: rayon sizes its pool on first use.
os.environ.setdefault("RAYON_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecEnvWrapper, VecMonitor, VecNormalize  # noqa: E402

import quadsim  # noqa: E402,F401  (registers the ids)
from quadsim.sb3 import make_sb3_vec  # noqa: E402

EPISODE_STEPS = 500
LAST_SECOND = 100
HOVER_DISTANCE = 0.1  # m
EVAL_SEED = 1_000_000
PASS_RATE = 0.95
# NOTE: Hover-v0's defaults since 2026-12-21, passed explicitly so the
# recipe does not move with them. The earlier defaults (alive 1, crash 10,
# position 1 per m) made a step more than about 1 m from the target worth
# less than nothing, and the randomized starts are up to 1.7 m away: PPO
# then learned to end episodes early (crash 10 is cheaper than 500
# negative steps). These keep a step positive out to 3 m and make ending
# dear.
REWARD = {"alive": 3.0, "crash": 100.0}


class PrecisionBonus(VecEnvWrapper):
    """Adds the recipe's precision term to Hover-v0's reward:
    ``weight * exp(-|e_p| / scale)`` per env step, |e_p| (m) the distance
    to the target after the step (the observation's first three values;
    the ended episode's last observation on the step that ends it). It
    rewards the last centimetres, where Hover-v0's `position` term (linear
    in |e_p|) changes the return by little against the alive bonus. The
    term is the training script's shaping, not the env's: evaluation reads
    the raw observation."""

    def __init__(self, venv, weight: float, scale: float) -> None:
        super().__init__(venv)
        self.weight, self.scale = weight, scale

    def reset(self):
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        position = obs[:, 0:3].astype(np.float64)
        for i in np.flatnonzero(dones):
            position[i] = infos[i]["terminal_observation"][0:3]
        rewards = rewards + (self.weight * np.exp(-np.linalg.norm(position, axis=1) / self.scale)).astype(np.float32)
        return obs, rewards, dones, infos


class HoverOffset(VecEnvWrapper):
    """The policy's action is taken relative to the env's hover action:
    the env receives ``clip(a + hover_action, -1, 1)``. Hover-v0's action 0
    in the attitude mode is half the maximum collective thrust, 1.57 times
    the nominal weight, so an untrained policy (mean action 0) climbs away
    at about 5.6 m/s² and its episodes end at `max_distance`; with the offset
    the untrained policy starts near hover. A change of variable, not of the env: `evaluate` applies it
    too."""

    def __init__(self, venv, hover_action: np.ndarray) -> None:
        super().__init__(venv)
        self.hover = np.asarray(hover_action, dtype=np.float32)

    def reset(self):
        return self.venv.reset()

    def step_async(self, actions):
        self.venv.step_async(np.clip(actions + self.hover, -1.0, 1.0).astype(np.float32))

    def step_wait(self):
        return self.venv.step_wait()


class Progress(VecEnvWrapper):
    """Potential-based shaping (Ng, Harada and Russell 1999) with the
    potential ``-weight * |e_p|``: adds ``weight * (|e_p| - gamma * |e_p'|)``
    per env step, |e_p| and |e_p'| (m) the distance to the target before
    and after the step, so moving towards the target pays at once rather
    than through the critic (the optimal policy is unchanged)."""

    def __init__(self, venv, weight: float, gamma: float) -> None:
        super().__init__(venv)
        self.weight, self.gamma = weight, gamma
        self.before = np.zeros(venv.num_envs)

    def reset(self):
        obs = self.venv.reset()
        self.before = np.linalg.norm(obs[:, 0:3].astype(np.float64), axis=1)
        return obs

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        now = np.linalg.norm(obs[:, 0:3].astype(np.float64), axis=1)
        after = now.copy()
        for i in np.flatnonzero(dones):
            after[i] = np.linalg.norm(infos[i]["terminal_observation"][0:3])
        rewards = rewards + (self.weight * (self.before - self.gamma * after)).astype(np.float32)
        self.before = now
        return obs, rewards, dones, infos


def evaluate(model: PPO, norm: VecNormalize, action_mode: str, episodes: int, offset: np.ndarray) -> dict:
    """The hover criterion over `episodes` evaluation episodes (one vector
    env of `episodes` sub-environments, one episode each); the policy sees
    the observations normalised with the training statistics `norm`, the
    criterion reads the raw ones."""
    envs = gym.make_vec("quadsim/Hover-v0", num_envs=episodes, action_mode=action_mode)
    obs, _ = envs.reset(seed=EVAL_SEED)
    ended = np.zeros(episodes, dtype=bool)
    distance_sum = np.zeros(episodes)
    for k in range(EPISODE_STEPS):
        action, _ = model.predict(norm.normalize_obs(obs), deterministic=True)
        obs, _, terminated, truncated, _ = envs.step(np.clip(action + offset, -1.0, 1.0).astype(np.float32))
        # Rows that terminated earlier have autoreset: masked out.
        if k >= EPISODE_STEPS - LAST_SECOND:
            distance_sum += np.linalg.norm(obs[:, 0:3], axis=1)
        ended |= terminated
    envs.close()
    mean_distance = distance_sum / LAST_SECOND
    success = ~ended & (mean_distance < HOVER_DISTANCE)
    alive = ~ended
    return {
        "success_rate": float(success.mean()),
        "terminated": int(ended.sum()),
        "median_last_second_distance_m": float(np.median(mean_distance[alive])) if alive.any() else None,
        "max_last_second_distance_m": float(mean_distance[alive].max()) if alive.any() else None,
    }


class Curve:
    """The training curve: an evaluation, SB3's mean episode reward and
    the training time (evaluations excluded) at each point."""

    def __init__(self, action_mode: str, episodes: int, start: float, offset: np.ndarray) -> None:
        self.action_mode, self.episodes, self.start, self.offset = action_mode, episodes, start, offset
        self.points: list = []
        self.eval_seconds = 0.0

    def record(self, model: PPO, norm: VecNormalize) -> dict:
        t0 = time.perf_counter()
        e = evaluate(model, norm, self.action_mode, self.episodes, self.offset)
        self.eval_seconds += time.perf_counter() - t0
        buf = model.ep_info_buffer
        e["timesteps"] = int(model.num_timesteps)
        e["train_seconds"] = time.perf_counter() - self.start - self.eval_seconds
        e["episode_reward_mean"] = float(np.mean([i["r"] for i in buf])) if buf else None
        e["episode_length_mean"] = float(np.mean([i["l"] for i in buf])) if buf else None
        self.points.append(e)
        print(json.dumps(e), flush=True)
        return e


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    # The defaults are the recipe of docs/rl-training.md ("The recipe"); the other
    # values were candidates (docs/rl-training.md, "Candidates tried").
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timesteps", type=int, default=2_097_152, help="env steps of training (the budget)")
    p.add_argument("--num-envs", type=int, default=256)
    p.add_argument("--n-steps", type=int, default=64, help="PPO rollout length per sub-environment")
    p.add_argument("--batch-size", type=int, default=1024, help="PPO minibatch, samples")
    p.add_argument("--n-epochs", type=int, default=10, help="PPO epochs per rollout")
    p.add_argument("--learning-rate", type=float, default=1e-3, help="Adam's learning rate at the start")
    p.add_argument("--lr-final", type=float, default=1e-4, help="decayed linearly to this at --timesteps (a negative value: constant)")
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--gae-lambda", type=float, default=0.95)
    p.add_argument("--ent-coef", type=float, default=0.0)
    p.add_argument("--log-std-init", type=float, default=-1.5, help="initial log std of the Gaussian policy")
    p.add_argument("--log-std-init-yaw", type=float, default=-3.0, help="initial log std of the yaw action alone (attitude mode)")
    p.add_argument("--hover-offset", action=argparse.BooleanOptionalAction, default=True, help="actions relative to the hover action (HoverOffset)")
    p.add_argument("--precision", type=float, default=3.0, help="weight of the precision term (PrecisionBonus), per step; 0: none")
    p.add_argument("--precision-scale", type=float, default=0.05, help="its length scale, m")
    p.add_argument("--progress", type=float, default=0.0, help="weight of the potential-based progress term (Progress), per m; 0: none")
    p.add_argument("--reward", action="append", default=[], metavar="KEY=NUMBER", help="a Hover-v0 reward weight over the recipe's (repeatable)")
    p.add_argument("--train-env", action="append", default=[], metavar="KEY=NUMBER", help="a Hover-v0 keyword of the training env only, e.g. init_yaw=0.2 (diagnostics; evaluation keeps the defaults)")
    p.add_argument("--action-mode", default="attitude", choices=["rotor", "rates", "attitude"])
    p.add_argument("--eval-every", type=int, default=131_072, help="env steps between evaluations")
    p.add_argument("--eval-episodes", type=int, default=100)
    p.add_argument("--stop-at-pass", action="store_true", help="stop once an evaluation passes the criterion")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("runs/hover"))
    a = p.parse_args()
    if a.timesteps <= 0 or a.num_envs <= 0 or a.eval_episodes <= 0 or a.n_epochs <= 0:
        p.error("--timesteps, --num-envs, --n-epochs and --eval-episodes must be positive")
    if a.precision < 0 or a.precision_scale <= 0:
        p.error("--precision must be >= 0 and --precision-scale > 0 (m)")

    torch.set_num_threads(1)
    # Observations and rewards normalised by running statistics (SB3's
    # VecNormalize; the episode returns SB3 logs are VecMonitor's, raw).
    def pairs(items, flag, example):
        """`KEY=NUMBER` options as a dict, or a usage error naming `flag`."""
        out = {}
        for kv in items:
            key, _, value = kv.partition("=")
            try:
                out[key] = float(value)
            except ValueError:
                p.error(f"{flag} {kv!r}: expected KEY=NUMBER, e.g. {example}")
        return out

    reward = dict(REWARD) | pairs(a.reward, "--reward", "velocity=0.5")
    train_env = pairs(a.train_env, "--train-env", "init_yaw=0.2")
    env = make_sb3_vec("quadsim/Hover-v0", num_envs=a.num_envs, action_mode=a.action_mode, reward=reward, **train_env)
    offset = np.zeros(4, dtype=np.float32)
    if a.hover_offset:
        offset = gym.make("quadsim/Hover-v0", action_mode=a.action_mode).unwrapped.hover_action.astype(np.float32)
        env = HoverOffset(env, offset)
    if a.precision > 0:
        env = PrecisionBonus(env, a.precision, a.precision_scale)
    if a.progress > 0:
        env = Progress(env, a.progress, a.gamma)
    venv = VecNormalize(VecMonitor(env), norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=a.gamma)
    holder: list = []

    def learning_rate(_progress: float) -> float:
        # Linear in the env steps done out of --timesteps (SB3's own
        # progress restarts with every learn() call of the loop below).
        if a.lr_final is None or a.lr_final < 0 or not holder:
            return a.learning_rate
        f = min(1.0, holder[0].num_timesteps / a.timesteps)
        return a.learning_rate + f * (a.lr_final - a.learning_rate)

    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=a.n_steps,
        batch_size=a.batch_size,
        n_epochs=a.n_epochs,
        learning_rate=learning_rate,
        gamma=a.gamma,
        gae_lambda=a.gae_lambda,
        clip_range=0.2,
        ent_coef=a.ent_coef,
        policy_kwargs={"net_arch": [64, 64], "log_std_init": a.log_std_init},
        seed=a.seed,
        device="cpu",
        verbose=0,
    )
    if a.log_std_init_yaw is not None and a.action_mode == "attitude":
        # Attitude mode: a[3] is the absolute yaw command, a · π rad; the
        # shared initial std (0.61 at log std -0.5) would make it a random
        # heading every step, and with it the frame of the roll and pitch
        # commands.
        with torch.no_grad():
            model.policy.log_std[3] = a.log_std_init_yaw
    holder.append(model)
    start = time.perf_counter()
    curve = Curve(a.action_mode, a.eval_episodes, start, offset)
    passed_at = None
    while model.num_timesteps < a.timesteps:
        chunk = min(a.eval_every, a.timesteps - model.num_timesteps)
        model.learn(chunk, reset_num_timesteps=model.num_timesteps == 0, progress_bar=False)
        point = curve.record(model, venv)
        if passed_at is None and point["success_rate"] >= PASS_RATE:
            passed_at = point
            if a.stop_at_pass:
                break
    wall = time.perf_counter() - start
    result = {
        "seed": a.seed,
        "action_mode": a.action_mode,
        "reward": reward,
        "num_envs": a.num_envs,
        "n_steps": a.n_steps,
        "batch_size": a.batch_size,
        "n_epochs": a.n_epochs,
        "learning_rate": a.learning_rate,
        "lr_final": a.lr_final,
        "gamma": a.gamma,
        "ent_coef": a.ent_coef,
        "log_std_init": a.log_std_init,
        "log_std_init_yaw": a.log_std_init_yaw,
        "hover_offset": a.hover_offset,
        "precision": a.precision,
        "progress": a.progress,
        "gae_lambda": a.gae_lambda,
        "train_env": train_env,
        "precision_scale_m": a.precision_scale,
        "timesteps": int(model.num_timesteps),
        "wall_seconds": wall,
        "train_seconds": wall - curve.eval_seconds,
        "criterion": {
            "episode_steps": EPISODE_STEPS,
            "last_steps": LAST_SECOND,
            "distance_m": HOVER_DISTANCE,
            "episodes": a.eval_episodes,
            "pass_rate": PASS_RATE,
            "eval_seed": EVAL_SEED,
        },
        "passed": passed_at is not None,
        "passed_at": passed_at,
        "final": curve.points[-1],
        "curve": curve.points,
    }
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / f"seed-{a.seed}.json").write_text(json.dumps(result, indent=1))
    print(f"seed {a.seed}: passed={result['passed']} wall {wall:.0f} s, final {curve.points[-1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
