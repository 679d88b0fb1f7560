#!/usr/bin/env python3
"""Fly the trained hover policy of ``examples/hover_policy.json`` with numpy
only (no torch), on quadsim's Rust env ``quadsim/Hover-v0`` in the attitude
action mode::

    python3 examples/fly_hover_policy.py                 # writes out/hover-policy/
    python3 examples/fly_hover_policy.py --out /tmp/hp --policy my_policy.json

1. Evaluates the hover criterion of docs/rl.md ("Hover criterion") over the
   100 held-out evaluation episodes (seeds 1,000,000 + k, Hover-v0's
   randomized starts, deterministic actions): an episode succeeds if it runs
   its 5 s (500 env steps) without terminating and its mean distance to the
   target over the last second (the last 100 observations) is below 0.1 m.
   Prints the count; exits 1 if fewer than 95 of 100 succeed.
2. Flies one episode (``--seed``, default the first evaluation seed) and
   writes ``OUT/hover.mcap`` (laid out as quadsim's own ``run.mcap``: the
   vehicle's pose on /tf, the target on /reference/pose and
   /reference/path, the path flown on /path, the state, the target, the
   distance and the action on /quadsim/state; JSON messages with the
   published Foxglove schemas; open it in Foxglove) and ``OUT/hover.png``
   (position and target against time, and the distance).

The policy is the function ``policy(obs)`` below: a small network of the
observation (22 values, docs/rl.md "Observation"), whose output is taken
relative to the env's hover action, ``clip(output + hover_action, -1, 1)``
(the change of variable of docs/rl.md's ``HoverOffset``). Its weights and the
way it was trained (examples/train_hover_es.py) are in the JSON file.
Needs numpy, gymnasium and quadsim; matplotlib for the plot and mcap for the
MCAP file (``--no-outputs`` skips both).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

# Before quadsim is imported: rayon sizes its pool on first use. One thread
# is plenty for 100 episodes and leaves the other cores alone.
os.environ.setdefault("RAYON_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import quadsim  # noqa: E402,F401  (registers the ids)

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_POLICY = HERE / "hover_policy.json"
FORMAT = "quadsim-hover-policy/1"

# The hover criterion of docs/rl.md, unchanged.
ENV_ID = "quadsim/Hover-v0"
EPISODE_STEPS = 500
LAST_SECOND = 100
HOVER_DISTANCE = 0.1  # m
EVAL_SEED = 1_000_000
EVAL_EPISODES = 100
PASS_COUNT = 95


class Policy:
    """A multilayer perceptron of the observation: ``tanh`` hidden layers
    (none: a linear policy), a linear output, all in float32. ``act`` maps a
    batch of observations (n, 22) to env actions (n, 4)."""

    def __init__(self, layers: Sequence[Dict[str, Any]], hover_action: np.ndarray) -> None:
        self.weights = [np.asarray(layer["weight"], dtype=np.float32) for layer in layers]
        self.biases = [np.asarray(layer["bias"], dtype=np.float32) for layer in layers]
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            if w.ndim != 2 or b.shape != (w.shape[0],):
                raise ValueError(f"layer {i}: weight {w.shape} and bias {b.shape} do not fit (weight: outputs x inputs)")
            if i and w.shape[1] != self.weights[i - 1].shape[0]:
                raise ValueError(f"layer {i}: {w.shape[1]} inputs, but layer {i - 1} has {self.weights[i - 1].shape[0]} outputs")
        if self.weights[-1].shape[0] != 4:
            raise ValueError(f"the last layer has {self.weights[-1].shape[0]} outputs; the env takes 4 actions")
        self.hover = np.asarray(hover_action, dtype=np.float32)

    @property
    def inputs(self) -> int:
        return int(self.weights[0].shape[1])

    @property
    def parameters(self) -> int:
        return int(sum(w.size + b.size for w, b in zip(self.weights, self.biases)))

    def output(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)
        for w, b in zip(self.weights[:-1], self.biases[:-1]):
            x = np.tanh(x @ w.T + b)
        return x @ self.weights[-1].T + self.biases[-1]

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.clip(self.output(obs) + self.hover, -1.0, 1.0).astype(np.float32)


def hover_action(env_kwargs: Dict[str, Any]) -> np.ndarray:
    """The env's hover action (float32, 4): the offset of the actions."""
    env = gym.make(ENV_ID, **env_kwargs)
    try:
        return np.asarray(env.unwrapped.hover_action, dtype=np.float32)
    finally:
        env.close()


