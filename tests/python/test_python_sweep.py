"""A sweep with a Python controller (quadsim.sweep(..., controller=factory)):
each run builds its own controller from the factory, on whichever worker
flies it, and the rows are the same locally, on a process pool and on a
Dask LocalCluster (200 runs of the PD in the robustness sweep, shortened
to 1 s a run to keep the test short)."""

from __future__ import annotations

import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import quadsim
from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples" / "controllers"))
from pd import PD  # noqa: E402

ROBUSTNESS = str(ROOT / "scenarios" / "sweeps" / "robustness.toml")
SHORT = {
    "sim.duration": 1.0,
    "output.metrics_from": 0.2,
    "pass.after": 0.2,
    "pass.max_position_error": 3.0,
}


def rows(result: quadsim.SweepResult):
    return {c: np.asarray(result[c]) for c in result.columns}


def same_rows(a, b):
    assert a.keys() == b.keys()
    for c in a:
        if a[c].dtype.kind == "f":
            assert np.array_equal(a[c], b[c], equal_nan=True), c
        else:
            assert list(a[c]) == list(b[c]), c


@pytest.fixture(scope="module")
def local():
    return quadsim.sweep(ROBUSTNESS, runs=200, overrides=SHORT, controller=PD, progress=False)


def test_each_run_builds_its_controller_and_the_runs_differ(local):
    assert len(local) == 200
    r = rows(local)
    assert len(set(r["vehicle.mass"])) == 200
    assert all(r["passed"])
    assert np.all(np.isfinite(r["x_rmse"])) and len(set(r["x_rmse"])) > 100


def test_rows_on_a_process_pool_are_the_local_rows(local):
    with ProcessPoolExecutor(max_workers=2) as pool:
        on_pool = quadsim.sweep(ROBUSTNESS, runs=200, overrides=SHORT, controller=PD, executor=pool, progress=False)
    same_rows(rows(on_pool), rows(local))


def test_rows_on_a_dask_local_cluster_are_the_local_rows(local):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            on_dask = quadsim.sweep(
                ROBUSTNESS, runs=200, overrides=SHORT, controller=PD, executor=client.get_executor(), progress=False
            )
    same_rows(rows(on_dask), rows(local))


def test_a_sweep_refuses_threads_and_a_controller_object():
    with pytest.raises(quadsim.ArgumentError, match="one after another"):
        quadsim.sweep(ROBUSTNESS, runs=2, overrides=SHORT, controller=PD, threads=4)
    with pytest.raises(quadsim.ArgumentError, match="a class or a function"):
        quadsim.sweep(ROBUSTNESS, runs=2, overrides=SHORT, controller=PD(), progress=False)


def test_a_failing_controller_ends_the_sweep_with_its_error():
    class Raises:
        def update(self, t, m, sp):
            raise RuntimeError("boom")

    with pytest.raises(quadsim.ControllerError, match="boom"):
        quadsim.sweep(ROBUSTNESS, runs=2, overrides=SHORT, controller=Raises, progress=False)
