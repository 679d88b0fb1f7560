"""Pickling round trips, and threads: same numbers as serial runs, the GIL
released while Rust runs."""

from __future__ import annotations

import copy
import pickle
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import quadsim
from conftest import ROOT

FIG4 = ROOT / "scenarios" / "fig4-inner-loop-disturbed.toml"


def test_result_pickles():
    r = quadsim.run(FIG4, **{"sim.duration": 2.0})
    for protocol in (2, pickle.HIGHEST_PROTOCOL):
        back = pickle.loads(pickle.dumps(r, protocol=protocol))
        assert back.data.view(np.uint64).tobytes() == r.data.view(np.uint64).tobytes()
        for name in ("t", "state", "references", "errors", "u", "rotor_speeds", "wind", "sliding"):
            assert np.array_equal(getattr(back, name), getattr(r, name), equal_nan=True), name
        assert back.metrics == r.metrics
        assert back.summary == r.summary
        assert (back.termination, back.termination_message, back.passed) == (r.termination, r.termination_message, r.passed)
        assert back.failures == r.failures
        assert back.scenario == r.scenario
        assert back.overrides == r.overrides == ["sim.duration=2.0"]
        assert back.sim_seconds == r.sim_seconds


def test_scenario_pickles_and_copies():
    sc = quadsim.Scenario.load(ROOT / "scenarios" / "full-mission.toml")
    sc["vehicle.mass"] = 0.7
    back = pickle.loads(pickle.dumps(sc))
    assert back == sc and back.origin == sc.origin and back["vehicle.mass"] == 0.7
    assert copy.deepcopy(sc) == sc


def test_scenario_round_trips_through_toml_and_dict():
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        sc = quadsim.Scenario.load(path)
        assert quadsim.Scenario.from_toml(sc.to_toml()) == sc, path
        assert quadsim.Scenario.from_dict(sc.to_dict()) == sc, path
        assert sc.name == sc["name"]


def test_threads_give_the_serial_results():
    overrides = [{"sim.duration": 3.0, "sim.seed": s, "noise.position.sigma": [0.01, 0.01, 0.01]} for s in range(4)]
    serial = [quadsim.run(FIG4, **o) for o in overrides]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(lambda o: quadsim.run(FIG4, **o), overrides))
    for a, b in zip(serial, threaded):
        assert a.data.tobytes() == b.data.tobytes()
    assert serial[0].data.tobytes() != serial[1].data.tobytes()  # the seeds matter


def test_the_gil_is_released_while_rust_runs():
    # A Python thread keeps counting while a simulation runs: with the GIL
    # held for the whole run it could not (robust on 2 cores, unlike timing).
    count = 0
    stop = threading.Event()

    def spin() -> None:
        nonlocal count
        while not stop.is_set():
            count += 1
            time.sleep(0)

    t = threading.Thread(target=spin)
    t.start()
    try:
        time.sleep(0.01)
        before = count
        r = quadsim.run(ROOT / "scenarios" / "full-mission.toml")
        during = count - before
    finally:
        stop.set()
        t.join()
    assert r.sim_seconds > 0.02
    assert during > 100, during
