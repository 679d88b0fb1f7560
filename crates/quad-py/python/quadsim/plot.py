"""Plots of a run (matplotlib): the paper's Figs. 3-6 and more.

Every function takes a ``quadsim.Result`` or a log read back with
:func:`load` (anything with ``obj["channel"]`` and ``obj.t``), draws on the
given ``ax``/``axes`` or on a new figure, and returns the Figure. References
are dashed; every axis has its unit (angles in rad, with degrees on the right).

``python -m quadsim plot run.csv --out DIR`` writes every figure as a PNG.
"""

from __future__ import annotations

import csv as _csv
import json
import os
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

__all__ = [
    "Log",
    "attitude_altitude",
    "compare",
    "inputs",
    "load",
    "path3d",
    "position",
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


def _axes(axes: Any, n: int, nrows: int, ncols: int, figsize: Sequence[float]) -> Any:
    plt = _plt()
    if axes is None:
        fig, axes = plt.subplots(nrows, ncols, figsize=figsize, sharex=True, squeeze=False)
        return fig, list(np.ravel(axes))
    flat = list(np.ravel(axes))
    if len(flat) != n:
        raise ValueError(f"expected {n} axes, got {len(flat)}")
    return flat[0].figure, flat


def _degrees(ax: Any) -> None:
    sec = ax.secondary_yaxis("right", functions=(np.degrees, np.radians))
    sec.set_ylabel("deg")


def _track(ax: Any, run: Any, name: str, label: str, unit: str, angle: bool = False) -> None:
    ax.plot(run.t, run[name], label=label, color="C0")
    ref = f"{name}_ref"
    if ref in run:
        ax.plot(run.t, run[ref], "--", label=f"{label} reference", color="C1")
    ax.set_ylabel(f"{label} [{unit}]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    if angle:
        _degrees(ax)


def attitude_altitude(result: Any, axes: Any = None) -> Any:
    """Roll, pitch, yaw and altitude with their references (Figs. 3, 4)."""
    fig, ax = _axes(axes, 4, 4, 1, (8, 9))
    _track(ax[0], result, "roll", "roll φ", "rad", angle=True)
    _track(ax[1], result, "pitch", "pitch θ", "rad", angle=True)
    _track(ax[2], result, "yaw", "yaw ψ", "rad", angle=True)
    _track(ax[3], result, "z", "altitude z", "m")
    ax[3].set_xlabel("time [s]")
    fig.suptitle("Attitude and altitude")
    return fig


def position(result: Any, axes: Any = None) -> Any:
    """x and y with their references (Figs. 5, 6)."""
    fig, ax = _axes(axes, 2, 2, 1, (8, 6))
    _track(ax[0], result, "x", "x", "m")
    _track(ax[1], result, "y", "y", "m")
    ax[1].set_xlabel("time [s]")
    fig.suptitle("Position")
    return fig


def path3d(result: Any, ax: Any = None) -> Any:
    """The flown path and the reference path in 3-D."""
    plt = _plt()
    if ax is None:
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
    fig = ax.figure
    ax.plot(result["x"], result["y"], result["z"], label="path", color="C0")
    ax.plot(result["x_ref"], result["y_ref"], result["z_ref"], "--", label="reference", color="C1")
    ax.scatter([result["x"][0]], [result["y"][0]], [result["z"][0]], color="C2", label="start")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="best", fontsize="small")
    ax.set_title("Path")
    return fig


def inputs(result: Any, axes: Any = None) -> Any:
    """The inputs u1 (thrust) and u2..u4 (torques)."""
    fig, ax = _axes(axes, 4, 4, 1, (8, 9))
    labels = [("u1", "u1 thrust", "N"), ("u2", "u2 roll torque", "N·m"), ("u3", "u3 pitch torque", "N·m"), ("u4", "u4 yaw torque", "N·m")]
    for a, (name, label, unit) in zip(ax, labels):
        a.plot(result.t, result[name], label=label, color="C0")
        a.set_ylabel(f"{name} [{unit}]")
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize="small")
    ax[3].set_xlabel("time [s]")
    fig.suptitle("Control inputs")
    return fig


def rotor_speeds(result: Any, ax: Any = None) -> Any:
    """Rotor speeds w1..w4 and their commands (dashed)."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 4))
    fig = ax.figure
    for i in range(1, 5):
        ax.plot(result.t, result[f"w{i}"], label=f"ω{i}", color=f"C{i - 1}")
        ax.plot(result.t, result[f"w{i}_cmd"], "--", label=f"ω{i} command", color=f"C{i - 1}", alpha=0.6)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("rotor speed [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small", ncol=2)
    ax.set_title("Rotor speeds")
    return fig


def sliding(result: Any, axes: Any = None) -> Any:
    """The six sliding variables."""
    fig, ax = _axes(axes, 6, 3, 2, (10, 8))
    names = [("s_roll", "rad/s"), ("s_pitch", "rad/s"), ("s_yaw", "rad/s"), ("s_z", "m/s"), ("s_x", "m/s"), ("s_y", "m/s")]
    for a, (name, unit) in zip(ax, names):
        a.plot(result.t, result[name], label=name, color="C0")
        a.axhline(0.0, color="k", lw=0.5)
        a.set_ylabel(f"{name} [{unit}]")
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize="small")
    for a in ax[-2:]:
        a.set_xlabel("time [s]")
    fig.suptitle("Sliding variables")
    return fig


_UNITS = {"x": "m", "y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}


def compare(
    results: Sequence[Any],
    labels: Optional[Sequence[str]] = None,
    channels: Iterable[str] = ("x", "y", "z", "roll", "pitch", "yaw"),
    axes: Any = None,
) -> Any:
    """Overlays several runs (e.g. undisturbed and disturbed), channel by
    channel; the first run's reference is dashed."""
    channels = list(channels)
    labels = list(labels) if labels is not None else [getattr(r, "name", f"run {i}") for i, r in enumerate(results)]
    if len(labels) != len(results):
        raise ValueError("compare: as many labels as results are needed")
    fig, ax = _axes(axes, len(channels), len(channels), 1, (8, 2.2 * len(channels)))
    for a, name in zip(ax, channels):
        for i, (run, label) in enumerate(zip(results, labels)):
            a.plot(run.t, run[name], label=label, color=f"C{i}")
        ref = f"{name}_ref"
        if ref in results[0]:
            a.plot(results[0].t, results[0][ref], "--", color="k", alpha=0.7, label="reference")
        unit = _UNITS.get(name, "")
        a.set_ylabel(f"{name} [{unit}]" if unit else name)
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize="small")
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


def save_all(result: Any, out_dir: PathLike, dpi: int = 100) -> List[str]:
    """Writes every figure of ``result`` as ``out_dir/<figure>.png``; returns
    the paths."""
    plt = _plt()
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for name, make in FIGURES.items():
        fig = make(result)
        path = os.path.join(os.fspath(out_dir), f"{name}.png")
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
        plt.close(fig)
        paths.append(path)
    return paths
