"""The house style of every figure (:data:`STYLE`), its sizes and colours,
and the figure scaffolding (axes, titles, degree axes)."""

from __future__ import annotations

from typing import Any, Dict, Sequence

import numpy as np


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


_KINDS = {"smc": "SMC", "pid": "PID", "se3": "SE(3)"}


def _describe(result: Any) -> str:
    """The run's name and, where the result knows its scenario (a
    ``quadsim.Result``), the controller, its preset and a vehicle other than
    the paper's: ``fig5-outer-loop (SMC, paper preset)``. A log read back
    from its files has no scenario: its name only."""
    name = _name(result)
    try:
        d = result.scenario.to_dict()
    except Exception:  # a Log, or anything without a scenario
        return name
    controller = d.get("controller", {}) or {}
    kind = controller.get("kind", "smc")
    parts = [_KINDS.get(kind, str(kind))]
    if kind == "smc":
        parts[0] += f", {controller.get('preset', 'tuned')} preset"
    vehicle = (d.get("vehicle", {}) or {}).get("preset", "paper")
    if vehicle != "paper":
        parts.append(f"{vehicle} vehicle")
    return f"{name} ({'; '.join(parts)})"


def _title(fig: Any, result: Any, what: str) -> None:
    fig.suptitle(f"{_describe(result)}: {what}")


def _degrees(ax: Any) -> None:
    sec = ax.secondary_yaxis("right", functions=(np.degrees, np.radians))
    sec.set_ylabel("[deg]")
