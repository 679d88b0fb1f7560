"""The CLI's MCAP files pass the official reader (PyPI `mcap`), and their
foxglove.* messages conform to Foxglove's published JSON schemas
(scripts/check_mcap.py, which validates with `jsonschema`; the vehicle's
protobuf scene decoded with `protobuf` from the schema the file holds)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

pytest.importorskip("mcap")
pytest.importorskip("jsonschema")
pytest.importorskip("google.protobuf")


@pytest.mark.parametrize("scenario", ["fig5-outer-loop", "full-mission"])
def test_cli_mcap_passes_the_official_reader_and_the_foxglove_schemas(quad_cli: Path, scenario: str, tmp_path: Path):
    proc = subprocess.run(
        [str(quad_cli), "run", str(ROOT / "scenarios" / f"{scenario}.toml"), "--out", str(tmp_path), "--format", "mcap", "--quiet"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    check = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "check_mcap.py"), str(tmp_path / "run.mcap"), "--scene"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert check.returncode == 0, check.stdout + check.stderr


def test_a_broken_mcap_is_rejected(tmp_path: Path):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x89MCAP0\r\nnot an mcap file")
    check = subprocess.run([sys.executable, str(ROOT / "scripts" / "check_mcap.py"), str(bad)], capture_output=True, text=True)
    assert check.returncode != 0
