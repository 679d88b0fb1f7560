#!/usr/bin/env python3
"""Speed of quadsim's Gymnasium environments, printed figure by figure.

    .venv/bin/python scripts/bench_gym.py [--seconds 3] [--num-envs 4096]
        [--crazyflow PATH/TO/crazyflow-venv/bin/python]
        [--baseline PATH/TO/other-venv/bin/python [--rounds 7]]

1. single env ``step()`` from Python (``QuadEnv`` itself, and through
   ``gymnasium.make``'s default wrappers), rotor-speed actions;
2. the vector env (``gymnasium.make_vec``), rotor-speed actions, observations
   in numpy, returned as copies (``copy=True``, the default) and as the
   preallocated buffers (``copy=False``); the same with the steps 3 ms apart
   (the caller busy in between, as a policy's inference keeps it; step time
   only), where the pool's threads have gone to sleep between steps; and
   with attitude actions (the SMC at 1 kHz inside);
3. with ``--crazyflow``, Crazyflow's ``ReachPosEnv`` (its JAX vector env,
   attitude actions, its fitted ``so_rpy`` dynamics) stepped in that
   interpreter on the CPU with the same number of worlds, observations and
   rewards copied to numpy, and the ratios;
4. with ``--baseline``, the vector env's rotor-speed figures of this
   interpreter's quadsim and of another interpreter's (another build, e.g.
   main's, installed in a second venv), alternated ``--rounds`` times in
   fresh processes, the order flipping each round: each side's median and
   the median of the rounds' own ratios (a pair runs back to back, so a
   change of the host's speed between rounds cancels out).

Each figure is the best of three timed runs of about ``--seconds`` s. The
host may be shared: compare figures of one run, not across runs.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np


# A policy's share of a rollout between two steps, s: 4,096 observations
# through a small MLP take milliseconds on this host.
GAP = 0.003


def best_rate(fn, steps_per_call: int, seconds: float) -> float:
    """Steps per second, the best of three runs of about `seconds` s each."""
    fn()  # warm up
    t0 = time.perf_counter()
    calls = 0
    while time.perf_counter() - t0 < seconds / 10:
        fn()
        calls += 1
    per_run = max(1, int(calls * 10 / 3))
    best = 0.0
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(per_run):
            fn()
        best = max(best, per_run * steps_per_call / (time.perf_counter() - t0))
    return best


def single(seconds: float, wrapped: bool) -> float:
    import gymnasium as gym

    import quadsim  # noqa: F401
    from quadsim.gym import QuadEnv

    env = gym.make("quadsim/Hover-v0") if wrapped else QuadEnv("hover")
    env.reset(seed=0)
    action = env.unwrapped.hover_action
    step = env.step
    reset = env.reset
    chunk = 1000

    def run() -> None:
        for _ in range(chunk):
            _, _, term, trunc, _ = step(action)
            if term or trunc:
                reset()

    return best_rate(run, chunk, seconds)


def vector(seconds: float, num_envs: int, copy: bool, mode: str = "rotor") -> float:
    import gymnasium as gym

    import quadsim  # noqa: F401

    envs = gym.make_vec("quadsim/Hover-v0", num_envs=num_envs, action_mode=mode, copy=copy)
    envs.reset(seed=0)
    from quadsim.gym import QuadEnv

    actions = np.tile(QuadEnv("hover", mode).hover_action, (num_envs, 1))
    step = envs.step
    return best_rate(lambda: step(actions), num_envs, seconds)


def vector_gapped(seconds: float, num_envs: int, gap: float) -> float:
    """Rotor-speed vector env steps `gap` s apart (the caller busy between
    them, as a policy's inference keeps it), `copy=False`: env steps per
    second of step time, the gaps not counted; the median of blocks of 10
    steps over about `seconds` s."""
    import gymnasium as gym

    import quadsim  # noqa: F401
    from quadsim.gym import QuadEnv

    envs = gym.make_vec("quadsim/Hover-v0", num_envs=num_envs, copy=False)
    envs.reset(seed=0)
    actions = np.tile(QuadEnv("hover").hover_action, (num_envs, 1))
    step = envs.step
    rates = []
    start = time.perf_counter()
    while time.perf_counter() - start < seconds or len(rates) < 3:
        spent = 0.0
        for _ in range(10):
            busy = time.perf_counter()
            while time.perf_counter() - busy < gap:
                pass
            t0 = time.perf_counter()
            step(actions)
            spent += time.perf_counter() - t0
        rates.append(10 * num_envs / spent)
    return statistics.median(rates)


CRAZYFLOW = r"""
import json, sys, time
import jax
import numpy as np
from crazyflow.envs import ReachPosEnv
n, seconds = int(sys.argv[1]), float(sys.argv[2])
env = ReachPosEnv(num_envs=n, device="cpu")
out = {"jax": jax.__version__, "device": str(jax.devices()[0]), "env": "crazyflow.envs.ReachPosEnv",
       "freq": env.freq, "substeps": env.n_substeps}
env.reset(seed=0)
a = np.zeros(env.action_space.shape, dtype=np.float32)
def run():
    obs, reward, terminated, truncated, info = env.step(a)
    # Observations and rewards into numpy, as quadsim's (a device-to-host copy).
    [np.asarray(v) for v in obs.values()] + [np.asarray(reward), np.asarray(terminated), np.asarray(truncated)]
run(); run()
best = 0.0
for _ in range(3):
    t0 = time.perf_counter(); k = 0
    while time.perf_counter() - t0 < seconds / 3 or k < 3:
        run(); k += 1
    best = max(best, k * n / (time.perf_counter() - t0))
out["env_steps_per_s"] = best
print(json.dumps(out))
"""


def crazyflow(python: str, num_envs: int, seconds: float) -> dict:
    env = dict(os.environ, JAX_PLATFORMS="cpu")
    # NOTE: in a scratch folder: crazyflow's MuJoCo writes MUJOCO_LOG.TXT
    # into the working directory.
    with tempfile.TemporaryDirectory() as scratch:
        proc = subprocess.run(
            [python, "-c", CRAZYFLOW, str(num_envs), str(seconds)],
            capture_output=True, text=True, env=env, cwd=scratch,
        )
    if proc.returncode != 0:
        raise SystemExit(f"crazyflow benchmark failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def vector_figures(python: str, seconds: float, num_envs: int) -> dict:
    """The rotor-speed vector figures (copy=True, copy=False) of `python`'s
    quadsim, measured in a fresh process running this script."""
    proc = subprocess.run(
        [python, __file__, "--vector-only", "--seconds", str(seconds), "--num-envs", str(num_envs)],
        capture_output=True, text=True,
    )
    if proc.returncode != 0:
        raise SystemExit(f"{python}: vector benchmark failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def against(baseline: str, rounds: int, seconds: float, num_envs: int) -> None:
    """This interpreter's vector figures beside `baseline`'s, alternated."""
    sides = {"this": sys.executable, "baseline": baseline}
    got: dict = {side: {"copy": [], "nocopy": [], "gap": []} for side in sides}
    for r in range(rounds):
        order = ["this", "baseline"] if r % 2 == 0 else ["baseline", "this"]
        for side in order:
            f = vector_figures(sides[side], seconds, num_envs)
            for k in got[side]:
                got[side][k].append(f[k])
    print(f"against {baseline}, {rounds} rounds, load average now {os.getloadavg()[0]:.1f}:")
    gap = f"steps {GAP * 1e3:.0f} ms apart, step time only"
    for k, label in (("copy", "copy=True"), ("nocopy", "copy=False"), ("gap", gap)):
        this, base = got["this"][k], got["baseline"][k]
        ratios = sorted(t / b for t, b in zip(this, base))
        q1, med, q3 = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else (ratios[0],) * 3
        print(
            f"  vector env, {num_envs} envs, rotor speeds, {label}: this {statistics.median(this):12,.0f}, "
            f"baseline {statistics.median(base):12,.0f} env-steps/s (medians); "
            f"this / baseline per round: median {med:.2f} [{q1:.2f}, {q3:.2f}]"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=3.0, help="timing per figure, s")
    ap.add_argument("--num-envs", type=int, default=4096)
    ap.add_argument("--crazyflow", metavar="PYTHON", help="an interpreter with crazyflow installed")
    ap.add_argument("--baseline", metavar="PYTHON", help="an interpreter with another quadsim build")
    ap.add_argument("--rounds", type=int, default=7, help="alternations with --baseline")
    ap.add_argument("--vector-only", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.vector_only:
        n = args.num_envs
        out = {
            "copy": vector(args.seconds, n, copy=True),
            "nocopy": vector(args.seconds, n, copy=False),
            "gap": vector_gapped(args.seconds, n, GAP),
        }
        print(json.dumps(out))
        return
    print(f"host: {os.cpu_count()} logical cores, load average {os.getloadavg()[0]:.1f} (shared hosts vary)")
    s = single(args.seconds, wrapped=False)
    print(f"single env step (QuadEnv.step), rotor speeds:          {s:12,.0f} steps/s")
    w = single(args.seconds, wrapped=True)
    print(f"single env step (gymnasium.make, default wrappers):    {w:12,.0f} steps/s")
    n = args.num_envs
    v = vector(args.seconds, n, copy=True)
    print(f"vector env, {n} envs, rotor speeds, copy=True:       {v:12,.0f} env-steps/s")
    vb = vector(args.seconds, n, copy=False)
    print(f"vector env, {n} envs, rotor speeds, copy=False:      {vb:12,.0f} env-steps/s")
    vg = vector_gapped(args.seconds, n, GAP)
    print(f"vector env, {n} envs, rotor speeds, steps {GAP * 1e3:.0f} ms apart (step time only): {vg:12,.0f} env-steps/s")
    va = vector(args.seconds, n, copy=False, mode="attitude")
    print(f"vector env, {n} envs, attitude (SMC at 1 kHz), copy=False: {va:12,.0f} env-steps/s")
    if args.crazyflow:
        cf = crazyflow(args.crazyflow, n, args.seconds)
        rate = cf["env_steps_per_s"]
        print(
            f"crazyflow {cf['env']} (attitude actions, {cf['freq']} Hz, {cf['substeps']} sim step(s), "
            f"{cf['device']}, jax {cf['jax']}), {n} worlds: {rate:12,.0f} env-steps/s"
        )
        print(f"ratio quadsim rotor speeds (copy=True) / crazyflow:    {v / rate:12.2f}")
        print(f"ratio quadsim attitude via SMC, 10 RK4 steps / crazyflow: {va / rate:12.2f}")
    if args.baseline:
        against(args.baseline, args.rounds, args.seconds, n)


if __name__ == "__main__":
    main()
