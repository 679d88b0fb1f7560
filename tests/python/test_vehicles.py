"""The vehicle library from Python and the robustness table of
docs/vehicles.md: a preset is a `[vehicle]` key like any other (run,
Plant, env), and the page's table is what `scripts/vehicle-robustness`
measures now (the same sweeps, seeds and binary path as the script)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import quadsim
from conftest import ROOT


def test_a_preset_is_a_vehicle_key_in_python():
    p = quadsim.Plant(params={"preset": "x500"}).params
    assert p["mass"] == 2.0643077 and p["thrust_coefficient"] == 8.54858e-6
    assert (p["motor_time_constant"], p["motor_time_constant_falling"]) == (0.0125, 0.025)
    over = quadsim.Plant(params={"preset": "crazyflie-2.1", "mass": 0.032}).params
    assert over["mass"] == 0.032 and over["arm_length"] == 0.046
    with pytest.raises(quadsim.ScenarioError, match="did you mean `hummingbird`"):
        quadsim.Plant(params={"preset": "humingbird"})


def test_the_robustness_table_is_what_the_script_measures(quad_cli: Path):
    r = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "vehicle-robustness"), "--quad", str(quad_cli), "--check"],
        capture_output=True, text=True, cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr + r.stdout
