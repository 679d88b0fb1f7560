"""The plots of a sweep: :func:`robustness_map` and :func:`metric_histograms`,
with the units of its columns (:func:`unit_of`)."""

from __future__ import annotations

import re
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from .style import STYLE, WIDTH, _axes, _plt, _styled


# Units of sweep columns: scenario keys by pattern (first match), metrics by
# name. Keys not listed get no unit.
_KEY_UNITS: List[Tuple[str, str]] = [
    (r"(^|\.)mass$", "kg"),
    (r"(^|\.)(rotor_)?inertia(\[\d\])?$", "kg·m²"),
    (r"(^|\.)arm_length$", "m"),
    (r"(^|\.)gravity$", "m/s²"),
    (r"^wind\.(mean|gust\[\d+\]\.peak)(\[\d\])?$", "m/s"),
    (r"^wind\.dryden\.wind_speed_20ft$", "m/s"),
    (r"^wind\.dryden\.altitude$", "m"),
    (r"^noise\.position\.(sigma|bias)(\[\d\])?$", "m"),
    (r"^noise\.velocity\.(sigma|bias)(\[\d\])?$", "m/s"),
    (r"^noise\.attitude\.(sigma|bias)(\[\d\])?$", "rad"),
    (r"^noise\.body_rate\.(sigma|bias)(\[\d\])?$", "rad/s"),
    (r"^disturbance\[\d+\]\.torque(\[\d\])?$", "N·m"),
    (r"^disturbance\[\d+\]\.force(\[\d\])?$", "N"),
    (r"\.(start|end|duration)$|^sim\.duration$", "s"),
    (r"^initial\.position(\[\d\])?$", "m"),
    (r"^initial\.velocity(\[\d\])?$", "m/s"),
    (r"^initial\.attitude(\[\d\])?$|^controller\.tilt_max$", "rad"),
    (r"^initial\.body_rates?(\[\d\])?$", "rad/s"),
    (r"^controller\.gains\.\w+\.(slope|linear)$", "1/s"),
]

_METRIC_UNITS: Dict[str, str] = {
    **{f"{a}_rmse": "m" for a in "xyz"},
    **{f"{a}_max_error": "m" for a in "xyz"},
    "position_max_error": "m",
    "max_tilt": "rad",
    **{f"{a}_settling_time": "s" for a in "xyz"},
    "chattering_u1": "N/s",
    "chattering_u2": "N·m/s",
    "chattering_u3": "N·m/s",
    "chattering_u4": "N·m/s",
    "effort_u1": "N",
    "effort_u2": "N·m",
    "effort_u3": "N·m",
    "effort_u4": "N·m",
}

#: The metrics :func:`metric_histograms` draws by default.
DEFAULT_METRICS = ("position_max_error", "x_rmse", "y_rmse", "z_rmse", "max_tilt", "chattering_u2")


def unit_of(column: str) -> str:
    """The unit of a sweep column (a scenario key or a metric), or ``""``."""
    if column in _METRIC_UNITS:
        return _METRIC_UNITS[column]
    for pattern, unit in _KEY_UNITS:
        if re.search(pattern, column):
            return unit
    return ""


def _label(column: str) -> str:
    unit = unit_of(column)
    return f"{column} [{unit}]" if unit else column


