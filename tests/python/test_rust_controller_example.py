"""examples/rust-controller, a crate outside the workspace's members that
depends on the quad crates by path, implements FlightController and flies
a shipped scenario (its evaluation and files) and a sweep through
quad-sim's public API, builds and runs (docs/your-controller.md)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import ROOT

CRATE = ROOT / "examples" / "rust-controller"


def test_the_out_of_tree_rust_controller_builds_flies_and_sweeps(tmp_path):
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("no cargo on the PATH")
    target = Path(os.environ.get("CARGO_TARGET_DIR", CRATE / "target"))
    build = subprocess.run(
        [cargo, "build", "--offline", "--quiet", "--manifest-path", str(CRATE / "Cargo.toml")],
        capture_output=True, text=True, timeout=1800,
    )
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(target / "debug" / "my-controller"), str(tmp_path)], capture_output=True, text=True,
                         timeout=600, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert "full-mission: passed" in run.stdout
    assert "robustness: 20 of 20 runs passed" in run.stdout
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["passed"] and summary["termination"]["reason"] == "landed"
    header = (tmp_path / "run.csv").read_text().split("\n", 1)[0].split(",")
    assert header[header.index("wind_z") + 1] == "pd_e_z"
