"""Plots of a run (matplotlib): the paper's Figs. 3-6 and more; and of a
sweep: :func:`robustness_map` and :func:`metric_histograms`.

Every run plot takes a ``quadsim.Result`` or a log read back with
:func:`load` (anything with ``obj["channel"]`` and ``obj.t``), draws on the
given ``ax``/``axes`` or on a new figure, and returns the Figure. The
figures share one house style (:data:`STYLE`: 8 pt text on a 7 in page
width, constrained layout, titles naming the run). References are dashed
and drawn behind the traces; every axis has its unit (angles in rad, with
degrees on the right). Signals longer than :data:`DENSE` samples (a 55 s
mission at 1 kHz) are drawn as min/max envelopes with their bin means, so
chattering commands and sliding variables stay legible.
The sweep plots take a ``quadsim.SweepResult`` (anything with
``obj["column"]`` and ``obj.passed``).

``python -m quadsim plot run.csv --out DIR [--format png|pdf|svg]`` writes
every figure (PNG at 300 dpi by default, or vector PDF/SVG).
"""

from __future__ import annotations

import csv as _csv
import json
import os
import re
import warnings
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

__all__ = [
    "DPI",
    "FORMATS",
    "STYLE",
    "Log",
    "attitude_altitude",
    "compare",
    "inputs",
    "load",
    "metric_histograms",
    "path3d",
    "position",
    "robustness_map",
    "rotor_speeds",
    "save_all",
    "sliding",
]

PathLike = Union[str, "os.PathLike[str]"]


