"""Traces and references on an axes: envelopes of dense signals, references
drawn behind, units and limits."""

from __future__ import annotations

import warnings
from typing import Any, Optional, Tuple

import numpy as np

from .style import BINS, DENSE, _REFERENCE, _TRACE, _degrees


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


def _thin(n: int, most: int = 2 * BINS) -> slice:
    return slice(None, None, max(1, n // most))