def _cells(values: np.ndarray, grid: Optional[Sequence[float]], bins: Any) -> Tuple[np.ndarray, np.ndarray]:
    """Cell edges and each run's cell index along one axis: one cell per
    grid value (edges half-way between neighbours), else ``bins`` equal bins
    (or the given edges) over the values' range."""
    finite = values[np.isfinite(values)]
    if grid is not None:
        centres = np.unique(np.asarray(grid, dtype=float))
        if len(centres) == 1:
            half = 0.5 * max(abs(centres[0]), 1.0) * 0.1
            edges = np.array([centres[0] - half, centres[0] + half])
        else:
            mid = 0.5 * (centres[1:] + centres[:-1])
            edges = np.concatenate(([2 * centres[0] - mid[0]], mid, [2 * centres[-1] - mid[-1]]))
        index = np.searchsorted(centres, values)
        index = np.clip(index, 0, len(centres) - 1)
        index = np.where(np.isfinite(values) & (centres[index] == values), index, -1)
        return edges, index
    if np.ndim(bins) == 0:
        n = int(bins)
        if n < 1:
            raise ValueError(f"bins must be at least 1, got {bins!r}")
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        if lo == hi:
            lo, hi = lo - 0.5, hi + 0.5
        edges = np.linspace(lo, hi, n + 1)
    else:
        edges = np.asarray(bins, dtype=float)
        if edges.ndim != 1 or len(edges) < 2 or np.any(np.diff(edges) <= 0):
            raise ValueError("bin edges must be an increasing sequence of at least two numbers")
    index = np.searchsorted(edges, values, side="right") - 1
    index[values == edges[-1]] = len(edges) - 2  # the last bin is closed
    index = np.where(np.isfinite(values) & (index >= 0) & (index < len(edges) - 1), index, -1)
    return edges, index


@_styled
def robustness_map(
    result: Any,
    x: str,
    y: str,
    value: str = "passed",
    ax: Any = None,
    bins: Any = 10,
    statistic: str = "mean",
    annotate: Optional[bool] = None,
    cmap: Optional[str] = None,
) -> Any:
    """A heatmap over two swept parameters (e.g. ``vehicle.mass`` x
    ``wind.mean[0]``) of the success rate (``value="passed"``) or of a metric
    (``value="position_max_error"``, its ``statistic`` per cell: ``"mean"``
    or ``"max"``, NaN runs left out).

    Grid parameters get one cell per grid value; random ones ``bins`` equal
    bins over their range (an int, an ``(nx, ny)`` pair, or bin edges). Cells
    without runs are left blank. With ``annotate`` (default: at most 12 x 12
    cells) each cell shows its value and run count. Returns the Figure.
    """
    plt = _plt()
    if statistic not in ("mean", "max"):
        raise ValueError(f"statistic must be 'mean' or 'max', got {statistic!r}")
    columns = list(getattr(result, "columns", []))
    for name in (x, y) + (() if value == "passed" else (value,)):
        if columns and name not in columns:
            raise KeyError(f"no column `{name}` in the sweep; the columns are {', '.join(columns)}")
    xv = np.asarray(result[x], dtype=float)
    yv = np.asarray(result[y], dtype=float)
    if value == "passed":
        v = np.asarray(result.passed, dtype=float)
    else:
        v = np.asarray(result[value], dtype=float)
    grids: Dict[str, Sequence[float]] = dict(getattr(result, "grids", {}) or {})
    if isinstance(bins, (tuple, list)) and len(bins) == 2 and all(np.ndim(b) == 0 for b in bins):
        bx, by = bins
    elif isinstance(bins, (tuple, list)) and len(bins) == 2 and all(np.ndim(b) == 1 for b in bins):
        bx, by = bins
    else:
        bx = by = bins
    xe, xi = _cells(xv, grids.get(x), bx)
    ye, yi = _cells(yv, grids.get(y), by)
    shape = (len(xe) - 1, len(ye) - 1)
    ok = (xi >= 0) & (yi >= 0) & np.isfinite(v)
    count = np.zeros(shape)
    np.add.at(count, (xi[ok], yi[ok]), 1.0)
    if statistic == "mean" or value == "passed":
        total = np.zeros(shape)
        np.add.at(total, (xi[ok], yi[ok]), v[ok])
        with np.errstate(invalid="ignore", divide="ignore"):
            z = np.where(count > 0, total / np.where(count > 0, count, 1.0), np.nan)
    else:
        z = np.full(shape, -np.inf)
        np.maximum.at(z, (xi[ok], yi[ok]), v[ok])
        z[count == 0] = np.nan
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.0, 4.8), layout="constrained")
    fig = ax.figure
    vmin: Optional[float] = None
    vmax: Optional[float] = None
    if value == "passed":
        label, vmin, vmax = "success rate", 0.0, 1.0
        cmap = cmap or "RdYlGn"
    else:
        label = f"{statistic} of {_label(value)}"
        cmap = cmap or "viridis"
    colormap = plt.get_cmap(cmap).with_extremes(bad="0.85")
    mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(z).T, cmap=colormap, vmin=vmin, vmax=vmax, shading="flat")
    bar = fig.colorbar(mesh, ax=ax)
    bar.set_label(label)
    if annotate is None:
        annotate = shape[0] <= 12 and shape[1] <= 12
    if annotate:
        for i in range(shape[0]):
            for j in range(shape[1]):
                if count[i, j] == 0:
                    continue
                text = f"{z[i, j]:.0%}" if value == "passed" else f"{z[i, j]:.3g}"
                # Dark text on light cells, white on dark ones (the cell's
                # luminance), the value at 9 pt and the count below it.
                r, g, b, _ = mesh.cmap(mesh.norm(z[i, j]))
                ink = "black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white"
                cx, cy = 0.5 * (xe[i] + xe[i + 1]), 0.5 * (ye[j] + ye[j + 1])
                ax.text(cx, cy, text, ha="center", va="bottom", fontsize=9.0, fontweight="bold", color=ink)
                ax.text(cx, cy, f"n={int(count[i, j])}", ha="center", va="top", fontsize=6.5, color=ink)
    for grid, axis, name in ((grids.get(x), ax.xaxis, x), (grids.get(y), ax.yaxis, y)):
        if grid is not None and len(grid) <= 15:
            axis.set_ticks(sorted(set(float(g) for g in grid)))
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(y))
    name = getattr(result, "name", "sweep")
    ax.set_title(f"{name}: {label} ({int(ok.sum())} runs)")
    return fig


