"""Every bad argument is a `quadsim.ArgumentError` (a `QuadsimError`, a
`ScenarioError`, a `ValueError` and a `TypeError`) whose message names the
argument and prints its value short: pyo3's own conversions raised plain
`TypeError` and `OverflowError` (issue 28, item 17). Also the vector env
used from four threads at once, and its `reset(options=...)`."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import pytest

import quadsim
from conftest import ROOT

FIG5 = ROOT / "scenarios" / "fig5-outer-loop.toml"
ROBUSTNESS = ROOT / "scenarios" / "sweeps" / "robustness.toml"


def test_argument_error_is_a_quadsim_scenario_value_and_type_error():
    for base in (quadsim.QuadsimError, quadsim.ScenarioError, ValueError, TypeError):
        assert issubclass(quadsim.ArgumentError, base)
    assert issubclass(quadsim.BusyError, quadsim.QuadsimError)
    assert issubclass(quadsim.BusyError, RuntimeError)
    assert quadsim.ArgumentError.__module__ == "quadsim"


@pytest.fixture(scope="module")
def result():
    return quadsim.run(FIG5, **{"sim.duration": 0.2})


def cases(result):
    """(call, the argument's name in the message) for the issue's list and
    more of the class: every argument converted by the bindings."""
    plant = quadsim.Plant()
    ctrl = quadsim.Smc()
    sweep = quadsim.Sweep(ROBUSTNESS, runs=2)
    m = np.zeros(12)
    return [
        (lambda: plant.step(np.zeros((2, 2)), 0.001), "rotor_commands"),
        (lambda: plant.step([1.0, 2.0, 3.0], 0.001), "rotor_commands"),
        (lambda: plant.step(np.zeros(4), "0.001"), "dt"),
        (lambda: plant.step(np.zeros(4), 10**400), "dt"),
        (lambda: plant.step(np.zeros(4), None), "dt"),
        (lambda: ctrl.update(m, (0, 0, 1), "0.001"), "dt"),
        (lambda: ctrl.update_inner(m, 10**400), "dt"),
        (lambda: ctrl.update(m, {"position": [0, 0, 1], "yaw": "north"}, 0.001), "yaw"),
        (lambda: quadsim.run(None), "scenario"),
        (lambda: quadsim.sweep(ROBUSTNESS, runs=-1), "runs"),
        (lambda: quadsim.sweep(ROBUSTNESS, runs=10**400), "runs"),
        (lambda: quadsim.Sweep(ROBUSTNESS, runs="3"), "runs"),
        (lambda: quadsim.sweep(ROBUSTNESS, runs=2, threads=0), "threads"),
        (lambda: sweep.run(threads=0), "threads"),
        (lambda: sweep.run(threads=-1), "threads"),
        (lambda: sweep.run(start=-1), "start"),
        (lambda: sweep.run(stop="2"), "stop"),
        (lambda: quadsim.boundary(ROBUSTNESS, "vehicle.mass", from_="a", to=1.0), "from_"),
        (lambda: result.to_summary(None), "path"),
        (lambda: result.to_csv(3), "path"),
        (lambda: result.to_mcap(None), "path"),
        (lambda: result[3], "name"),
        (lambda: quadsim.Scenario.load(None), "path"),
        (lambda: quadsim.Scenario.from_toml(None), "text"),
        (lambda: quadsim.Scenario.from_dict([1]), "d"),
        (lambda: quadsim.Scenario(FIG5)[3], "key"),
        (lambda: quadsim.channel_info(3), "kind"),
        (lambda: quadsim.Controller(kind=3), "kind"),
        (lambda: quadsim.gym.QuadVectorEnv(num_envs=-1), "num_envs"),
        (lambda: quadsim.gym.QuadVectorEnv(num_envs=0), "num_envs"),
        (lambda: quadsim.gym.QuadVectorEnv(num_envs="four"), "num_envs"),
        (lambda: quadsim.gym.QuadEnv(task=3), "task"),
        (lambda: quadsim.gym.QuadEnv().native.reset(seed=-1), "seed"),
        (lambda: quadsim.Plant(seed=10**400), "seed"),
    ]


def test_every_bad_argument_is_an_argument_error_naming_it(result):
    pytest.importorskip("gymnasium")
    for i, (call, name) in enumerate(cases(result)):
        with pytest.raises(quadsim.QuadsimError) as e:
            call()
        message = str(e.value)
        assert isinstance(e.value, quadsim.ArgumentError), (i, name, repr(e.value))
        assert isinstance(e.value, (ValueError, TypeError)), (i, repr(e.value))
        assert name in message, (i, name, message)
        # Numbers print short: 10**400 is not written out in full.
        assert len(message) < 400, (i, message)


def test_a_huge_number_prints_short():
    with pytest.raises(quadsim.ArgumentError, match=r"dt = 1000.*\(401 characters\)") as e:
        quadsim.Plant().step(np.zeros(4), 10**400)
    assert "0" * 100 not in str(e.value)


def test_four_threads_on_one_vector_env_get_a_busy_error_saying_what_to_do():
    pytest.importorskip("gymnasium")
    env = quadsim.gym.QuadVectorEnv(num_envs=4096, copy=False)
    env.reset(seed=0)
    actions = np.zeros((4096, 4), dtype=np.float32)
    errors = []
    start = threading.Barrier(4)

    def work():
        start.wait()
        for _ in range(30):
            try:
                env.step(actions)
            except Exception as e:  # noqa: BLE001 - collected and checked below
                errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors, "four threads stepping one env at once never overlapped"
    for e in errors:
        assert isinstance(e, quadsim.BusyError), repr(e)
        assert "Already borrowed" not in str(e)
        assert "its own env" in str(e) and "one thread" in str(e)


def test_the_vector_env_refuses_unknown_reset_options_by_name_and_a_mask_of_the_wrong_length():
    pytest.importorskip("gymnasium")
    env = quadsim.gym.QuadVectorEnv(num_envs=3)
    with pytest.raises(quadsim.ArgumentError, match=r"unknown option 'bogus'; allowed: 'reset_mask'"):
        env.reset(seed=0, options={"bogus": 1})
    with pytest.raises(quadsim.ArgumentError, match=r"unknown options 'a', 'b'"):
        env.reset(seed=0, options={"a": 1, "b": 2, "reset_mask": np.ones(3, bool)})
    for bad in (np.ones(2, bool), np.ones(4, bool), np.ones(3, np.int64), np.ones((3, 1), bool)):
        with pytest.raises(quadsim.ArgumentError, match=r"reset_mask.*shape \(3,\)"):
            env.reset(seed=0, options={"reset_mask": bad})


def test_a_reset_mask_resets_only_its_sub_environments():
    pytest.importorskip("gymnasium")
    env = quadsim.gym.QuadVectorEnv(num_envs=3)
    first, _ = env.reset(seed=5)
    for _ in range(20):
        moved, *_ = env.step(np.full((3, 4), 0.3, dtype=np.float32))
    obs, _ = env.reset(options={"reset_mask": np.array([False, True, False])})
    # Rows 0 and 2 keep their episodes; row 1 starts a new one.
    np.testing.assert_array_equal(obs[[0, 2]], moved[[0, 2]])
    assert not np.array_equal(obs[1], moved[1])
    # Reseeded with the mask: row 1 is the first observation of seed 5 + 1.
    obs, _ = env.reset(seed=5, options={"reset_mask": np.array([False, True, False])})
    np.testing.assert_array_equal(obs[1], first[1])
    np.testing.assert_array_equal(obs[[0, 2]], moved[[0, 2]])


def test_good_arguments_still_work(tmp_path: Path, result):
    # numpy scalars, os.PathLike paths, keys given as str.
    plant = quadsim.Plant()
    plant.step(np.full(4, 400.0), np.float64(0.001))
    plant.step([400, 400, 400, 400], 0.001)
    result.to_summary(tmp_path / "s.json")
    assert (tmp_path / "s.json").is_file()
    assert result["z"].shape == (len(result),)
    assert quadsim.Scenario(FIG5)["sim.duration"] == 10.0
    assert len(quadsim.channel_info("pid")) > 43
    assert quadsim.Controller("se3").kind == "se3"
