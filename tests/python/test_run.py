"""quadsim.run on every shipped scenario: shapes, dtypes, the same numbers
as the `quad` CLI, overrides, the typed views of the log."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import quadsim
from conftest import ROOT, SCENARIOS, read_csv, run_cli

ARRAYS = {
    "state": 12,
    "references": 6,
    "errors": 6,
    "u": 4,
    "rotor_speeds": 4,
    "rotor_commands": 4,
    "wind": 3,
    "sliding": 6,
    "measured": 6,
}


def test_version_matches_the_crate():
    cargo = (ROOT / "Cargo.toml").read_text()
    line = next(l for l in cargo.splitlines() if l.startswith("version = "))
    assert quadsim.__version__ == line.split('"')[1]


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_scenario_runs_with_the_right_shapes(path: Path):
    r = quadsim.run(path)
    n = len(r)
    assert n > 1
    assert r.termination in ("completed", "landed", "diverged")
    assert r.columns == quadsim.CHANNELS and len(r.columns) == 49
    assert r.data.shape == (n, 49) and r.data.dtype == np.float64
    assert not r.data.flags.writeable
    assert r.t.shape == (n,) and r.t.dtype == np.float64
    for name, width in ARRAYS.items():
        a = getattr(r, name)
        assert a.shape == (n, width), name
        assert a.dtype == np.float64, name
    state_cols = ["x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r"]
    np.testing.assert_array_equal(r.state, np.column_stack([r[c] for c in state_cols]))
    np.testing.assert_array_equal(r.u, r.data[:, 19:23])
    assert isinstance(r.metrics, dict) and set(r.metrics) >= {"axes", "max_tilt", "chattering"}
    assert r.summary["metrics"] == r.metrics
    assert r.sim_seconds > 0 and r.rust_seconds >= r.sim_seconds


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_values_agree_bit_for_bit_with_the_cli(path: Path, quad_cli: Path, tmp_path: Path):
    proc = run_cli(quad_cli, path, tmp_path / "cli")
    r = quadsim.run(path)
    cli = read_csv(tmp_path / "cli" / "run.csv")
    assert cli["header"] == r.columns
    expected = np.array(cli["rows"], dtype=np.float64)
    assert expected.shape == r.data.shape
    # Bit for bit, NaNs included.
    assert np.array_equal(expected.view(np.uint64), r.data.view(np.uint64))
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert summary == r.summary
    assert r.passed == (proc.returncode == 0)


def test_overrides_as_keywords_dict_list_and_dunder(tmp_path: Path, quad_cli: Path):
    path = ROOT / "scenarios" / "fig5-outer-loop.toml"
    a = quadsim.run(path, **{"vehicle.mass": 0.7, "sim.duration": 2.0})
    b = quadsim.run(path, overrides={"vehicle.mass": 0.7, "sim.duration": 2})
    c = quadsim.run(str(path), overrides=["vehicle.mass=0.7", "sim.duration=2.0"])
    d = quadsim.run(path, vehicle__mass=0.7, sim__duration=2.0)
    for other in (b, c, d):
        assert np.array_equal(a.data, other.data)
    assert a.t[-1] == 2.0
    assert a.scenario["vehicle.mass"] == 0.7
    run_cli(quad_cli, path, tmp_path, ["--set", "vehicle.mass=0.7", "--set", "sim.duration=2.0"])
    cli = np.array(read_csv(tmp_path / "run.csv")["rows"])
    assert np.array_equal(cli, a.data)


def test_sources_path_text_dict_scenario_agree():
    path = ROOT / "scenarios" / "fig3-inner-loop.toml"
    text = path.read_text()
    sc = quadsim.Scenario.load(path)
    runs = [
        quadsim.run(path, **{"sim.duration": 1.5}),
        quadsim.run(text, **{"sim.duration": 1.5}),
        quadsim.run(sc.to_dict(), **{"sim.duration": 1.5}),
        quadsim.run(sc, **{"sim.duration": 1.5}),
        quadsim.run(sc.replace({"sim.duration": 1.5})),
    ]
    for r in runs[1:]:
        assert np.array_equal(runs[0].data, r.data)


def test_errors_are_wrapped_reference_minus_actual():
    r = quadsim.run(ROOT / "scenarios" / "fig3-inner-loop.toml", **{"sim.duration": 2.0})
    e = r.errors
    np.testing.assert_array_equal(e[:, 0], r["x_ref"] - r["x"])
    np.testing.assert_array_equal(e[:, 2], r["z_ref"] - r["z"])
    assert np.all(np.abs(e[:, 3:]) <= math.pi)
    np.testing.assert_allclose(e[:, 5], r["yaw_ref"] - r["yaw"], atol=1e-15)


def test_result_writes_the_cli_files(tmp_path: Path):
    r = quadsim.run(ROOT / "scenarios" / "fig5-outer-loop.toml", **{"sim.duration": 2.0})
    r.to_csv(tmp_path / "run.csv")
    r.to_mcap(tmp_path / "run.mcap")
    r.to_summary(tmp_path / "summary.json")
    csv = np.array(read_csv(tmp_path / "run.csv")["rows"])
    assert np.array_equal(csv, r.data)
    assert json.loads((tmp_path / "summary.json").read_text()) == r.summary
    assert (tmp_path / "run.mcap").stat().st_size > 10_000


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    r = quadsim.run(ROOT / "scenarios" / "fig5-outer-loop.toml", **{"sim.duration": 0.5})
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == r.columns
    np.testing.assert_array_equal(df["z"].to_numpy(), r["z"])


def test_a_diverged_run_is_a_result_not_an_exception():
    r = quadsim.run(
        ROOT / "scenarios" / "fig5-outer-loop.toml",
        **{"limits.max_position_error": 0.5, "sim.duration": 4.0},
    )
    assert r.termination == "diverged"
    assert "diverged at t = " in r.termination_message
    assert not r.passed
    assert r.termination_time < 4.0


def test_failures_of_pass_criteria():
    r = quadsim.run(
        ROOT / "scenarios" / "fig5-outer-loop.toml",
        **{"pass.max_position_error": 0.01, "pass.after": 0.0, "sim.duration": 2.0},
    )
    assert not r.passed
    assert [f["criterion"] for f in r.failures] == ["pass.max_position_error"]
    assert r.failures[0]["worst"] > 0.01
    assert "exceeds 0.01" in r.failures[0]["message"]
