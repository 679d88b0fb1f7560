#!/usr/bin/env python3
"""Train a small hover policy with numpy only (no torch): evolution strategies
(OpenAI-ES: antithetic Gaussian perturbations, centred ranks, Adam) on
quadsim's Rust vector env ``gym.make_vec("quadsim/Hover-v0",
action_mode="attitude")``; writes the policy file that
examples/fly_hover_policy.py flies::

    RAYON_NUM_THREADS=1 nice -n 19 python3 examples/train_hover_es.py --seed 0 --out examples/hover_policy.json

Each generation flies every perturbed policy of the population on the same
``--episodes`` randomized starts (common random numbers: the antithetic pair
of a perturbation sees the same episodes, so their difference is the
policy's, not the starts'), all in one vector env of population x episodes
sub-environments, one call to Rust per env step. A policy's fitness is its
mean episode return: Hover-v0's reward plus the precision term of docs/rl.md's
recipe, ``3 exp(-|e_p| / 0.05 m)`` per step (nothing after a termination).
The training starts are drawn from seeds below 900,000; every
``--eval-every`` generations the current policy is checked on the hover
criterion over 100 validation episodes (seeds 900,000 + k) and the best one
so far is kept. At the end the kept policy is evaluated once on the 100
held-out episodes of the criterion (seeds 1,000,000 + k, never used for
training or selection), and the file stores the weights, this command, the
seed, the budget, the env settings, the training's time and both results.

The policy's output is taken relative to the env's hover action (docs/rl.md,
``HoverOffset``): the zero policy, the starting point, commands level hover
thrust, so the first generations do not fly away.
Reproducible: the same arguments give the same policy, bit for bit (numpy's
seeded generator; the env is deterministic per seed).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import shlex
import sys
import time
from typing import Any, Dict, List, Tuple

# Before quadsim is imported: rayon sizes its pool on first use; numpy's BLAS
# one thread too (the arrays are small).
os.environ.setdefault("RAYON_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from fly_hover_policy import (  # noqa: E402
    ENV_ID,
    EPISODE_STEPS,
    EVAL_EPISODES,
    EVAL_SEED,
    FORMAT,
    PASS_COUNT,
    Policy,
    criterion,
    hover_action,
)

VALIDATION_SEED = 900_000
OBS = 22
ACTIONS = 4
PRECISION_WEIGHT = 3.0
PRECISION_SCALE = 0.05  # m


def shapes(hidden: List[int]) -> List[Tuple[int, int]]:
    """The (outputs, inputs) of every layer."""
    sizes = [OBS, *hidden, ACTIONS]
    return [(sizes[i + 1], sizes[i]) for i in range(len(sizes) - 1)]


def unflatten(theta: np.ndarray, hidden: List[int]) -> List[Tuple[np.ndarray, np.ndarray]]:
    """The layers (weight, bias) of a flat parameter vector, or of a batch
    of them (leading axes kept)."""
    layers, i = [], 0
    lead = theta.shape[:-1]
    for out, inp in shapes(hidden):
        w = theta[..., i : i + out * inp].reshape(*lead, out, inp)
        i += out * inp
        b = theta[..., i : i + out]
        i += out
        layers.append((w, b))
    return layers


def size(hidden: List[int]) -> int:
    return sum(out * inp + out for out, inp in shapes(hidden))


def to_float32(theta: np.ndarray) -> np.ndarray:
    """The parameters as the policy file stores them (float32)."""
    return theta.astype(np.float32).astype(np.float64)


def as_layers(theta: np.ndarray, hidden: List[int]) -> List[Dict[str, Any]]:
    """The policy file's layers: float32 values in their shortest decimal
    form (read back, they give the same float32)."""

    def short(a: np.ndarray) -> Any:
        if a.ndim == 1:
            return [float(np.format_float_positional(np.float32(x), unique=True, trim="-")) for x in a]
        return [short(row) for row in a]

    return [{"weight": short(w), "bias": short(b)} for w, b in unflatten(to_float32(theta), hidden)]


def outputs(theta: np.ndarray, hidden: List[int], obs: np.ndarray) -> np.ndarray:
    """The outputs of P policies (theta: (P, size)) on their episodes (obs:
    (P, E, 22)), float32 as the policy file's ``Policy``."""
    x = obs
    layers = unflatten(theta.astype(np.float32), hidden)
    for k, (w, b) in enumerate(layers):
        x = np.einsum("ped,pod->peo", x, w) + b[:, None, :]
        if k < len(layers) - 1:
            x = np.tanh(x)
    return x


