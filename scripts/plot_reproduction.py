#!/usr/bin/env python3
"""Draws the figures of docs/reproduction.md and docs/plots.md with
quadsim.plot: the paper's Figs. 3-6 rerun with Table 2's gains and with the
tuned preset, undisturbed against disturbed; and the figures of single runs
(the full mission, Figs. 3-6 with the scenarios' own settings) as
`runs/<scenario>-<figure>.png`.

Usage: .venv/bin/python scripts/plot_reproduction.py [OUT_DIR]   (default docs/img)
Needs quadsim installed (pip install ./crates/quad-py) and matplotlib.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import quadsim  # noqa: E402
from quadsim import plot  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def run(name: str, preset: str):
    return quadsim.run(ROOT / "scenarios" / f"{name}.toml", overrides={"controller.preset": preset})


#: The figures of single runs shown in docs/plots.md, by scenario.
RUN_FIGURES = {
    "full-mission": list(plot.FIGURES),
    "fig3-inner-loop": ["attitude_altitude", "sliding"],
    "fig4-inner-loop-disturbed": ["attitude_altitude", "sliding"],
    "fig5-outer-loop": ["position", "attitude_altitude"],
    "fig6-outer-loop-disturbed": ["position", "attitude_altitude"],
}

#: Resolution of the pages' images, dots per inch (the figures are 7 in wide;
#: `python -m quadsim plot` writes 300 dpi, or PDF/SVG, for print).
DOCS_DPI = 110


def runs(out: Path) -> list:
    """The figures of single runs, `out/runs/<scenario>-<figure>.png`."""
    folder = out / "runs"
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for scenario, figures in RUN_FIGURES.items():
        result = quadsim.run(ROOT / "scenarios" / f"{scenario}.toml")
        for name in figures:
            fig = plot.FIGURES[name](result)
            path = folder / f"{scenario}-{name}.png"
            fig.savefig(path, dpi=DOCS_DPI)
            plt.close(fig)
            written.append(path)
    return written


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "img"
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for preset in ("paper", "tuned"):
        inner = [run("fig3-inner-loop", preset), run("fig4-inner-loop-disturbed", preset)]
        fig = plot.compare(inner, ["Fig. 3: undisturbed", "Fig. 4: wind, mismatch, noise"], channels=("roll", "pitch", "yaw", "z"))
        fig.suptitle(f"Inner loops, {'Table 2' if preset == 'paper' else 'tuned'} gains")
        path = out / f"inner-loop-{preset}.png"
        fig.savefig(path, dpi=90, bbox_inches="tight")
        written.append(path)
        outer = [run("fig5-outer-loop", preset), run("fig6-outer-loop-disturbed", preset)]
        fig = plot.compare(outer, ["Fig. 5: undisturbed", "Fig. 6: wind, mismatch, noise"], channels=("x", "y", "z"))
        fig.suptitle(f"Outer loop, {'Table 2' if preset == 'paper' else 'tuned'} gains")
        path = out / f"outer-loop-{preset}.png"
        fig.savefig(path, dpi=90, bbox_inches="tight")
        written.append(path)
    mission = quadsim.run(ROOT / "scenarios" / "full-mission.toml")
    fig = plot.path3d(mission)
    path = out / "full-mission-path.png"
    fig.savefig(path, dpi=90, bbox_inches="tight")
    written.append(path)
    fig = plot.sliding(run("fig4-inner-loop-disturbed", "tuned"))
    path = out / "sliding-fig4-tuned.png"
    fig.savefig(path, dpi=90, bbox_inches="tight")
    written.append(path)
    written += runs(out)
    for p in written:
        print(p.relative_to(ROOT) if p.is_relative_to(ROOT) else p)


if __name__ == "__main__":
    main()
