"""One answer: for every shipped scenario, and for runs that fail a pass
criterion, diverge, end early (landed) or select output channels and an MCAP
rate, the `quad` CLI's files, `quadsim.run`'s `Result` and the sweep's row
(`quad sweep` and `quadsim.sweep`) agree: the files byte for byte, the
verdicts, failures and summary exactly, and the sweep's metric columns bit for
bit with the summary's metrics (and, for `position_max_error`, which the
summary does not carry, with the CSV's rows)."""

from __future__ import annotations

import csv
import json
import math
import subprocess
from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np
import pytest

import quadsim
from conftest import ROOT, SCENARIOS

#: (id, scenario, overrides): the shipped scenarios as they are, then the
#: cases the issue names.
CASES: List[Tuple[str, Path, List[str]]] = [(p.stem, p, []) for p in SCENARIOS] + [
    (
        "fails-a-criterion",
        ROOT / "scenarios" / "fig5-outer-loop.toml",
        ["pass.max_position_error=0.001"],
    ),
    (
        "diverges",
        ROOT / "scenarios" / "fig5-outer-loop.toml",
        ["limits.max_position_error=0.5", "sim.duration=4.0"],
    ),
    (
        "ends-landed-early",
        ROOT / "scenarios" / "full-mission.toml",
        ["pass.landed=true", "pass.max_tilt=0.3"],
    ),
    (
        "channels-and-mcap-rate",
        ROOT / "scenarios" / "fig5-outer-loop.toml",
        ['output.channels=["x", "z", "s_z", "status"]', "output.mcap_rate=25.0"],
    ),
    (
        # The JSON run.mcap (the default is the SDK's protobuf): the same
        # writer from both front ends too.
        "json-mcap",
        ROOT / "scenarios" / "fig5-outer-loop.toml",
        ['output.mcap_encoding="json"'],
    ),
    (
        "diverges-before-the-metrics-window",
        ROOT / "scenarios" / "fig6-outer-loop-disturbed.toml",
        ["limits.max_position_error=0.3", "output.metrics_from=5.0", "pass.max_tilt=0.2"],
    ),
]

FILES = ["run.csv", "run.mcap", "summary.json"]


def run_quad(quad: Path, *args: str) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(quad), *args], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode in (0, 1), f"{args} exited {proc.returncode}: {proc.stderr}"
    return proc


def sweep_text(scenario: Path, overrides: List[str]) -> str:
    """A one-run sweep of `scenario` with `overrides` as its fixed overrides."""
    lines = ["[sweep]", 'name = "parity"', f"scenario = {json.dumps(str(scenario))}", "runs = 1", "seed = 7", "[sweep.overrides]"]
    for o in overrides:
        key, value = o.split("=", 1)
        lines.append(f"{json.dumps(key)} = {value}")
    return "\n".join(lines) + "\n"


def num(v) -> float:
    """A metric that may not apply (None) as the sweep's NaN."""
    return math.nan if v is None else v


def settling(axis: dict) -> float:
    step = axis["step"]
    t = None if step is None else step["settling_time"]
    return math.nan if t is None else t


def same(a: float, b: float) -> bool:
    """Equal bits, NaN equal to NaN."""
    return (math.isnan(a) and math.isnan(b)) or np.float64(a).tobytes() == np.float64(b).tobytes()


def expected_row(summary: dict, position_max_error: float) -> Dict[str, float]:
    """The sweep's metric columns, from summary.json's metrics."""
    m = summary["metrics"]
    none = {u: None for u in ("u1", "u2", "u3", "u4")}
    ax, ch, ef = m["axes"], m["chattering"] or none, m["control_effort_rms"] or none
    ch = {k: num(v) for k, v in ch.items()}
    ef = {k: num(v) for k, v in ef.items()}
    return {
        "x_rmse": num(ax["x"]["rmse"]),
        "y_rmse": num(ax["y"]["rmse"]),
        "z_rmse": num(ax["z"]["rmse"]),
        "x_max_error": num(ax["x"]["max_abs_error"]),
        "y_max_error": num(ax["y"]["max_abs_error"]),
        "z_max_error": num(ax["z"]["max_abs_error"]),
        "position_max_error": position_max_error,
        "max_tilt": num(m["max_tilt"]),
        "x_settling_time": settling(ax["x"]),
        "y_settling_time": settling(ax["y"]),
        "z_settling_time": settling(ax["z"]),
        "chattering_u1": ch["u1"],
        "chattering_u2": ch["u2"],
        "chattering_u3": ch["u3"],
        "chattering_u4": ch["u4"],
        "chattering_sum": ch["u1"] + ch["u2"] + ch["u3"] + ch["u4"],
        "saturated_fraction": num(m["saturated_fraction"]),
        "effort_u1": ef["u1"],
        "effort_u2": ef["u2"],
        "effort_u3": ef["u3"],
        "effort_u4": ef["u4"],
    }


