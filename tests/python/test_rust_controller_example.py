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
    # NOTE: the workspace's target folder unless one is given: the quad
    # crates and their dependencies, at the same versions (the test below)
    # and features, are the ones the test command has built already.
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    build = subprocess.run(
        [cargo, "build", "--offline", "--quiet", "--manifest-path", str(CRATE / "Cargo.toml")],
        capture_output=True, text=True, timeout=1800, env=dict(os.environ, CARGO_TARGET_DIR=str(target)),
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


def test_the_examples_lock_holds_only_what_the_workspace_locks():
    """`cargo build --offline` of the example works on a machine that has
    built only the workspace: every registry package of its Cargo.lock is
    in the workspace's at the same version (a `cargo update` of the
    example that picked a newer one, as itertools 0.15 once did, fails
    here, not on a fresh machine)."""
    tomllib = pytest.importorskip("tomllib")

    def packages(lock: Path) -> set:
        return {(p["name"], p["version"]) for p in tomllib.loads(lock.read_text())["package"] if p.get("source")}

    extra = packages(CRATE / "Cargo.lock") - packages(ROOT / "Cargo.lock")
    assert not extra, f"examples/rust-controller/Cargo.lock has packages the workspace does not lock: {sorted(extra)}"