def load_policy(path: pathlib.Path) -> tuple:
    """The policy of a JSON file and the file's contents, or a clear error."""
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise SystemExit(f"--policy {path}: no such file (train one with examples/train_hover_es.py)")
    except json.JSONDecodeError as e:
        raise SystemExit(f"--policy {path}: not JSON ({e})")
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise SystemExit(f"--policy {path}: not a hover policy (expected \"format\": \"{FORMAT}\")")
    env_kwargs = dict(doc["env"]["kwargs"])
    try:
        policy = Policy(doc["policy"]["layers"], hover_action(env_kwargs))
    except (KeyError, ValueError) as e:
        raise SystemExit(f"--policy {path}: bad policy ({e})")
    return policy, doc


def criterion(
    act, env_kwargs: Dict[str, Any], seeds: Sequence[int], progress: Optional[str] = None
) -> Dict[str, Any]:
    """The hover criterion over one episode per seed: one vector env of
    ``len(seeds)`` sub-environments, sub-environment k reset with seeds[k].
    ``act`` maps the observations (n, 22) to actions (n, 4)."""
    n = len(seeds)
    envs = gym.make_vec(ENV_ID, num_envs=n, **env_kwargs)
    try:
        obs, _ = envs.reset(seed=[int(s) for s in seeds])
        ended = np.zeros(n, dtype=bool)
        distance_sum = np.zeros(n)
        last_print = time.monotonic()
        for k in range(EPISODE_STEPS):
            obs, _, terminated, _, _ = envs.step(act(obs))
            # Rows that terminated earlier have autoreset: masked by `ended`.
            if k >= EPISODE_STEPS - LAST_SECOND:
                distance_sum += np.linalg.norm(obs[:, 0:3].astype(np.float64), axis=1)
            ended |= terminated
            if progress and time.monotonic() - last_print > 5:
                print(f"{progress}: step {k + 1} of {EPISODE_STEPS}", flush=True)
                last_print = time.monotonic()
    finally:
        envs.close()
    mean_distance = distance_sum / LAST_SECOND
    success = ~ended & (mean_distance < HOVER_DISTANCE)
    alive = ~ended
    return {
        "episodes": n,
        "successes": int(success.sum()),
        "terminated": int(ended.sum()),
        "median_last_second_distance_m": float(np.median(mean_distance[alive])) if alive.any() else None,
        "max_last_second_distance_m": float(mean_distance[alive].max()) if alive.any() else None,
    }


def fly(policy: Policy, env_kwargs: Dict[str, Any], seed: int) -> Dict[str, np.ndarray]:
    """One episode of the policy from ``reset(seed=seed)``: time, position,
    rotation, target, observation and action at every env step."""
    env = gym.make(ENV_ID, max_episode_steps=EPISODE_STEPS, **env_kwargs)
    native = env.unwrapped.native
    obs, _ = env.reset(seed=seed)
    dt = env.unwrapped.dt
    log: Dict[str, List[Any]] = {k: [] for k in ("t", "position", "rotation", "target", "obs", "action")}

    def record(t: float) -> np.ndarray:
        """Logs the pose and the observation now, and the action the policy
        takes from it (held over the next env step)."""
        position, rotation, target = native.pose()
        action = policy.act(obs[None, :])[0]
        for key, value in (("t", t), ("position", position), ("rotation", rotation), ("target", target),
                           ("obs", obs), ("action", action)):
            log[key].append(value)
        return action

    action = record(0.0)
    terminated = False
    for k in range(EPISODE_STEPS):
        obs, _, terminated, truncated, _ = env.step(action)
        action = record((k + 1) * dt)
        if terminated or truncated:
            break
    env.close()
    out = {k: np.asarray(v) for k, v in log.items()}
    out["terminated"] = np.asarray(bool(terminated))
    return out


