"""Every figure of quadsim.plot is legible, on the 55 s full mission and on
a 6 s step of the paper (Fig. 3): once drawn, no two pieces of text overlap
(titles, axis labels, tick labels, offset texts, legends, of every axes
and of the secondary degree axes), no axes is empty, and dense signals are
thinned so a figure holds a bounded number of points."""

from __future__ import annotations

import itertools
from typing import Any, List, Tuple

import numpy as np
import pytest

import quadsim
from conftest import ROOT

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import Collection  # noqa: E402
from matplotlib.text import Text  # noqa: E402

from quadsim import plot  # noqa: E402

RUNS = {
    "full-mission": ROOT / "scenarios" / "full-mission.toml",
    "fig3": ROOT / "scenarios" / "fig3-inner-loop.toml",
}


@pytest.fixture(scope="module", params=list(RUNS))
def run(request):
    return quadsim.run(RUNS[request.param])


def _all_axes(fig: Any) -> List[Any]:
    """The figure's axes and their children (the secondary degree axes)."""
    out = []
    for ax in fig.axes:
        out.append(ax)
        out.extend(getattr(ax, "child_axes", []))
    return out


def _tick_labels(axis: Any) -> List[Text]:
    """The tick labels drawn: ticks inside the view interval only."""
    lo, hi = sorted(axis.get_view_interval())
    eps = 1e-9 * max(1.0, abs(lo), abs(hi))
    out = []
    for tick in axis.get_major_ticks() + axis.get_minor_ticks():
        if lo - eps <= tick.get_loc() <= hi + eps:
            out.extend(t for t in (tick.label1, tick.label2) if t.get_visible())
    return out


def texts(fig: Any) -> List[Text]:
    """Every piece of text drawn on ``fig``."""
    found: List[Text] = []
    if fig._suptitle is not None:
        found.append(fig._suptitle)
    found.extend(fig.texts)
    for ax in _all_axes(fig):
        if not ax.get_visible():
            continue
        found.extend([ax.title, ax._left_title, ax._right_title])
        axes = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if hasattr(ax, "zaxis") else [])
        for axis in axes:
            if not axis.get_visible():
                continue
            found.append(axis.label)
            found.append(axis.get_offset_text())
            found.extend(_tick_labels(axis))
        found.extend(ax.texts)
        legend = ax.get_legend()
        if legend is not None:
            found.extend(legend.get_texts())
            found.append(legend.get_title())
    for legend in fig.legends:
        found.extend(legend.get_texts())
    unique = {id(t): t for t in found}  # the suptitle is also in fig.texts
    return [t for t in unique.values() if t.get_visible() and t.get_text().strip()]


def overlaps(fig: Any) -> List[Tuple[str, str]]:
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [(t, t.get_window_extent(renderer)) for t in texts(fig)]
    bad = []
    for (a, ba), (b, bb) in itertools.combinations(boxes, 2):
        # Overlap of more than a pixel each way: touching boxes are fine.
        w = min(ba.x1, bb.x1) - max(ba.x0, bb.x0)
        h = min(ba.y1, bb.y1) - max(ba.y0, bb.y0)
        if w > 1.0 and h > 1.0:
            bad.append((a.get_text(), b.get_text()))
    return bad


def has_data(ax: Any) -> bool:
    for line in ax.get_lines():
        x = np.asarray(line.get_xdata(), dtype=float)
        if x.size and np.isfinite(x).any():
            return True
    for c in ax.collections:
        if isinstance(c, Collection) and len(c.get_paths()) and any(len(p.vertices) for p in c.get_paths()):
            return True
    return bool(ax.images or ax.patches)


def points(fig: Any) -> int:
    n = 0
    for ax in fig.axes:
        n += sum(len(line.get_xdata()) for line in ax.get_lines())
        n += sum(sum(len(p.vertices) for p in c.get_paths()) for c in ax.collections)
    return n


@pytest.mark.parametrize("name", list(plot.FIGURES))
def test_no_text_overlaps_and_no_axes_is_empty(run, name: str):
    fig = plot.FIGURES[name](run)
    try:
        assert overlaps(fig) == [], f"{name} of {run.name}: overlapping text"
        for ax in fig.axes:
            assert has_data(ax), f"{name} of {run.name}: an empty axes ({ax.get_ylabel()!r})"
        # The title names the run.
        title = fig._suptitle.get_text() if fig._suptitle is not None else fig.axes[0].get_title()
        assert run.name in title, title
        # A 55 s run at 1 kHz is thinned: a bounded number of points.
        assert points(fig) < 20 * plot.BINS * len(fig.axes) + 10 * plot.DENSE, points(fig)
    finally:
        plt.close(fig)


def test_the_checks_catch_overlap_and_empty_axes():
    # The checks themselves: two labels drawn on top of each other and an
    # axes with nothing in it are found.
    fig, (a, b) = plt.subplots(2, 1)
    a.plot([0, 1], [0, 1])
    a.text(0.5, 0.5, "one", transform=a.transAxes)
    a.text(0.5, 0.5, "two", transform=a.transAxes)
    assert ("one", "two") in overlaps(fig)
    assert has_data(a) and not has_data(b)
    plt.close(fig)


def test_the_old_layout_is_caught(run):
    # Without constrained layout, a 3 x 2 grid of labelled panels with a
    # suptitle overlaps (the left column's tick labels and the right
    # column's y labels): the check would have failed the old figures.
    fig, ax = plt.subplots(3, 2, figsize=(5, 4))
    for a in ax.ravel():
        a.plot(run.t, run["z"] * 1e4)
        a.set_ylabel("a long label [m/s]")
    fig.suptitle("title")
    assert overlaps(fig)
    plt.close(fig)


def test_references_are_drawn_behind_the_traces(run):
    fig = plot.attitude_altitude(run)
    try:
        for ax in fig.axes:
            lines = {line.get_label(): line for line in ax.get_lines()}
            if "reference" in lines:
                trace = next(line for label, line in lines.items() if label != "reference" and not label.startswith("_"))
                assert lines["reference"].get_zorder() < trace.get_zorder()
    finally:
        plt.close(fig)


@pytest.mark.parametrize("fmt", plot.FORMATS)
def test_save_all_writes_each_format(tmp_path, fmt):
    run = quadsim.run(RUNS["fig3"])
    paths = plot.save_all(run, tmp_path, dpi=72, format=fmt)
    assert paths and all(p.endswith(f".{fmt}") for p in paths)
    for path in paths:
        head = open(path, "rb").read(8)
        assert head.startswith({"png": b"\x89PNG", "pdf": b"%PDF", "svg": b"<?xml"}[fmt]), path