@_styled
def metric_histograms(
    result: Any,
    metrics: Optional[Sequence[str]] = None,
    bins: int = 30,
    axes: Any = None,
    log: bool = False,
) -> Any:
    """Histograms of sweep metrics (default :data:`DEFAULT_METRICS`), runs
    that passed and runs that failed stacked in two colours on the same
    bins; NaN values (undefined metrics) are left out and counted in the
    title. Returns the Figure."""
    plt = _plt()
    metrics = list(metrics) if metrics is not None else [m for m in DEFAULT_METRICS if m in getattr(result, "columns", DEFAULT_METRICS)]
    if not metrics:
        raise ValueError("metric_histograms: no metrics to draw")
    n = len(metrics)
    ncols = min(n, 3)
    nrows = (n + ncols - 1) // ncols
    if axes is None:
        fig, grid = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.2 * nrows), squeeze=False)
        flat = list(np.ravel(grid))
        for a in flat[n:]:
            a.set_visible(False)
        ax = flat[:n]
    else:
        ax = list(np.ravel(axes))
        if len(ax) != n:
            raise ValueError(f"expected {n} axes, got {len(ax)}")
        fig = ax[0].figure
    passed = np.asarray(result.passed, dtype=bool)
    for a, name in zip(ax, metrics):
        v = np.asarray(result[name], dtype=float)
        finite = np.isfinite(v)
        good, bad = v[finite & passed], v[finite & ~passed]
        if finite.any():
            lo, hi = float(v[finite].min()), float(v[finite].max())
            edges = np.linspace(lo, hi, bins + 1) if hi > lo else np.array([lo - 0.5, lo + 0.5])
            a.hist([good, bad], bins=edges, stacked=True, color=["C2", "C3"], label=[f"passed ({len(good)})", f"failed ({len(bad)})"], log=log)
            a.legend(loc="best", fontsize="x-small")
        else:
            a.text(0.5, 0.5, "no values", ha="center", va="center", transform=a.transAxes)
        missing = int((~finite).sum())
        a.set_title(name + (f" ({missing} undefined)" if missing else ""), fontsize="small")
        a.set_xlabel(_label(name))
        a.set_ylabel("runs")
        a.grid(True, alpha=0.3)
    fig.suptitle(f"{getattr(result, 'name', 'sweep')}: {len(passed)} runs")
    fig.tight_layout()
    return fig
