"""The orderings docs/comparison.md reports, on a smaller sample: the
same shipped sweep and scenarios, the same seeds, the same code path as
the page's generated tables (`scripts/docs_figures.py`, through quadsim,
the code of the CLI's sweeps and runs). Exact numbers are the page's
blocks, checked by scripts/test; these are the conclusions drawn from
them."""

from pathlib import Path

import quadsim

ROOT = Path(__file__).resolve().parents[2]
SWEEP = ROOT / "scenarios/sweeps/robustness.toml"
TRACKING = ROOT / "scenarios/tracking.toml"
KINDS = {"smc": [], "pid": ["controller.kind=pid"], "se3": ["controller.kind=se3"]}


def tracking_rms(sets):
    """RMS of |p - p_ref| (m) of the figure-eight after the ramp."""
    axes = quadsim.run(str(TRACKING), overrides=sets).metrics["axes"]
    return sum(axes[a]["rmse"] ** 2 for a in "xyz") ** 0.5


def test_the_tuned_smc_rejects_the_sweeps_disturbances_best_and_the_pid_beats_se3():
    rate = {k: quadsim.sweep(str(SWEEP), runs=24, overrides=s).success_rate for k, s in KINDS.items()}
    assert rate["smc"] > rate["pid"] > rate["se3"], rate


def test_se3_tracks_the_figure_eight_best_then_the_smc_then_the_pid():
    rms = {k: tracking_rms(s) for k, s in KINDS.items()}
    assert rms["se3"] < rms["smc"] < rms["pid"], rms


def boundary(key, lo, hi, tolerance, sets):
    """The largest passing value of `key` within 25 cm (the page's coarse
    criterion), by bisection on the sweep's base scenario."""
    (b,) = quadsim.boundary(
        str(SWEEP), key, from_=lo, to=hi, tolerance=tolerance,
        overrides=[*sets, "pass.max_position_error=0.25"],
    )
    assert b["status"] == "found", b
    return b["passing"]


def test_the_tuned_smc_holds_25_cm_in_more_wind_and_with_a_heavier_plant_than_either_baseline():
    wind = {k: boundary("wind.mean[0]", 0.0, 20.0, 0.2, s) for k, s in KINDS.items()}
    mass = {k: boundary("vehicle.mass", 0.65, 1.95, 0.02, s) for k, s in KINDS.items()}
    assert wind["smc"] > max(wind["pid"], wind["se3"]), wind
    assert mass["smc"] > max(mass["pid"], mass["se3"]), mass