def quaternion(r: np.ndarray) -> Dict[str, float]:
    """The unit quaternion (x, y, z, w) of a rotation matrix."""
    w = np.sqrt(max(0.0, 1.0 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = np.sqrt(max(0.0, 1.0 + r[0, 0] - r[1, 1] - r[2, 2])) / 2
    y = np.sqrt(max(0.0, 1.0 - r[0, 0] + r[1, 1] - r[2, 2])) / 2
    z = np.sqrt(max(0.0, 1.0 - r[0, 0] - r[1, 1] + r[2, 2])) / 2
    x = np.copysign(x, r[2, 1] - r[1, 2])
    y = np.copysign(y, r[0, 2] - r[2, 0])
    z = np.copysign(z, r[1, 0] - r[0, 1])
    norm = np.sqrt(w * w + x * x + y * y + z * z)
    return {"x": float(x / norm), "y": float(y / norm), "z": float(z / norm), "w": float(w / norm)}


# The fields of /quadsim/state: run.csv's names where they mean the same
# (docs/outputs.md), and the policy's action and distance.
STATE_FIELDS = {
    "t": "episode time [s]",
    "x": "position x, world frame [m]",
    "y": "position y, world frame [m]",
    "z": "position z, world frame [m]",
    "vx": "velocity x, world frame [m/s]",
    "vy": "velocity y, world frame [m/s]",
    "vz": "velocity z, world frame [m/s]",
    "roll": "roll angle phi (Z-Y-X Euler) [rad]",
    "pitch": "pitch angle theta (Z-Y-X Euler) [rad]",
    "yaw": "yaw angle psi (Z-Y-X Euler) [rad]",
    "p": "body roll rate [rad/s]",
    "q": "body pitch rate [rad/s]",
    "r": "body yaw rate [rad/s]",
    "x_ref": "target x [m]",
    "y_ref": "target y [m]",
    "z_ref": "target z [m]",
    "distance": "distance to the target [m]",
    "a1": "env action 0, collective thrust, held over the next env step [1]",
    "a2": "env action 1, roll command [1]",
    "a3": "env action 2, pitch command [1]",
    "a4": "env action 3, yaw command [1]",
}


def foxglove_schemas() -> Dict[str, bytes]:
    """The published Foxglove schemas quadsim's own MCAP writer embeds
    (crates/quad-output/src/mcap/schemas/ of the checkout), byte for byte."""
    folder = HERE.parent / "crates" / "quad-output" / "src" / "mcap" / "schemas"
    names = ("foxglove.FrameTransform", "foxglove.PoseInFrame", "foxglove.PosesInFrame")
    missing = [n for n in names if not (folder / f"{n}.json").is_file()]
    if missing:
        raise SystemExit(f"the Foxglove schemas {', '.join(missing)} are not in {folder}: run this script from its checkout")
    return {n: (folder / f"{n}.json").read_bytes() for n in names}


def write_mcap(log: Dict[str, np.ndarray], path: pathlib.Path, title: str) -> None:
    """The episode as an MCAP file laid out as quadsim's own ``run.mcap``
    (docs/outputs.md; JSON messages, JSON Schemas): the vehicle's pose on
    /tf (world -> base_link), the target on /reference/pose and
    /reference/path, the path flown so far on /path (every 0.5 s and at the
    end), and one /quadsim/state message per env step. Open it in Foxglove;
    scripts/check_mcap.py checks it as it checks a run's."""
    from mcap.writer import Writer

    state_schema = {
        "description": "One env step of the hover policy's episode (examples/fly_hover_policy.py), SI units.",
        "properties": {k: {"description": d, "type": "number"} for k, d in sorted(STATE_FIELDS.items())},
        "required": sorted(STATE_FIELDS),
        "title": "quadsim.State",
        "type": "object",
    }
    schemas = {**foxglove_schemas(), "quadsim.State": json.dumps(state_schema, indent=2).encode()}
    identity = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}

    def vec(v: np.ndarray) -> Dict[str, float]:
        return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}

    with open(path, "wb") as f:
        writer = Writer(f)
        writer.start(profile="", library=f"quadsim {quadsim.__version__}, examples/fly_hover_policy.py")
        ids = {name: writer.register_schema(name, "jsonschema", data) for name, data in schemas.items()}
        channel = {
            topic: writer.register_channel(topic, "json", ids[schema])
            for topic, schema in (
                ("/tf", "foxglove.FrameTransform"),
                ("/reference/pose", "foxglove.PoseInFrame"),
                ("/reference/path", "foxglove.PosesInFrame"),
                ("/path", "foxglove.PosesInFrame"),
                ("/quadsim/state", "quadsim.State"),
            )
        }
        writer.add_metadata("hover-policy", {"title": title})

        def put(topic: str, ns: int, message: dict) -> None:
            writer.add_message(channel[topic], log_time=ns, publish_time=ns, data=json.dumps(message).encode())

        target = {"position": vec(log["target"][0]), "orientation": identity}
        put("/reference/path", 0, {"timestamp": {"sec": 0, "nsec": 0}, "frame_id": "world", "poses": [target]})
        flown: List[dict] = []
        n = len(log["t"])
        for i, t in enumerate(log["t"]):
            ns = int(round(t * 1e9))
            stamp = {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}
            r = log["rotation"][i]
            pose = {"position": vec(log["position"][i]), "orientation": quaternion(r)}
            put("/tf", ns, {"timestamp": stamp, "parent_frame_id": "world", "child_frame_id": "base_link",
                            "translation": pose["position"], "rotation": pose["orientation"]})
            put("/reference/pose", ns, {"timestamp": stamp, "frame_id": "world",
                                        "pose": {"position": vec(log["target"][i]), "orientation": identity}})
            flown.append(pose)
            if i % 50 == 49 or i == n - 1:
                put("/path", ns, {"timestamp": stamp, "frame_id": "world", "poses": flown})
            obs = log["obs"][i].astype(np.float64)
            velocity = obs[3:6]  # the hover target does not move: e_v is the velocity
            state = {
                "t": float(t), **dict(zip(("x", "y", "z"), map(float, log["position"][i]))),
                **dict(zip(("vx", "vy", "vz"), map(float, velocity))),
                "roll": float(np.arctan2(r[2, 1], r[2, 2])),
                "pitch": float(-np.arcsin(np.clip(r[2, 0], -1.0, 1.0))),
                "yaw": float(np.arctan2(r[1, 0], r[0, 0])),
                **dict(zip(("p", "q", "r"), map(float, obs[15:18]))),
                **dict(zip(("x_ref", "y_ref", "z_ref"), map(float, log["target"][i]))),
                "distance": float(np.linalg.norm(log["position"][i] - log["target"][i])),
                **dict(zip(("a1", "a2", "a3", "a4"), map(float, log["action"][i]))),
            }
            put("/quadsim/state", ns, state)
        writer.finish()


