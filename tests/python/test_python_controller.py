"""A Python controller in quadsim's loop (quadsim.run(controller=)): it
flies through the scenario's loop, guidance, evaluation and writers, its
signals are logged as channels, and a bad one ends the run with a clear
error (the controller, the simulated time, what was wrong), never a crash.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import signal
import sys
import threading
import time

import numpy as np
import pytest

import quadsim
from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples" / "controllers"))
from pd import PD  # noqa: E402

FIG5 = str(ROOT / "scenarios" / "fig5-outer-loop.toml")
FULL = str(ROOT / "scenarios" / "full-mission.toml")
STARTER = str(ROOT / "scenarios" / "starter.toml")


class Hover:
    """quadsim's interface at one rate: four rotor speeds."""

    def __init__(self, speed: float = 226.0) -> None:
        self.speed = speed
        self.calls = 0

    def update(self, t, measurement, setpoint):
        self.calls += 1
        return [self.speed] * 4


def test_the_pd_flies_the_full_mission_and_passes():
    r = quadsim.run(FULL, controller=PD())
    assert r.passed, r.failures
    assert r.termination == "landed"
    assert r.controller == "pd:PD"
    assert r.telemetry_columns == ["pd_e_x", "pd_e_y", "pd_e_z"]
    # Its signals are the position errors it saw (measured, noisy).
    e = r["pd_e_z"]
    assert np.max(np.abs(e)) < 0.5 and np.any(e != 0.0)


