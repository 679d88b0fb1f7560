#!/usr/bin/env python3
"""Draws the robustness maps of docs/comparison.md with quadsim.plot: the
shipped robustness sweep flown by each controller with the same seeds, its
success rate binned over plant mass and mean wind, side by side.

Usage: .venv/bin/python scripts/plot_comparison.py [--runs N] [OUT_DIR]
(default 200 runs, docs/img). Needs quadsim installed
(pip install ./crates/quad-py) and matplotlib.

The sweep is `quadsim.Sweep`, the code `quad sweep` runs (tests/python/
test_parity.py), so the maps are the runs that docs/comparison.md's
generated table counts (scripts/docs_figures.py, block `comparison`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import quadsim  # noqa: E402
from quadsim import plot  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SWEEP = ROOT / "scenarios/sweeps/robustness.toml"

# The controllers of scripts/docs_figures.py's comparison, as overrides.
CONTROLLERS = {
    "SMC, Table 2": ["controller.preset=paper"],
    "SMC, tuned": [],
    "PID (PX4-style)": ["controller.kind=pid"],
    "SE(3) (Lee et al.)": ["controller.kind=se3"],
}

# Cells: the sweep's mass range (0.65 kg ± 30 %) in four, and the mean wind
# along x (normal, σ = 2 m/s) in five, the outer two open-ended.
MASS_EDGES = np.linspace(0.455, 0.845, 5)
WIND_EDGES = np.array([-9.0, -3.0, -1.0, 1.0, 3.0, 9.0])


def maps(runs: int) -> "plt.Figure":
    fig, axes = plt.subplots(1, len(CONTROLLERS), figsize=(3.5 * len(CONTROLLERS), 3.9), sharey=True)
    for ax, (name, sets) in zip(axes, CONTROLLERS.items()):
        result = quadsim.Sweep(str(SWEEP), runs=runs, overrides=sets).run()
        plot.robustness_map(result, "vehicle.mass", "wind.mean[0]", ax=ax, bins=(MASS_EDGES, WIND_EDGES))
        ax.set_title(f"{name}: {result.success_rate:.0%} of {len(result)}")
        ax.set_ylim(WIND_EDGES[0], WIND_EDGES[-1])
        if ax is not axes[0]:
            ax.set_ylabel("")
    fig.suptitle(f"Robustness sweep ({SWEEP.relative_to(ROOT)}, {runs} runs, seed 42): success rate per cell")
    fig.tight_layout()
    return fig


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("out", nargs="?", type=Path, default=ROOT / "docs" / "img")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    path = a.out / "comparison-maps.png"
    maps(a.runs).savefig(path, dpi=110, bbox_inches="tight")
    print(path.relative_to(ROOT) if path.is_relative_to(ROOT) else path)


if __name__ == "__main__":
    main()
