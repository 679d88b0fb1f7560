#!/usr/bin/env python3
"""Plots the training curves written by scripts/train_hover.py (one
``seed-S.json`` per finished seed in DIR; a seed with only its printed log
``log-S.txt``, one JSON evaluation per line, is a run stopped before it
finished and is shown as such) and prints the table of docs/rl-training.md:

    python3 scripts/plot_hover.py runs/hover docs/rl-hover-ppo.png

Left: the success rate of the hover criterion (100 evaluation episodes)
against env steps; right: the median distance to the target over the last
second of the episodes that did not terminate, m (log scale).
"""

from __future__ import annotations

import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PASS_RATE = 0.95  # scripts/train_hover.py's


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    folder, png = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    runs = [json.loads(f.read_text()) for f in sorted(folder.glob("seed-*.json"))]
    done = {r["seed"] for r in runs}
    for log in sorted(folder.glob("log-*.txt")):
        seed = int(log.stem.split("-")[1])
        points = [json.loads(line) for line in log.read_text().splitlines() if line.startswith("{")]
        if seed in done or not points:
            continue
        passed = [p for p in points if p["success_rate"] >= PASS_RATE]
        runs.append(
            {
                "seed": seed,
                "action_mode": runs[0]["action_mode"] if runs else "attitude",
                "criterion": runs[0]["criterion"] if runs else {"pass_rate": PASS_RATE, "episodes": 100, "distance_m": 0.1},
                "curve": points,
                "passed": bool(passed),
                "passed_at": passed[0] if passed else None,
                "final": points[-1],
                "timesteps": points[-1]["timesteps"],
                "wall_seconds": None,
                "stopped": True,
            }
        )
    if not runs:
        print(f"{folder}: no seed-*.json", file=sys.stderr)
        return 1
    runs.sort(key=lambda r: r["seed"])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
    for r in runs:
        steps = [p["timesteps"] / 1e6 for p in r["curve"]]
        label = f"seed {r['seed']}" + (" (stopped)" if r.get("stopped") else "")
        (line,) = ax1.plot(steps, [p["success_rate"] for p in r["curve"]], marker=".", label=label)
        if r["passed_at"]:
            # The first passing evaluation (where --stop-at-pass stopped).
            ax1.plot(r["passed_at"]["timesteps"] / 1e6, r["passed_at"]["success_rate"], marker="*", ms=10, color=line.get_color())
        d = [(s, p["median_last_second_distance_m"]) for s, p in zip(steps, r["curve"]) if p["median_last_second_distance_m"]]
        ax2.plot([x for x, _ in d], [y for _, y in d], marker=".")
    c = runs[0]["criterion"]
    ax1.axhline(c["pass_rate"], color="k", ls=":", lw=1)
    ax1.set_xlabel("env steps (millions)")
    ax1.set_ylabel(f"success rate ({c['episodes']} episodes)")
    ax1.set_title("hover criterion: 5 s without termination,\nmean distance over the last 1 s < 0.1 m", fontsize=9)
    ax1.set_ylim(-0.02, 1.02)
    ax1.legend(fontsize=7, ncol=2)
    ax2.axhline(c["distance_m"], color="k", ls=":", lw=1)
    ax2.set_yscale("log")
    ax2.set_xlabel("env steps (millions)")
    ax2.set_ylabel("median distance, last second (m)")
    ax2.set_title(f"SB3 PPO, quadsim/Hover-v0, action_mode={runs[0]['action_mode']!r}", fontsize=9)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=90)
    print("| seed | reached hover | env steps to reach | training s to reach | last evaluation: success, median distance (m) | env steps run | wall s |")
    print("|---|---|---|---|---|---|---|")
    for r in runs:
        at, f = r["passed_at"], r["final"]
        reached = "yes" if r["passed"] else (f"stopped at {r['timesteps']:,}" if r.get("stopped") else f"no (budget {r['timesteps']:,})")
        wall = f"{r['wall_seconds']:.0f}" if r.get("wall_seconds") else "-"
        median = f["median_last_second_distance_m"]
        print(
            f"| {r['seed']} | {reached} | {at['timesteps'] if at else '-'} | {at['train_seconds']:.0f} |"
            if at
            else f"| {r['seed']} | {reached} | - | - |",
            f"{f['success_rate']:.2f}, {median:.3f} |" if median is not None else f"{f['success_rate']:.2f}, - |",
            f"{r['timesteps']} | {wall} |",
        )
    n = sum(r["passed"] for r in runs)
    print(f"\n{n} of {len(runs)} seeds run reached the criterion")
    return 0


if __name__ == "__main__":
    sys.exit(main())