class Log:
    """A run's channels read back from a CSV or MCAP file."""

    def __init__(self, columns: Dict[str, np.ndarray], name: str = "run") -> None:
        self.columns = list(columns)
        self._data = columns
        self.name = name

    @property
    def t(self) -> np.ndarray:
        return self._data["t"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self._data[name]

    def __contains__(self, name: str) -> bool:
        return name in self._data

    def __len__(self) -> int:
        return len(self.t)


def load(path: PathLike) -> Log:
    """Reads a ``run.csv`` (header = channel names) or a ``run.mcap`` (its
    ``/quadsim/state`` JSON messages; needs the ``mcap`` package)."""
    path = os.fspath(path)
    name = os.path.basename(os.path.dirname(os.path.abspath(path))) or "run"
    if path.endswith(".mcap"):
        try:
            from mcap.reader import make_reader
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("reading .mcap files needs the mcap package (pip install mcap)") from e
        rows: List[Dict[str, Any]] = []
        with open(path, "rb") as f:
            for _schema, _channel, message in make_reader(f).iter_messages(topics=["/quadsim/state"]):
                rows.append(json.loads(message.data))
        if not rows:
            raise ValueError(f"{path}: no /quadsim/state messages")
        keys = list(rows[0])
        cols = {k: np.array([np.nan if r[k] is None else r[k] for r in rows], dtype=float) for k in keys}
        return Log(cols, name)
    with open(path, newline="") as f:
        header = next(_csv.reader(f))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return Log({k: data[:, i] for i, k in enumerate(header)}, name)


def _plt() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("quadsim.plot needs matplotlib (pip install matplotlib)") from e
    return plt


#: The house style (matplotlib rcParams), applied while a figure is drawn:
#: 8 pt text and 1 pt lines on a 7 in (double-column) page width, no offset
#: or exponent labels for ordinary magnitudes, TrueType fonts in PDF and text
#: as text in SVG (so a journal's typesetter can edit them).
STYLE: Dict[str, Any] = {
    "font.size": 8.0,
    "axes.titlesize": 9.0,
    "axes.labelsize": 8.0,
    "figure.titlesize": 10.0,
    "legend.fontsize": 7.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "lines.linewidth": 1.0,
    "axes.linewidth": 0.6,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.5,
    "axes.grid": True,
    "axes.formatter.useoffset": False,
    "axes.formatter.limits": (-4, 5),
    "legend.framealpha": 0.85,
    "legend.borderaxespad": 0.3,
    "savefig.dpi": 300,
    "pdf.fonttype": 42,
    "ps.fonttype": 42,
    "svg.fonttype": "none",
}

#: Default raster resolution of :func:`save_all`, dots per inch.
DPI = 300
#: Page width of the figures, in (a journal's double column).
WIDTH = 7.0
#: Above this many samples a trace is drawn as an envelope (see :func:`_trace`).
DENSE = 2000
#: Number of time bins of an envelope: about one per 0.4 mm of a 7 in
#: panel, so the mean line is smooth and the band shows the spread.
BINS = 400

# Colours: measured traces, commands, the reference (drawn behind).
_TRACE = "C0"
_COMMAND = "C1"
_REFERENCE = "0.3"


def _styled(draw: Any) -> Any:
    """Runs a plotting function under :data:`STYLE`."""

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with _plt().rc_context(STYLE):
            return draw(*args, **kwargs)

    wrapper.__name__ = draw.__name__
    wrapper.__qualname__ = draw.__qualname__
    wrapper.__doc__ = draw.__doc__
    return wrapper


def _axes(axes: Any, n: int, nrows: int, ncols: int, figsize: Sequence[float]) -> Any:
    plt = _plt()
    if axes is None:
        fig, axes = plt.subplots(nrows, ncols, figsize=figsize, sharex=True, squeeze=False, layout="constrained")
        return fig, list(np.ravel(axes))
    flat = list(np.ravel(axes))
    if len(flat) != n:
        raise ValueError(f"expected {n} axes, got {len(flat)}")
    return flat[0].figure, flat


def _name(result: Any) -> str:
    return str(getattr(result, "name", "") or "run")


def _title(fig: Any, result: Any, what: str) -> None:
    fig.suptitle(f"{_name(result)}: {what}")


def _degrees(ax: Any) -> None:
    sec = ax.secondary_yaxis("right", functions=(np.degrees, np.radians))
    sec.set_ylabel("[deg]")


def _bins(t: np.ndarray, y: np.ndarray, bins: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per time bin of ``len(t) // bins`` samples (the last bin takes the
    rest): the bin's mid time, the minimum, the mean and the maximum of the
    finite ``y``."""
    n = len(t)
    k = max(1, n // bins)
    edges = np.arange(0, n, k)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # an all-NaN bin stays NaN
        lo = np.fmin.reduceat(y, edges)
        hi = np.fmax.reduceat(y, edges)
        finite = np.isfinite(y)
        count = np.add.reduceat(finite.astype(float), edges)
        total = np.add.reduceat(np.where(finite, y, 0.0), edges)
        mean = np.where(count > 0, total / np.maximum(count, 1.0), np.nan)
    ends = np.r_[edges[1:], n] - 1
    mid = 0.5 * (t[edges] + t[ends])
    return mid, lo, mean, hi


def _trace(ax: Any, t: np.ndarray, y: np.ndarray, label: Optional[str], color: str, zorder: float = 2.0, **kw: Any) -> None:
    """A measured or commanded signal. Up to :data:`DENSE` samples it is
    one line; above, it is drawn as its min/max envelope per time bin (a
    light band: the full range a chattering signal sweeps) and the bin
    means (a line: its trend), so a 55 s run at 1 kHz stays legible."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(t) <= DENSE:
        ax.plot(t, y, label=label, color=color, zorder=zorder, **kw)
        return
    mid, lo, mean, hi = _bins(t, y, BINS)
    band_alpha = 0.25 * kw.get("alpha", 1.0)
    ax.fill_between(mid, lo, hi, color=color, alpha=band_alpha, linewidth=0, zorder=zorder - 0.1)
    ax.plot(mid, mean, label=label, color=color, zorder=zorder, **kw)


def _reference(ax: Any, t: np.ndarray, y: np.ndarray, label: str = "reference", color: str = _REFERENCE) -> None:
    """A reference, dashed and behind the traces. A dense one is thinned to
    each time bin's minimum and maximum in time order, which draws the same
    line (steps stay steps)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(t) > DENSE:
        n = len(t)
        k = max(1, n // BINS)
        keep = {0, n - 1}
        for start in range(0, n, k):
            seg = y[start : start + k]
            if np.isfinite(seg).any():
                keep.add(start + int(np.nanargmin(seg)))
                keep.add(start + int(np.nanargmax(seg)))
        # The samples either side of a jump, so a step is drawn vertical.
        jumps = np.flatnonzero(np.abs(np.diff(y)) > 0)
        if len(jumps) <= 4 * BINS:
            keep.update(jumps.tolist())
            keep.update((jumps + 1).tolist())
        idx = np.array(sorted(keep))
        t, y = t[idx], y[idx]
    ax.plot(t, y, linestyle=(0, (4, 2)), linewidth=0.9, color=color, label=label, zorder=1.5)


def _finish(ax: Any, ylabel: str, span: float = 0.0) -> None:
    """Labels an axis; a trace flatter than ``span`` (in its unit) is shown
    on at least that span, centred, so noise of 1e-6 rad does not fill a
    panel."""
    ax.set_ylabel(ylabel)
    if span > 0:
        lo, hi = ax.get_ylim()
        if hi - lo < span:
            c = 0.5 * (lo + hi)
            ax.set_ylim(c - 0.5 * span, c + 0.5 * span)
    ax.legend(loc="best")


def _track(ax: Any, run: Any, name: str, label: str, unit: str, angle: bool = False) -> None:
    _trace(ax, run.t, run[name], label, _TRACE)
    ref = f"{name}_ref"
    if ref in run:
        _reference(ax, run.t, run[ref])
    _finish(ax, f"{label} [{unit}]", span=0.02 if angle else 0.05)
    if angle:
        _degrees(ax)


@_styled
def attitude_altitude(result: Any, axes: Any = None) -> Any:
    """Roll, pitch, yaw and altitude with their references (Figs. 3, 4)."""
    fig, ax = _axes(axes, 4, 4, 1, (WIDTH, 7.0))
    _track(ax[0], result, "roll", "roll φ", "rad", angle=True)
    _track(ax[1], result, "pitch", "pitch θ", "rad", angle=True)
    _track(ax[2], result, "yaw", "yaw ψ", "rad", angle=True)
    _track(ax[3], result, "z", "altitude z", "m")
    ax[3].set_xlabel("time [s]")
    _title(fig, result, "attitude and altitude")
    return fig


@_styled
def position(result: Any, axes: Any = None) -> Any:
    """x and y with their references (Figs. 5, 6)."""
    fig, ax = _axes(axes, 2, 2, 1, (WIDTH, 4.0))
    _track(ax[0], result, "x", "x", "m")
    _track(ax[1], result, "y", "y", "m")
    ax[1].set_xlabel("time [s]")
    _title(fig, result, "position")
    return fig


def _thin(n: int, most: int = 2 * BINS) -> slice:
    return slice(None, None, max(1, n // most))


@_styled
def path3d(result: Any, ax: Any = None) -> Any:
    """The flown path and the reference path in 3-D."""
    plt = _plt()
    if ax is None:
        fig = plt.figure(figsize=(5.0, 4.5), layout="constrained")
        ax = fig.add_subplot(projection="3d", computed_zorder=False)
    fig = ax.figure
    s = _thin(len(result["x"]))
    ax.plot(result["x_ref"][s], result["y_ref"][s], result["z_ref"][s], linestyle=(0, (4, 2)), label="reference", color=_REFERENCE, zorder=1)
    ax.plot(result["x"][s], result["y"][s], result["z"][s], label="path", color=_TRACE, zorder=2)
    ax.scatter([result["x"][0]], [result["y"][0]], [result["z"][0]], color="C2", label="start", zorder=3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left")
    ax.set_title(f"{_name(result)}: path")
    return fig


@_styled
def inputs(result: Any, axes: Any = None) -> Any:
    """The inputs u1 (thrust) and u2..u4 (torques)."""
    fig, ax = _axes(axes, 4, 4, 1, (WIDTH, 7.0))
    labels = [("u1", "u1 thrust", "N"), ("u2", "u2 roll torque", "N·m"), ("u3", "u3 pitch torque", "N·m"), ("u4", "u4 yaw torque", "N·m")]
    for a, (name, label, unit) in zip(ax, labels):
        _trace(a, result.t, result[name], label, _TRACE)
        _finish(a, f"{name} [{unit}]")
    ax[3].set_xlabel("time [s]")
    _title(fig, result, "control inputs")
    return fig


@_styled
def rotor_speeds(result: Any, axes: Any = None, ax: Any = None) -> Any:
    """Rotor speeds ω1..ω4, one panel each, with their commands behind them
    (``ax=``: all four in one axes)."""
    plt = _plt()
    if ax is None and axes is not None and len(np.ravel(axes)) == 1:
        ax = np.ravel(axes)[0]  # one axes given positionally, as before
    if ax is not None:
        for i in range(1, 5):
            _trace(ax, result.t, result[f"w{i}_cmd"], None, f"C{i - 1}", zorder=1.5, alpha=0.5)
            _trace(ax, result.t, result[f"w{i}"], f"ω{i}", f"C{i - 1}")
        ax.set_xlabel("time [s]")
        _finish(ax, "rotor speed [rad/s]")
        ax.set_title(f"{_name(result)}: rotor speeds")
        return ax.figure
    if axes is None:
        fig, grid = plt.subplots(2, 2, figsize=(WIDTH, 4.5), sharex=True, sharey=True, layout="constrained")
        axes = list(np.ravel(grid))
    fig, ax4 = _axes(axes, 4, 2, 2, ())
    for i, a in enumerate(ax4, start=1):
        _trace(a, result.t, result[f"w{i}_cmd"], "command", _COMMAND, zorder=1.5)
        _trace(a, result.t, result[f"w{i}"], "rotor speed", _TRACE)
        _finish(a, f"ω{i} [rad/s]")
    for a in ax4[2:]:
        a.set_xlabel("time [s]")
    _title(fig, result, "rotor speeds and commands")
    return fig


@_styled
def sliding(result: Any, axes: Any = None) -> Any:
    """The six sliding variables."""
    fig, ax = _axes(axes, 6, 3, 2, (WIDTH, 6.0))
    names = [("s_roll", "rad/s"), ("s_pitch", "rad/s"), ("s_yaw", "rad/s"), ("s_z", "m/s"), ("s_x", "m/s"), ("s_y", "m/s")]
    for a, (name, unit) in zip(ax, names):
        a.axhline(0.0, color="k", lw=0.5, zorder=1)
        _trace(a, result.t, result[name], name, _TRACE)
        _finish(a, f"{name} [{unit}]")
    for a in ax[-2:]:
        a.set_xlabel("time [s]")
    _title(fig, result, "sliding variables")
    return fig


_UNITS = {"x": "m", "y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}


@_styled
def compare(
    results: Sequence[Any],
    labels: Optional[Sequence[str]] = None,
    channels: Iterable[str] = ("x", "y", "z", "roll", "pitch", "yaw"),
    axes: Any = None,
) -> Any:
    """Overlays several runs (e.g. undisturbed and disturbed), channel by
    channel; the first run's reference is dashed, behind them."""
    channels = list(channels)
    labels = list(labels) if labels is not None else [getattr(r, "name", f"run {i}") for i, r in enumerate(results)]
    if len(labels) != len(results):
        raise ValueError("compare: as many labels as results are needed")
    fig, ax = _axes(axes, len(channels), len(channels), 1, (WIDTH, 1.6 * len(channels) + 0.6))
    for a, name in zip(ax, channels):
        for i, (run, label) in enumerate(zip(results, labels)):
            _trace(a, run.t, run[name], label, f"C{i}")
        ref = f"{name}_ref"
        if ref in results[0]:
            _reference(a, results[0].t, results[0][ref])
        unit = _UNITS.get(name, "")
        _finish(a, f"{name} [{unit}]" if unit else name)
        if unit == "rad":
            _degrees(a)
    ax[-1].set_xlabel("time [s]")
    return fig


FIGURES = {
    "attitude_altitude": attitude_altitude,
    "position": position,
    "path3d": path3d,
    "inputs": inputs,
    "rotor_speeds": rotor_speeds,
    "sliding": sliding,
}

#: The file formats :func:`save_all` writes: raster PNG, vector PDF and SVG.
FORMATS = ("png", "pdf", "svg")


def save_all(result: Any, out_dir: PathLike, dpi: int = DPI, format: str = "png") -> List[str]:
    """Writes every figure of ``result`` as ``out_dir/<figure>.<format>``
    (``"png"`` at ``dpi``, or vector ``"pdf"`` or ``"svg"``); returns the
    paths.

    A figure whose channels the log lacks (a run written with a subset of
    ``output.channels``, or the ``sliding`` figure of a PID or SE(3) run,
    which logs its own telemetry instead of the SMC's sliding variables) is
    skipped with a warning naming the missing channel; ``ValueError`` if no
    figure can be drawn."""
    if format not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, got {format!r}")
    plt = _plt()
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for name, make in FIGURES.items():
        try:
            fig = make(result)
        except KeyError as e:
            plt.close("all")
            warnings.warn(f"figure `{name}` skipped: the log has no channel {e}", stacklevel=2)
            continue
        path = os.path.join(os.fspath(out_dir), f"{name}.{format}")
        with plt.rc_context(STYLE):
            fig.savefig(path, dpi=dpi, format=format)
        plt.close(fig)
        paths.append(path)
    if not paths:
        raise ValueError("no figure can be drawn: the log lacks the channels of every figure")
    return paths


# --- sweeps ------------------------------------------------------------------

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
                ax.text(
                    0.5 * (xe[i] + xe[i + 1]), 0.5 * (ye[j] + ye[j + 1]), f"{text}\nn={int(count[i, j])}",
                    ha="center", va="center", fontsize="x-small",
                )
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
