"""Plots render to PNGs that are not blank; `python -m quadsim plot`."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import quadsim
from conftest import ROOT

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

from quadsim import plot  # noqa: E402


@pytest.fixture(scope="module")
def result():
    return quadsim.run(ROOT / "scenarios" / "fig5-outer-loop.toml", **{"sim.duration": 4.0})


def assert_real_png(path: Path) -> None:
    assert path.stat().st_size > 10_000, path
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    assert float(np.var(img[..., :3])) > 1e-3, f"{path} is a single colour"


@pytest.mark.parametrize("name", list(plot.FIGURES))
def test_each_figure_renders(result, tmp_path: Path, name: str):
    fig = plot.FIGURES[name](result)
    for ax in fig.axes:
        if ax.get_label() == "<colorbar>" or not ax.get_visible():
            continue
        if hasattr(ax, "get_zlabel"):
            assert ax.get_zlabel().endswith("[m]")
    path = tmp_path / f"{name}.png"
    fig.savefig(path, dpi=80)
    plt.close(fig)
    assert_real_png(path)


def test_every_axis_has_a_unit(result):
    for make in (plot.attitude_altitude, plot.position, plot.inputs, plot.sliding):
        fig = make(result)
        main_axes = [a for a in fig.axes if a.get_ylabel() and a.get_ylabel() != "deg"]
        assert main_axes
        for ax in main_axes:
            assert "[" in ax.get_ylabel(), ax.get_ylabel()
        assert any(a.get_xlabel() == "time [s]" for a in fig.axes)
        plt.close(fig)


def test_given_axes_are_used(result):
    fig, axes = plt.subplots(2, 1)
    assert plot.position(result, axes=axes) is fig
    plt.close(fig)


def test_compare_overlays_runs(result, tmp_path: Path):
    disturbed = quadsim.run(ROOT / "scenarios" / "fig6-outer-loop-disturbed.toml", **{"sim.duration": 4.0})
    fig = plot.compare([result, disturbed], ["undisturbed", "disturbed"], channels=["x", "y", "roll"])
    assert len(fig.axes[0].lines) == 3
    fig.savefig(tmp_path / "compare.png", dpi=80)
    plt.close(fig)
    assert_real_png(tmp_path / "compare.png")


def test_python_m_quadsim_plot_on_a_csv_and_an_mcap(result, tmp_path: Path):
    result.to_csv(tmp_path / "run.csv")
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run(
        [sys.executable, "-m", "quadsim", "plot", str(tmp_path / "run.csv"), "--out", str(tmp_path / "png")],
        capture_output=True, text=True, env=env,
    )
    assert proc.returncode == 0, proc.stderr
    paths = [Path(p) for p in proc.stdout.split()]
    assert sorted(p.name for p in paths) == sorted(f"{n}.png" for n in plot.FIGURES)
    for p in paths:
        assert_real_png(p)
    log = plot.load(tmp_path / "run.csv")
    np.testing.assert_array_equal(log["x"], result["x"])
    pytest.importorskip("mcap")
    result.to_mcap(tmp_path / "run.mcap")
    mlog = plot.load(tmp_path / "run.mcap")
    # The MCAP file holds the rows at output.mcap_rate (100 Hz of the 1 kHz
    # log: every 10th row and the last), as the CLI writes it.
    rows = np.r_[np.arange(0, len(result), 10), len(result) - 1]
    rows = np.unique(rows)
    np.testing.assert_array_equal(mlog["t"], result["t"][rows])
    np.testing.assert_array_equal(mlog["x"], result["x"][rows])


def test_python_m_quadsim_plot_skips_the_figures_a_log_cannot_draw(tmp_path: Path):
    # A run logged with three channels only, and a PID run (no sliding
    # variables): the figures that can be drawn are, the others are named.
    env = dict(os.environ, MPLBACKEND="Agg")
    scenario = Path(__file__).resolve().parents[2] / "scenarios" / "fig5-outer-loop.toml"
    cases = {
        "xyz": ({"output.channels": ["x", "y", "z"]}, set(plot.FIGURES) - {"position"}),
        "pid": ({"controller.kind": "pid"}, {"sliding"}),
    }
    for name, (overrides, skipped) in cases.items():
        r = quadsim.run(scenario, overrides=overrides)
        r.to_csv(tmp_path / f"{name}.csv")
        proc = subprocess.run(
            [sys.executable, "-m", "quadsim", "plot", str(tmp_path / f"{name}.csv"), "--out", str(tmp_path / name)],
            capture_output=True, text=True, env=env,
        )
        assert proc.returncode == 0, proc.stderr
        drawn = {Path(p).stem for p in proc.stdout.split()}
        assert drawn == set(plot.FIGURES) - skipped, (drawn, proc.stderr)
        for s in skipped:
            assert f"note: figure `{s}` skipped: the log has no channel" in proc.stderr, proc.stderr
        assert "Traceback" not in proc.stderr and "UserWarning" not in proc.stderr, proc.stderr


# The figures show what they claim (issue 30's list of what the shipped
# plots hid): each check reads the drawn figure, not the code.


@pytest.fixture(scope="module")
def mission():
    return quadsim.run(ROOT / "scenarios" / "full-mission.toml")


def test_titles_name_the_controller_and_its_preset(result):
    fig = plot.position(result)
    assert fig.get_suptitle() == "fig5-outer-loop (SMC, paper preset): position"
    plt.close(fig)
    pid = quadsim.run(ROOT / "scenarios" / "fig5-outer-loop.toml", **{"sim.duration": 2.0, "controller.kind": "pid", "vehicle.preset": "x500"})
    fig = plot.attitude_altitude(pid)
    assert fig.get_suptitle().startswith("fig5-outer-loop (PID; x500 vehicle)")
    plt.close(fig)


def test_the_position_figure_has_an_error_panel_that_shows_millimetres(result):
    fig = plot.position(result)
    panels = [a for a in fig.axes if a.get_ylabel().startswith("tracking error")]
    assert len(panels) == 1
    err = panels[0]
    assert err.get_yscale() == "symlog"
    # The error line is the reference minus the trace, not either alone.
    line = [ln for ln in err.get_lines() if ln.get_label() == "x_ref − x"][0]
    expected = np.asarray(result["x_ref"]) - np.asarray(result["x"])
    if len(expected) > plot.DENSE:  # drawn as the bin means of the signal
        from quadsim.plot.traces import _bins

        expected = _bins(np.asarray(result.t), expected, plot.BINS)[2]
    assert np.allclose(line.get_ydata(), expected)
    plt.close(fig)


def test_the_path_marks_its_start_and_its_end_and_draws_the_reference_over_the_path(mission):
    fig = plot.path3d(mission)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"start", "end", "path", "reference"} <= set(labels)
    by_label = {ln.get_label(): ln for ln in ax.get_lines()}
    assert by_label["reference"].get_zorder() > by_label["path"].get_zorder()
    plt.close(fig)


def test_rotor_commands_and_speeds_can_be_told_apart(mission):
    fig = plot.rotor_speeds(mission)
    lags = [a for a in fig.axes if "cmd −" in a.get_ylabel()]
    assert len(lags) == 4
    speed = [a for a in fig.axes if a.get_ylabel() == "ω1 [rad/s]"][0]
    # The command is outlined (lines), the speed filled: not two bands.
    assert len(speed.collections) == 1
    styles = {ln.get_label(): ln.get_linestyle() for ln in speed.get_lines()}
    assert styles["command"] != styles["rotor speed"]
    plt.close(fig)


def test_the_sliding_figure_has_no_empty_panels():
    r = quadsim.run(ROOT / "scenarios" / "fig4-inner-loop-disturbed.toml")
    assert not np.any(r["s_x"]) and not np.any(r["s_y"])
    fig = plot.sliding(r)
    shown = [a.get_ylabel() for a in fig.axes if a.get_visible()]
    assert shown == ["s_roll [rad/s]", "s_pitch [rad/s]", "s_yaw [rad/s]", "s_z [m/s]"]
    assert "s_x, s_y zero throughout" in fig.get_suptitle()
    plt.close(fig)


def test_the_mission_sliding_figure_is_scaled_to_the_flight_not_the_touchdown(mission):
    fig = plot.sliding(mission)
    roll = [a for a in fig.axes if a.get_ylabel() == "s_roll [rad/s]"][0]
    s = np.asarray(mission["s_roll"])
    lo, hi = roll.get_ylim()
    assert hi - lo < 0.5 * (s.max() - s.min()), (lo, hi, s.min(), s.max())
    notes = [t.get_text() for t in roll.texts]
    assert any(n.startswith("scaled to the flight; on the ground") for n in notes), notes
    # A step test starts in the air: its transient is never clipped.
    step = plot.sliding(quadsim.run(ROOT / "scenarios" / "fig3-inner-loop.toml"))
    yaw = [a for a in step.axes if a.get_ylabel() == "s_yaw [rad/s]"][0]
    assert not yaw.texts
    plt.close("all")
