"""The two paths share the loop and the evaluation: quad-se3 re-implemented
in Python (examples/controllers/se3.py, quadsim's interface at both rates,
thrust and moments through quadsim's allocation) and the built-in
`controller.kind = "se3"` with the same configuration fly fig5 to rounding:
every logged channel within 1e-12 (measured: 8.5e-14, the last bits of a
few operations the two evaluate in a different order) and the same
summary.json metrics to 1e-9 relative, the same status bits, the same
verdict."""

from __future__ import annotations

import math
import sys

import numpy as np

import quadsim
from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples" / "controllers"))
from se3 import Se3  # noqa: E402

FIG5 = str(ROOT / "scenarios" / "fig5-outer-loop.toml")
LEE = {
    "controller.kind": "se3",
    "controller.angular_feedforward": False,
    "controller.gains.integral_xy": 0.0,
    "controller.gains.integral_z": 0.0,
}


def same(a, b, path="summary"):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12), (path, a, b)
    else:
        assert a == b, (path, a, b)


def test_python_se3_gives_the_built_in_s_rows_and_summary():
    built_in = quadsim.run(FIG5, LEE)
    model = quadsim._quadsim._run_info(quadsim.Scenario(FIG5).replace(LEE))["model"]
    python = quadsim.run(FIG5, LEE, controller=Se3(model))
    assert python.controller == "se3:Se3" and built_in.controller == "se3"
    assert python.columns == built_in.columns
    assert len(python) == len(built_in)
    assert np.array_equal(python["status"], built_in["status"])
    assert np.any(built_in["status"] != 0), "some limit acts: the flags are compared too"
    assert np.max(np.abs(python.data - built_in.data)) < 1e-12
    same(python.summary["metrics"], built_in.summary["metrics"])
    assert python.passed == built_in.passed
    assert python.summary["termination"] == built_in.summary["termination"]
