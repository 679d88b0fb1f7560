"""The .pyi stubs match the built module (mypy's stubtest)."""

from __future__ import annotations

import subprocess
import sys

import pytest


def test_stubtest():
    pytest.importorskip("mypy")
    proc = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "quadsim._quadsim"],
        capture_output=True, text=True,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_package_ships_py_typed_and_stubs():
    import importlib.resources as res

    files = {p.name for p in res.files("quadsim").iterdir()}
    assert {"py.typed", "_quadsim.pyi", "plot", "gym.py", "__main__.py"} <= files
