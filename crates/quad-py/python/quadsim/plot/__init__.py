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

from .figures import FIGURES, FORMATS, attitude_altitude, compare, inputs, path3d, position, rotor_speeds, save_all, sliding
from .log import Log, PathLike, load
from .style import BINS, DENSE, DPI, STYLE, WIDTH
from .sweep import DEFAULT_METRICS, metric_histograms, robustness_map, unit_of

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