def centred_ranks(x: np.ndarray) -> np.ndarray:
    """Ranks scaled to [-0.5, 0.5] (OpenAI-ES's fitness shaping)."""
    ranks = np.empty(len(x))
    ranks[np.argsort(x, kind="stable")] = np.arange(len(x))
    return ranks / (len(x) - 1) - 0.5


class Adam:
    def __init__(self, n: int, lr: float, beta1: float = 0.9, beta2: float = 0.999, eps: float = 1e-8) -> None:
        self.lr, self.beta1, self.beta2, self.eps = lr, beta1, beta2, eps
        self.m, self.v, self.t = np.zeros(n), np.zeros(n), 0

    def step(self, gradient: np.ndarray) -> np.ndarray:
        """The ascent step for ``gradient``."""
        self.t += 1
        self.m = self.beta1 * self.m + (1 - self.beta1) * gradient
        self.v = self.beta2 * self.v + (1 - self.beta2) * gradient**2
        m_hat = self.m / (1 - self.beta1**self.t)
        v_hat = self.v / (1 - self.beta2**self.t)
        return self.lr * m_hat / (np.sqrt(v_hat) + self.eps)


def returns(envs, thetas: np.ndarray, hidden: List[int], seeds: List[int], hover: np.ndarray) -> np.ndarray:
    """The mean episode return of each of P policies over the same episodes
    (one per seed): Hover-v0's reward plus the precision term, summed until
    the episode ends."""
    p, e = len(thetas), len(seeds)
    obs, _ = envs.reset(seed=[s for _ in range(p) for s in seeds])
    total = np.zeros(p * e)
    alive = np.ones(p * e, dtype=bool)
    for _ in range(EPISODE_STEPS):
        out = outputs(thetas, hidden, obs.reshape(p, e, OBS)).reshape(p * e, ACTIONS)
        actions = np.clip(out + hover, -1.0, 1.0).astype(np.float32)
        obs, reward, terminated, truncated, _ = envs.step(actions)
        distance = np.linalg.norm(obs[:, 0:3].astype(np.float64), axis=1)
        total += np.where(alive, reward + PRECISION_WEIGHT * np.exp(-distance / PRECISION_SCALE), 0.0)
        alive &= ~(terminated | truncated)
        if not alive.any():
            break
    return total.reshape(p, e).mean(axis=1)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seed", type=int, default=0, help="the seed of everything random (default: %(default)s)")
    p.add_argument("--hidden", type=int, nargs="*", default=[], metavar="UNITS", help="tanh hidden layers (default: none, a linear policy)")
    p.add_argument("--generations", type=int, default=150, help="the budget, in generations (default: %(default)s)")
    p.add_argument("--population", type=int, default=32, help="perturbed policies per generation, even: antithetic pairs (default: %(default)s)")
    p.add_argument("--episodes", type=int, default=16, help="episodes per policy per generation, the same for all (default: %(default)s)")
    p.add_argument("--sigma", type=float, default=0.03, help="perturbation standard deviation (default: %(default)s)")
    p.add_argument("--lr", type=float, default=0.01, help="Adam's step (default: %(default)s)")
    p.add_argument("--weight-decay", type=float, default=0.0, help="L2 pull of the parameters per generation (default: %(default)s)")
    p.add_argument("--eval-every", type=int, default=5, help="generations between validations (default: %(default)s)")
    p.add_argument("--stop-at", type=int, default=None, metavar="COUNT", help="stop once a validation has COUNT of 100 successes (default: run the whole budget)")
    p.add_argument("--max-minutes", type=float, default=0.0, help="stop after this much wall time (0: no limit)")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("examples/hover_policy.json"), help="the policy file written (default: %(default)s)")
    a = p.parse_args()
    if a.generations <= 0 or a.episodes <= 0 or a.eval_every <= 0:
        p.error("--generations, --episodes and --eval-every must be positive")
    if a.population < 2 or a.population % 2:
        p.error(f"--population {a.population}: must be even and at least 2 (antithetic pairs)")
    if a.stop_at is not None and not 0 < a.stop_at <= EVAL_EPISODES:
        p.error(f"--stop-at {a.stop_at}: must be in 1..{EVAL_EPISODES}")
    if a.sigma <= 0 or a.lr <= 0 or a.weight_decay < 0:
        p.error("--sigma and --lr must be positive, --weight-decay >= 0")
    if any(h <= 0 for h in a.hidden):
        p.error(f"--hidden {a.hidden}: every layer needs at least one unit")
    if a.out.exists() and a.out.is_dir():
        p.error(f"--out {a.out}: is a folder; give the policy file's path")
    if a.out.parent != pathlib.Path("") and not a.out.parent.is_dir():
        p.error(f"--out {a.out}: its folder {a.out.parent} does not exist")

    env_kwargs = {"action_mode": "attitude"}
    hover = hover_action(env_kwargs)
    rng = np.random.default_rng(a.seed)
    n = size(a.hidden)
    theta = np.zeros(n)
    # Hidden layers start random (a zero layer has no gradient); the output
    # layer starts at zero, the hover action.
    if a.hidden:
        for (w, b), (out, inp) in zip(unflatten(theta, a.hidden)[:-1], shapes(a.hidden)[:-1]):
            w[...] = rng.normal(0.0, 1.0 / np.sqrt(inp), size=(out, inp))
    adam = Adam(n, a.lr)
    half = a.population // 2
    envs = gym.make_vec(ENV_ID, num_envs=a.population * a.episodes, copy=False, **env_kwargs)
    validation_seeds = [VALIDATION_SEED + k for k in range(EVAL_EPISODES)]

    layout = " -> ".join(str(s) for s in [OBS, *a.hidden, ACTIONS])
    steps_per_gen = a.population * a.episodes * EPISODE_STEPS
    print(
        f"OpenAI-ES, policy {layout} ({n} parameters), population {a.population}, {a.episodes} episodes each: "
        f"{a.population * a.episodes} sub-environments, up to {steps_per_gen:,} env steps per generation",
        flush=True,
    )
    start = time.perf_counter()
    env_steps = 0
    best: Dict[str, Any] = {"successes": -1}
    curve: List[List[Any]] = []
    generation = 0
    stopped = "budget"

    def validate(g: int) -> None:
        nonlocal best
        policy = Policy(as_layers(theta, a.hidden), hover)
        v = criterion(policy.act, env_kwargs, validation_seeds)
        median = v["median_last_second_distance_m"]
        curve.append([g, v["successes"], None if median is None else round(median, 4)])
        better = (v["successes"], -(median if median is not None else np.inf)) > (
            best["successes"], -(best.get("median_last_second_distance_m") or np.inf)
        )
        if better:
            best = {**v, "generation": g, "theta": theta.copy()}
        print(
            f"  validation at generation {g}: {v['successes']} of 100 succeed, {v['terminated']} terminated, median "
            f"last-second distance {'-' if median is None else f'{median * 100:.1f} cm'}"
            f"{' (best so far)' if better else ''}",
            flush=True,
        )

    for generation in range(1, a.generations + 1):
        seeds = [int(s) for s in rng.integers(0, VALIDATION_SEED, size=a.episodes)]
        eps = rng.standard_normal((half, n))
        thetas = np.concatenate([theta + a.sigma * eps, theta - a.sigma * eps])
        fitness = returns(envs, thetas, a.hidden, seeds, hover)
        env_steps += steps_per_gen
        ranks = centred_ranks(fitness)
        gradient = (ranks[:half] - ranks[half:]) @ eps / (a.population * a.sigma)
        theta = theta + adam.step(gradient - a.weight_decay * theta)
        elapsed = time.perf_counter() - start
        print(
            f"gen {generation:4d}  {elapsed:7.1f} s  {env_steps / 1e6:7.1f} M env steps  return mean {fitness.mean():8.1f} "
            f"max {fitness.max():8.1f}  |theta| {np.linalg.norm(theta):.3f}",
            flush=True,
        )
        if generation % a.eval_every == 0 or generation == a.generations:
            validate(generation)
            if a.stop_at is not None and best["successes"] >= a.stop_at:
                stopped = f"validation reached {best['successes']} of 100"
                break
        if a.max_minutes and elapsed > 60 * a.max_minutes:
            stopped = f"--max-minutes {a.max_minutes}"
            if not curve or curve[-1][0] != generation:
                validate(generation)
            break
    envs.close()
    train_seconds = time.perf_counter() - start

    theta = best["theta"]
    layers = as_layers(theta, a.hidden)
    policy = Policy(layers, hover)
    print(f"stopped: {stopped}; kept the policy of generation {best['generation']}; evaluating on the held-out seeds", flush=True)
    held_out = criterion(policy.act, env_kwargs, [EVAL_SEED + k for k in range(EVAL_EPISODES)])
    passed = held_out["successes"] >= PASS_COUNT
    print(
        f"hover criterion (held-out seeds {EVAL_SEED}..{EVAL_SEED + EVAL_EPISODES - 1}): {held_out['successes']} of "
        f"{EVAL_EPISODES} succeed: {'PASS' if passed else 'FAIL'}",
        flush=True,
    )

    validation = {k: best[k] for k in ("successes", "terminated", "median_last_second_distance_m", "max_last_second_distance_m")}
    doc = {
        "format": FORMAT,
        "description": "a hover policy of quadsim/Hover-v0 (attitude actions), trained with numpy only (OpenAI-ES); "
        "flown by examples/fly_hover_policy.py",
        "env": {"id": ENV_ID, "kwargs": env_kwargs, "episode_steps": EPISODE_STEPS},
        "policy": {
            "action": "clip(output(obs) + hover_action, -1, 1); output = W_L tanh(... tanh(W_1 obs + b_1) ...) + b_L",
            "observation": "the env's 22 float32 values (docs/rl.md, Observation), unscaled",
            "parameters": n,
            "layers": layers,
        },
        "training": {
            "command": shlex.join(["python3", "examples/train_hover_es.py", *sys.argv[1:]]),
            "method": "OpenAI-ES: antithetic Gaussian perturbations, centred ranks, Adam; common random starts per generation",
            "fitness": f"mean episode return: Hover-v0's reward + {PRECISION_WEIGHT} exp(-|e_p| / {PRECISION_SCALE} m) per step",
            "seed": a.seed,
            "hidden": a.hidden,
            "population": a.population,
            "episodes_per_policy": a.episodes,
            "sigma": a.sigma,
            "lr": a.lr,
            "weight_decay": a.weight_decay,
            "budget_generations": a.generations,
            "generations_run": generation,
            "stopped": stopped,
            "env_steps": env_steps,
            "seconds": round(train_seconds, 1),
            "machine": f"{platform.machine()}, {os.cpu_count()} CPUs, RAYON_NUM_THREADS={os.environ['RAYON_NUM_THREADS']}, "
            f"load average {os.getloadavg()[0]:.1f} at the end",
            "training_seeds": f"drawn from [0, {VALIDATION_SEED}) by the seeded generator",
        },
        "validation": {
            "seeds": f"{VALIDATION_SEED} + k, k < {EVAL_EPISODES}",
            "kept_generation": best["generation"],
            **validation,
            "curve": {"columns": ["generation", "successes", "median_last_second_distance_m"], "rows": curve},
        },
        "evaluation": {
            "criterion": "docs/rl.md, Hover criterion: no termination in 500 steps and mean distance < 0.1 m over the "
            "last 100 observations; hover when >= 95 of 100 succeed",
            "seeds": f"{EVAL_SEED} + k, k < {EVAL_EPISODES}",
            **held_out,
            "passed": passed,
        },
    }
    a.out.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {a.out} ({a.out.stat().st_size:,} bytes) in {train_seconds:.0f} s of training", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