def position_max_error(r: quadsim.Result, t_from: float) -> float:
    """max |position − reference| over the metrics window's rows that
    command the position (docs/metrics.md: airborne, motors running, a
    position entry of the mission), in the summary's arithmetic (dx² + dy² +
    dz², then the square root); NaN without such rows."""
    t = r["t"]
    rows = t >= t_from
    if np.count_nonzero(rows) < 2:  # the window fell back to the whole run
        rows = np.ones_like(t, dtype=bool)
    kinds = [m["type"] for m in r.scenario["mission"]]
    position_entry = np.array([kinds[int(s)] not in ("idle", "attitude_step") if s >= 0 else False for s in r["segment"]])
    rows &= (r["z"] > 1e-9) & ~np.isin(r["phase"], (0, 6)) & position_entry
    if not rows.any():
        return math.nan
    d = [r[f"{a}_ref"][rows] - r[a][rows] for a in "xyz"]
    e = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    return float(np.nan if np.isnan(e).any() else e.max())


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_cli_python_and_sweep_give_one_answer(case, quad_cli: Path, tmp_path: Path):
    name, scenario, overrides = case
    # The sweep's run 0 (its seed is the sweep's), from Python and from the CLI.
    text = sweep_text(scenario, overrides)
    sweep_file = tmp_path / "parity.toml"
    sweep_file.write_text(text)
    rows = quadsim.sweep(str(sweep_file))
    assert len(rows) == 1
    replay = rows.overrides[0]
    # The fixed overrides (sorted by key, as [sweep.overrides] is a table),
    # then the seed of run 0.
    assert sorted(replay[: len(overrides)]) == sorted(overrides) and replay[-1].startswith("sim.seed=")
    run_quad(quad_cli, "sweep", str(sweep_file), "--out", str(tmp_path / "sweep"), "--quiet")
    with open(tmp_path / "sweep" / "runs.csv") as f:
        (cli_row,) = list(csv.DictReader(f))

    # The same run, replayed: quad run and quadsim.run.
    sets = [a for o in replay for a in ("--set", o)]
    proc = run_quad(quad_cli, "run", str(scenario), "--out", str(tmp_path / "cli"), "--quiet", *sets)
    r = quadsim.run(scenario, overrides=replay)
    (tmp_path / "py").mkdir()
    for f, write in zip(FILES, (r.to_csv, r.to_mcap, r.to_summary)):
        write(tmp_path / "py" / f)
        cli_bytes, py_bytes = (tmp_path / "cli" / f).read_bytes(), (tmp_path / "py" / f).read_bytes()
        assert cli_bytes == py_bytes, f"{name}: {f} differs ({len(cli_bytes)} vs {len(py_bytes)} bytes)"

    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    # The verdict, the failures and the summary: one evaluation.
    assert r.passed == summary["passed"] == (proc.returncode == 0)
    assert r.summary == summary
    assert [f["message"] for f in r.failures] == summary["failures"]
    assert r.termination == summary["termination"]["reason"] == rows.termination[0] == cli_row["termination"]
    assert bool(rows.passed[0]) == r.passed == (cli_row["passed"] == "1")
    if r.termination == "diverged":
        assert rows.messages[0] == summary["termination"]["message"]
    else:
        assert rows.messages[0] == "; ".join(summary["failures"])

    # The sweep row is a projection of the same metrics.
    t_from = r.scenario["output.metrics_from"]
    want = expected_row(summary, position_max_error(r, t_from))
    assert rows.metrics == list(want)
    for column, value in want.items():
        py = float(rows[column][0])
        cli = math.nan if cli_row[column] == "" else float(cli_row[column])
        assert same(py, value), f"{name}: {column}: sweep {py!r}, summary {value!r}"
        assert same(cli, value), f"{name}: {column}: runs.csv {cli!r}, summary {value!r}"


def test_the_cases_cover_what_they_claim(quad_cli: Path, tmp_path: Path):
    """The extra cases do what their names say (so the parity above covers
    a failed criterion, a divergence, an early end and channel selection)."""
    def run(case_id: str) -> quadsim.Result:
        _, scenario, overrides = next(c for c in CASES if c[0] == case_id)
        return quadsim.run(scenario, overrides=overrides)

    failed = run("fails-a-criterion")
    assert not failed.passed and failed.termination == "completed" and failed.failures
    assert run("diverges").termination == "diverged"
    early = run("ends-landed-early")
    assert early.termination == "landed" and early.passed and early.t[-1] < 60.0
    late = run("diverges-before-the-metrics-window")
    assert late.termination == "diverged" and late.metrics_note is not None
    r = run("channels-and-mcap-rate")
    r.to_csv(tmp_path / "run.csv")
    assert (tmp_path / "run.csv").read_text().splitlines()[0] == "t,x,z,s_z,status"
