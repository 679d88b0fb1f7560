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


def _outline(ax: Any, t: np.ndarray, y: np.ndarray, label: Optional[str], color: str, zorder: float = 3.0) -> None:
    """A dense signal drawn over another's band: its envelope as two thin
    lines (no fill) and its bin means dashed, so both stay visible where
    they overlap (a rotor command over the rotor's speed). Up to
    :data:`DENSE` samples, one thin line."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(t) <= DENSE:
        ax.plot(t, y, label=label, color=color, linewidth=0.7, zorder=zorder)
        return
    mid, lo, mean, hi = _bins(t, y, BINS)
    ax.plot(mid, lo, color=color, linewidth=0.4, zorder=zorder)
    ax.plot(mid, hi, color=color, linewidth=0.4, zorder=zorder)
    ax.plot(mid, mean, color=color, linewidth=0.8, linestyle=(0, (3, 1.5)), label=label, zorder=zorder)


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



#: Height above the take-off point below which a run that took off from
#: the ground counts as on it, m (see :func:`_airborne`).
GROUND_BAND = 0.02
#: A panel is scaled to the flight when the samples on the ground reach
#: this many times beyond the flight's range (see :func:`_robust`).
SPIKE_RATIO = 1.25


def _airborne(result: Any) -> Optional[np.ndarray]:
    """The samples of a run that took off from the ground (its first
    guidance phase is 1, taking off) in which it is more than
    :data:`GROUND_BAND` above its take-off height; ``None`` for a run that
    starts in the air (every sample counts) or a log without ``phase``."""
    if "phase" not in result or "z" not in result:
        return None
    phase = np.asarray(result["phase"], dtype=float)
    z = np.asarray(result["z"], dtype=float)
    if len(phase) == 0 or phase[0] != 1.0:
        return None
    return z > z[0] + GROUND_BAND


def _robust(ax: Any, t: np.ndarray, airborne: Optional[np.ndarray], *ys: np.ndarray) -> None:
    """Scales a panel to the flight when the samples on the ground (the
    sliding variables' wind-up against the ground at touchdown) would
    otherwise flatten it, and says so in the panel: the largest value on
    the ground and its time. A step's own transient is in the air, so it
    is never clipped."""
    if airborne is None or airborne.all() or not airborne.any():
        return
    flight = np.concatenate([np.asarray(y, dtype=float)[airborne] for y in ys])
    flight = flight[np.isfinite(flight)]
    if flight.size == 0:
        return
    lo, hi = float(flight.min()), float(flight.max())
    t = np.asarray(t, dtype=float)
    worst_value, worst_time, reach = 0.0, float("nan"), 0.0
    for y in ys:
        y = np.asarray(y, dtype=float)
        beyond = np.where(~airborne & np.isfinite(y), np.maximum(y - hi, lo - y), -np.inf)
        i = int(np.argmax(beyond))
        if beyond[i] > reach:
            reach, worst_value, worst_time = float(beyond[i]), float(y[i]), float(t[i])
    if hi <= lo or reach <= (SPIKE_RATIO - 1.0) * (hi - lo):
        return
    margin = 0.08 * (hi - lo)
    ax.set_ylim(lo - margin, hi + margin)
    ax.text(0.99, 0.03, f"scaled to the flight; on the ground {worst_value:.3g} at t = {worst_time:.2f} s",
            transform=ax.transAxes, ha="right", va="bottom", fontsize="x-small", color="0.3")