def write_plot(log: Dict[str, np.ndarray], path: pathlib.Path, title: str) -> None:
    """Position and target against time (x, y, z), and the distance."""
    import matplotlib

    if "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, p, target = log["t"], log["position"], log["target"]
    distance = np.linalg.norm(p - target, axis=1)
    fig, axes = plt.subplots(4, 1, figsize=(7, 6.5), sharex=True, constrained_layout=True)
    for i, (ax, name) in enumerate(zip(axes, "xyz")):
        ax.plot(t, target[:, i], "--", color="0.5", label="target")
        ax.plot(t, p[:, i], color=f"C{i}", label=name)
        ax.set_ylabel(f"{name} (m)")
        ax.legend(loc="best", fontsize=8)
    axes[3].semilogy(t, np.maximum(distance, 1e-4), color="k")
    axes[3].axhline(HOVER_DISTANCE, ls=":", color="tab:red", label=f"{HOVER_DISTANCE} m (the criterion, last second)")
    axes[3].axvspan(t[-1] - LAST_SECOND * (t[1] - t[0]), t[-1], color="tab:red", alpha=0.08)
    axes[3].set_ylabel("distance (m)")
    axes[3].set_xlabel("time (s)")
    axes[3].legend(loc="upper right", fontsize=8)
    axes[0].set_title(title, fontsize=9)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy", type=pathlib.Path, default=DEFAULT_POLICY, help="the policy file (default: examples/hover_policy.json)")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/hover-policy"), help="output folder, made if missing (default: out/hover-policy, relative to the current folder)")
    p.add_argument("--seed", type=int, default=EVAL_SEED, help="seed of the episode flown and written (default: %(default)s, the first evaluation seed)")
    p.add_argument("--episodes", type=int, default=EVAL_EPISODES, help="evaluation episodes (default: %(default)s; the criterion is stated for 100)")
    p.add_argument("--no-outputs", action="store_true", help="evaluate only: no MCAP, no plot")
    a = p.parse_args(argv)
    if a.episodes <= 0:
        p.error(f"--episodes {a.episodes}: must be positive")
    if not 0 <= a.seed < 2**63:
        p.error(f"--seed {a.seed}: must be in [0, 2^63)")
    if a.out.exists() and not a.out.is_dir():
        p.error(f"--out {a.out}: exists and is not a folder")

    start = time.perf_counter()
    policy, doc = load_policy(a.policy)
    env_kwargs = dict(doc["env"]["kwargs"])
    layout = " -> ".join(str(n) for n in [policy.inputs, *[w.shape[0] for w in policy.weights]])
    print(f"policy {a.policy.name}: {layout} ({policy.parameters} parameters), env {ENV_ID} {env_kwargs}", flush=True)

    seeds = [EVAL_SEED + k for k in range(a.episodes)]
    result = criterion(policy.act, env_kwargs, seeds, progress="evaluating")
    needed = int(np.ceil(PASS_COUNT / EVAL_EPISODES * a.episodes))
    passed = result["successes"] >= needed
    median = result["median_last_second_distance_m"]
    print(
        f"hover criterion: {result['successes']} of {a.episodes} episodes succeed "
        f"(seeds {seeds[0]}..{seeds[-1]}; {result['terminated']} terminated; median last-second distance "
        f"{'-' if median is None else f'{median * 100:.1f} cm'}): {'PASS' if passed else 'FAIL'} (needs {needed})",
        flush=True,
    )

    if not a.no_outputs:
        a.out.mkdir(parents=True, exist_ok=True)
        log = fly(policy, env_kwargs, a.seed)
        distance = np.linalg.norm(log["obs"][:, 0:3], axis=1)
        last = distance[-LAST_SECOND:].mean()
        title = (f"learned hover policy ({policy.parameters} parameters, flown with numpy), {ENV_ID}, seed {a.seed}\n"
                 f"{'terminated' if log['terminated'] else f'mean distance over the last second {last * 100:.1f} cm'}")
        write_mcap(log, a.out / "hover.mcap", title)
        write_plot(log, a.out / "hover.png", title)
        print(f"episode seed {a.seed}: start {distance[0]:.2f} m from the target, "
              f"last-second mean distance {last * 100:.1f} cm; wrote {a.out / 'hover.mcap'} and {a.out / 'hover.png'}", flush=True)
    print(f"done in {time.perf_counter() - start:.1f} s", flush=True)
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