def test_signals_are_logged_in_csv_mcap_summary_and_result(tmp_path):
    r = quadsim.run(FIG5, controller=PD(), sim__duration=2.0)
    r.to_csv(tmp_path / "run.csv")
    r.to_mcap(tmp_path / "run.mcap")
    r.to_summary(tmp_path / "summary.json")
    header = (tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    i = header.index("wind_z")
    assert header[i + 1 : i + 4] == ["pd_e_x", "pd_e_y", "pd_e_z"]
    assert r.columns == header
    # run.mcap's /quadsim/state (protobuf, at the MCAP's rate) holds the
    # signals of the CSV's rows at its times, value for value.
    from quadsim.plot.log import load

    state = load(tmp_path / "run.mcap")
    csv = load(tmp_path / "run.csv")
    rows = np.searchsorted(csv["t"], state["t"])
    assert len(state) > 100 and np.array_equal(csv["t"][rows], state["t"])
    for name in ("pd_e_x", "pd_e_y", "pd_e_z"):
        assert name in state and np.array_equal(state[name], csv[name][rows]), name
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["metrics"] == r.summary["metrics"]
    # A pickled result keeps the controller's channels.
    again = pickle.loads(pickle.dumps(r))
    assert again.columns == r.columns and again.controller == "pd:PD"
    assert np.array_equal(again.data, r.data)


def test_both_rates_and_the_set_point_the_built_ins_see():
    seen = {"outer": 0, "inner": 0, "modes": set(), "times": []}

    class TwoRate:
        def update_outer(self, t, measurement, setpoint):
            seen["outer"] += 1
            seen["modes"].add(setpoint.mode)
            assert measurement.shape == (12,) and measurement.dtype == np.float64
            assert setpoint.position.shape == (3,) and setpoint.attitude is None
            self.target = setpoint.position

        def update_inner(self, t, measurement):
            seen["inner"] += 1
            seen["times"].append(t)
            return {"rotor_speeds": np.full(4, 226.0)}

    r = quadsim.run(FIG5, controller=TwoRate(), sim__duration=1.0)
    # 200 Hz outer, 1 kHz inner over 1 s (and the last tick).
    assert seen["outer"] == 201 and seen["inner"] == 1001
    assert seen["modes"] == {"position"}
    assert seen["times"][:3] == [0.0, 0.001, 0.002]
    assert len(r) == 1001


def test_thrust_and_moments_go_through_quadsim_s_allocation():
    hover = 0.65 * 9.8

    class Thrust:
        def update(self, t, m, sp):
            return {"thrust": hover, "moments": [0.0, 0.0, 0.0]}

    r = quadsim.run(FIG5, controller=Thrust(), sim__duration=0.5)
    assert np.allclose(r.u[-1], [hover, 0, 0, 0], atol=1e-12)
    w = math.sqrt(hover / (4 * 3.13e-5))
    assert np.allclose(r.rotor_commands[-1], w)


# Bad controllers: each ends the run with a ControllerError naming the
# controller, the simulated time and what was wrong.


class Raises:
    def update(self, t, m, sp):
        if t >= 0.25:
            raise ValueError("gain schedule ran out")
        return [226.0] * 4


class ReturnsNan:
    def update(self, t, m, sp):
        return [226.0, float("nan"), 226.0, 226.0] if t >= 0.5 else [226.0] * 4


class ReturnsInf:
    def update(self, t, m, sp):
        return {"thrust": float("inf"), "moments": [0, 0, 0]}


class WrongShape:
    def update(self, t, m, sp):
        return np.zeros(3)


class WrongKeys:
    def update(self, t, m, sp):
        return {"rotor_speed": [226.0] * 4}


class WrongAbstraction:
    def update(self, t, m, sp):
        return {"thrust": 6.0, "attitude": [0.0, 0.0, 0.0]}


class UndeclaredSignal:
    channels = ("a",)

    def update(self, t, m, sp):
        return {"rotor_speeds": [226.0] * 4, "signals": {"b": 1.0}}


class Slow:
    def update(self, t, m, sp):
        if t >= 0.1:
            time.sleep(0.05)
        return [226.0] * 4


@pytest.mark.parametrize(
    "controller, says, time_s, cause",
    [
        (Raises(), "update raised ValueError: gain schedule ran out", 0.25, ValueError),
        (ReturnsNan(), "not finite", 0.5, None),
        (ReturnsInf(), "thrust and moments [inf, 0.0, 0.0, 0.0]: not finite", 0.0, None),
        (WrongShape(), "expected 4 numbers", 0.0, None),
        (WrongKeys(), 'the key "rotor_speed"', 0.0, None),
        (WrongAbstraction(), 'the key "attitude"', 0.0, None),
        (UndeclaredSignal(), "signal 'b', which its `channels` do not declare", 0.0, None),
    ],
)
def test_a_bad_controller_ends_the_run_with_a_clear_error(controller, says, time_s, cause):
    with pytest.raises(quadsim.ControllerError) as e:
        quadsim.run(FIG5, controller=controller, sim__duration=2.0)
    message = str(e.value)
    name = type(controller).__qualname__
    assert f"controller `test_python_controller:{name}` at t = {time_s:.3f} s" in message, message
    assert says in message, message
    assert isinstance(e.value, quadsim.SimulationError)
    if cause is None:
        assert e.value.__cause__ is None
    else:
        assert isinstance(e.value.__cause__, cause)
        # The controller's own traceback is kept.
        assert e.value.__cause__.__traceback__ is not None
        import traceback

        frames = traceback.extract_tb(e.value.__cause__.__traceback__)
        assert frames[-1].name == "update"


def test_a_slow_controller_exceeds_its_timeout():
    with pytest.raises(quadsim.ControllerError, match=r"at t = 0\.100 s: update took 0\.0\d\d s, longer than the timeout of 0\.020 s"):
        quadsim.run(FIG5, controller=Slow(), timeout=0.02, sim__duration=1.0)


def test_a_controller_without_an_update_and_bad_channels_are_refused_before_the_run():
    with pytest.raises(quadsim.ArgumentError, match="expected an object with `update"):
        quadsim.run(FIG5, controller=object())

    class BadChannels:
        channels = ("x",)

        def update(self, t, m, sp):
            return [0.0] * 4

    with pytest.raises(quadsim.ArgumentError, match="one of quadsim's own channels"):
        quadsim.run(FIG5, controller=BadChannels())
    with pytest.raises(quadsim.ArgumentError, match="timeout"):
        quadsim.run(FIG5, controller=Hover(), timeout=-1)


def best_of_three(fly) -> float:
    """How long after a SIGINT at 0.3 s `fly` raised KeyboardInterrupt, s:
    the best of up to three tries. NOTE: on a loaded 2-core machine one try
    can lose its core for longer than the bound; the mechanism is what is
    measured (as tests/python/test_interrupt.py does)."""
    tries = []
    for _ in range(3):
        timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        start = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            fly()
        tries.append(time.perf_counter() - start - 0.3)
        timer.cancel()
        if tries[-1] < 0.1:
            break
    return min(tries)


def test_ctrl_c_stops_a_blocked_controller_within_100_ms():
    class Blocks:
        def update(self, t, m, sp):
            if t >= 0.5:
                time.sleep(1000.0)
            return [226.0] * 4

    late = best_of_three(lambda: quadsim.run(FIG5, controller=Blocks(), sim__duration=5.0))
    assert late < 0.1, f"stopped {late * 1000:.0f} ms after the signal"


def test_ctrl_c_stops_a_busy_controller_within_100_ms():
    late = best_of_three(lambda: quadsim.run(
        STARTER, controller=PD(), **{"sim.duration": 10_000.0, "mission[1].duration": 10_000.0, "output.decimation": 100}))
    assert late < 0.1, f"stopped {late * 1000:.0f} ms after the signal"


def test_the_gil_is_released_between_calls():
    """Another Python thread runs while the loop flies (the GIL is held
    only for the controller's calls)."""
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    quadsim.run(FIG5, controller=Hover(), sim__duration=10.0)
    stop.set()
    thread.join()
    assert len(ticks) > 5


# `python -m quadsim run/sweep --controller module:Class`: the documented
# exit codes, the controller's traceback, no partial files.

import subprocess  # noqa: E402

BAD = '''
import time

class Raises:
    def update(self, t, m, sp):
        if t > 0.1:
            raise ZeroDivisionError("the gain was zero")
        return [226.0] * 4

class Blocks:
    def update(self, t, m, sp):
        if t > 0.1:
            print("blocking", flush=True)
            time.sleep(1000.0)
        return [226.0] * 4
'''


def cli(args, cwd, **kw):
    return subprocess.run([sys.executable, "-m", "quadsim", *args], cwd=cwd, capture_output=True, text=True, **kw)


def test_cli_run_passes_fails_and_refuses_with_the_documented_codes(tmp_path):
    pd_dir = ROOT / "examples" / "controllers"
    ok = cli(["run", FULL, "--controller", "pd:PD", "--out", str(tmp_path / "ok"), "--quiet"], pd_dir)
    assert ok.returncode == 0, ok.stderr
    assert sorted(p.name for p in (tmp_path / "ok").iterdir()) == ["run.csv", "run.mcap", "summary.json"]
    summary = json.loads((tmp_path / "ok" / "summary.json").read_text())
    assert summary["passed"] and summary["termination"]["reason"] == "landed"
    failed = cli(["run", FIG5, "--controller", "pd:PD", "--set", "pass.max_position_error=0.01", "--out", str(tmp_path / "f")], pd_dir)
    assert failed.returncode == 1 and "FAILED" in failed.stdout
    bad = cli(["run", FIG5, "--controller", "pd:Nope", "--out", str(tmp_path / "b")], pd_dir)
    assert bad.returncode == 2 and "module 'pd' has no 'Nope'" in bad.stderr
    bad_arg = cli(["run", FIG5, "--controller", "pd:PD", "--controller-arg", "gain=3", "--out", str(tmp_path / "b")], pd_dir)
    assert bad_arg.returncode == 2 and "gain" in bad_arg.stderr
    assert not (tmp_path / "b").exists()


def test_cli_run_of_a_controller_that_raises_prints_its_traceback_and_writes_nothing(tmp_path):
    (tmp_path / "bad.py").write_text(BAD)
    out = tmp_path / "out"
    p = cli(["run", FIG5, "--controller", "bad:Raises", "--out", str(out)], tmp_path)
    assert p.returncode == 3, p.stderr
    assert "ZeroDivisionError: the gain was zero" in p.stderr and 'bad.py", line' in p.stderr
    assert "controller `bad:Raises` at t = 0.101 s: update raised ZeroDivisionError" in p.stderr
    assert not out.exists()


def test_cli_ctrl_c_of_a_blocked_controller_exits_130_at_once_with_no_file(tmp_path):
    (tmp_path / "bad.py").write_text(BAD)
    out = tmp_path / "out"
    p = subprocess.Popen(
        [sys.executable, "-m", "quadsim", "run", FIG5, "--controller", "bad:Blocks", "--out", str(out)],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    assert p.stdout.readline().strip() == "blocking"
    p.send_signal(signal.SIGINT)
    start = time.perf_counter()
    _, err = p.communicate(timeout=10)
    assert time.perf_counter() - start < 0.5
    assert p.returncode == 130, err
    assert "interrupted: no file written" in err
    assert not out.exists()


def test_cli_sweep_writes_the_rows_of_quadsim_sweep(tmp_path):
    pd_dir = ROOT / "examples" / "controllers"
    robustness = str(ROOT / "scenarios" / "sweeps" / "robustness.toml")
    sets = ["--set", "sim.duration=1.0"]
    p = cli(["sweep", robustness, "--controller", "pd:PD", "--runs", "6", "--workers", "2", *sets, "--out", str(tmp_path), "--quiet"], pd_dir)
    assert p.returncode == 0, p.stderr
    local = quadsim.sweep(robustness, runs=6, overrides=["sim.duration=1.0"], controller=PD, progress=False)
    local.to_csv(tmp_path / "local.csv")
    assert (tmp_path / "runs.csv").read_text() == (tmp_path / "local.csv").read_text()


# A scenario that names its controller: `controller.kind = "python"`.

NAMED = """
name = "named"
[sim]
duration = 2.0
[initial]
position = [0.0, 0.0, 1.0]
rotors = "hover"
[controller]
kind = "python"
entry = "pd:PD"
args = { tilt_max = 0.5, kp = [2.0, 2.0, 12.0] }
[[mission]]
type = "hover"
duration = 2.0
"""


def test_a_scenario_names_its_python_controller(tmp_path):
    r = quadsim.run(NAMED)
    assert r.controller == "pd:PD" and r.passed
    path = tmp_path / "named.toml"
    path.write_text(NAMED)
    p = cli(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"], ROOT / "examples" / "controllers")
    assert p.returncode == 0, p.stderr
    with pytest.raises(quadsim.ScenarioError, match='controller.entry.*must be "module:Class"'):
        quadsim.run(NAMED.replace('"pd:PD"', '"pd"'))
    with pytest.raises(quadsim.ScenarioError, match="`controller.gains` is not a key of a `kind = .python.` controller"):
        quadsim.run(NAMED.replace("[controller]", "[controller]\ngains = 1"))
    with pytest.raises(quadsim.ArgumentError, match="'pd:PD'.*unexpected keyword argument 'gain'"):
        quadsim.run(NAMED.replace("tilt_max = 0.5", "gain = 0.5"))


def test_the_quad_binary_refuses_a_python_controller_and_says_what_to_run(tmp_path, quad_cli):
    path = tmp_path / "named.toml"
    path.write_text(NAMED)
    p = subprocess.run([str(quad_cli), "run", str(path), "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert p.returncode == 2
    assert 'controller.kind = "python" (controller.entry = "pd:PD")' in p.stderr
    assert f"python -m quadsim run {path}" in p.stderr
    assert not (tmp_path / "out").exists()
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('[sweep]\nname = "s"\nscenario = "named.toml"\nruns = 2\n[[sweep.parameter]]\nkey = "vehicle.mass"\ndistribution = "uniform"\nlow = 0.6\nhigh = 0.7\n')
    p = subprocess.run([str(quad_cli), "sweep", str(sweep), "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert p.returncode == 2 and f"python -m quadsim sweep {sweep}" in p.stderr
    # quadsim's sweep flies it, building the named controller for each run.
    s = quadsim.sweep(str(sweep), progress=False)
    assert len(s) == 2 and all(s.passed)


def test_compare_controllers_prints_a_python_controller_beside_the_built_ins():
    p = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "compare-controllers"), "--runs", "4", "--controller", "pd:PD"],
        cwd=ROOT / "examples" / "controllers", capture_output=True, text=True, timeout=900,
    )
    assert p.returncode == 0, p.stderr
    rows = [line for line in p.stdout.splitlines() if line.startswith("| pd:PD |")]
    assert len(rows) == 3, p.stdout  # robustness, failure boundaries, tracking
    for builtin in ("SMC, tuned", "PID (PX4-style)", "SE(3) (Lee et al.)"):
        assert p.stdout.count(f"| {builtin} |") == 3
