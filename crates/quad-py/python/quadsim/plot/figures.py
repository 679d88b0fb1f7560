"""The figures of a run (the paper's Figs. 3-6 and more), :data:`FIGURES`,
and :func:`save_all`."""

from __future__ import annotations

import os
import warnings
from typing import Any, Iterable, List, Optional, Sequence

import numpy as np

from .log import PathLike
from .style import DPI, STYLE, WIDTH, _COMMAND, _REFERENCE, _TRACE, _axes, _degrees, _describe, _plt, _styled, _title
from .traces import _airborne, _finish, _outline, _reference, _robust, _thin, _trace, _track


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
    """x and y with their references (Figs. 5, 6), and the tracking error
    of each below them on a symmetric-log scale (a step's metres and the
    millimetres it settles to), where a reference hidden under its trace
    cannot show it (``axes``: three, or two without the error panel, which
    a log without the references gets too)."""
    has_ref = "x_ref" in result and "y_ref" in result
    n = (3 if has_ref else 2) if axes is None else len(np.ravel(axes))
    if n not in (2, 3):
        raise ValueError(f"expected 2 or 3 axes, got {n}")
    fig, ax = _axes(axes, n, n, 1, (WIDTH, 5.6))
    _track(ax[0], result, "x", "x", "m")
    _track(ax[1], result, "y", "y", "m")
    if n == 3 and not has_ref:
        raise KeyError("x_ref")
    if n == 3:
        ax[2].axhline(0.0, color="k", lw=0.5, zorder=1)
        errors = []
        for i, name in enumerate(("x", "y")):
            e = np.asarray(result[f"{name}_ref"], dtype=float) - np.asarray(result[name], dtype=float)
            _trace(ax[2], result.t, e, f"{name}_ref − {name}", f"C{i}")
            errors.append(e)
        _robust(ax[2], result.t, _airborne(result), *errors)
        # Symmetric-log: a 2 m step and the millimetres it settles to (a
        # limit cycle, a steady offset) in one panel; linear within 1 mm.
        ax[2].set_yscale("symlog", linthresh=1e-3, linscale=0.5)
        _finish(ax[2], "tracking error [m]\n(symlog, linear < 1 mm)")
    ax[-1].set_xlabel("time [s]")
    _title(fig, result, "position")
    return fig


@_styled
def path3d(result: Any, ax: Any = None) -> Any:
    """The flown path and the reference path in 3-D, the reference dashed
    on top of the path (so it shows where they coincide), with start and
    end markers."""
    plt = _plt()
    if ax is None:
        fig = plt.figure(figsize=(5.0, 4.5), layout="constrained")
        ax = fig.add_subplot(projection="3d", computed_zorder=False)
    fig = ax.figure
    s = _thin(len(result["x"]))
    ax.plot(result["x"][s], result["y"][s], result["z"][s], label="path", color=_TRACE, linewidth=2.0, alpha=0.6, zorder=1)
    ax.plot(result["x_ref"][s], result["y_ref"][s], result["z_ref"][s], linestyle=(0, (3, 2)), linewidth=0.9, label="reference", color=_REFERENCE, zorder=2)
    ax.scatter([result["x"][0]], [result["y"][0]], [result["z"][0]], facecolors="none", edgecolors="C2", marker="o", s=90,
               linewidths=1.6, label="start", zorder=3)
    ax.scatter([result["x"][-1]], [result["y"][-1]], [result["z"][-1]], color="C3", marker="X", s=40, label="end", zorder=3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left")
    ax.set_title(f"{_describe(result)}: path")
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
    """Rotor speeds ω1..ω4, one row each: the speed with its command (the
    speed a filled band with its mean, the command's envelope outlined over
    it with its mean dashed) and, beside it, the
    command minus the speed, which the two traces cannot show where they
    coincide (``axes``: eight, row by row; or four without the differences;
    ``ax=``: all four speeds in one axes)."""
    plt = _plt()
    if ax is None and axes is not None and len(np.ravel(axes)) == 1:
        ax = np.ravel(axes)[0]  # one axes given positionally, as before
    if ax is not None:
        for i in range(1, 5):
            _trace(ax, result.t, result[f"w{i}_cmd"], None, f"C{i - 1}", zorder=1.5, alpha=0.5)
            _trace(ax, result.t, result[f"w{i}"], f"ω{i}", f"C{i - 1}")
        ax.set_xlabel("time [s]")
        _finish(ax, "rotor speed [rad/s]")
        ax.set_title(f"{_describe(result)}: rotor speeds")
        return ax.figure
    if axes is None:
        fig, grid = plt.subplots(4, 2, figsize=(WIDTH, 7.0), sharex=True, layout="constrained")
        axes = list(np.ravel(grid))
    flat = list(np.ravel(axes))
    if len(flat) not in (4, 8):
        raise ValueError(f"expected 4 or 8 axes, got {len(flat)}")
    fig = flat[0].figure
    pairs = [(flat[2 * k], flat[2 * k + 1]) for k in range(4)] if len(flat) == 8 else [(a, None) for a in flat]
    for i, (speed, lag) in enumerate(pairs, start=1):
        command, actual = np.asarray(result[f"w{i}_cmd"], dtype=float), np.asarray(result[f"w{i}"], dtype=float)
        _trace(speed, result.t, actual, "rotor speed", _TRACE)
        _outline(speed, result.t, command, "command", _COMMAND)
        _finish(speed, f"ω{i} [rad/s]")
        if lag is not None:
            lag.axhline(0.0, color="k", lw=0.5, zorder=1)
            _trace(lag, result.t, command - actual, "command − speed", _COMMAND)
            _robust(lag, result.t, _airborne(result), command - actual)
            _finish(lag, f"ω{i},cmd − ω{i} [rad/s]")
    for a in flat[-2:] if len(flat) == 8 else flat[2:]:
        a.set_xlabel("time [s]")
    _title(fig, result, "rotor speeds and commands")
    return fig


@_styled
def sliding(result: Any, axes: Any = None) -> Any:
    """The sliding variables, one panel each, scaled to the flight (a
    touchdown's wind-up on the ground is clipped and noted); a variable that is zero throughout (the
    position surfaces of a test without a position loop) gets no panel
    unless ``axes`` (six) are given."""
    names = [("s_roll", "rad/s"), ("s_pitch", "rad/s"), ("s_yaw", "rad/s"), ("s_z", "m/s"), ("s_x", "m/s"), ("s_y", "m/s")]
    if axes is None:
        shown = [(n, u) for n, u in names if np.any(np.asarray(result[n], dtype=float) != 0.0)] or names[:1]
        rows = (len(shown) + 1) // 2
        fig, ax = _axes(None, len(shown), rows, 2, (WIDTH, 1.3 + 1.55 * rows))
        for a in ax[len(shown):]:
            a.set_visible(False)
    else:
        shown = names
        fig, ax = _axes(axes, 6, 3, 2, ())
    for a, (name, unit) in zip(ax, shown):
        a.axhline(0.0, color="k", lw=0.5, zorder=1)
        _trace(a, result.t, result[name], name, _TRACE)
        _robust(a, result.t, _airborne(result), result[name])
        _finish(a, f"{name} [{unit}]")
    for a in ax[max(0, len(shown) - 2):len(shown)]:
        a.set_xlabel("time [s]")
        a.xaxis.set_tick_params(labelbottom=True)
    hidden = [n for n, _ in names if (n, _) not in shown]
    what = "sliding variables" + (f" ({', '.join(hidden)} zero throughout: not shown)" if hidden else "")
    _title(fig, result, what)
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
