"""`quadsim.run(..., live=True)` and the RL envs' `render_mode="foxglove"`
serve through the CLI's live server (quad-live): Foxglove's own client
library (npm @foxglove/ws-protocol, tests/python/live_client.cjs, the
helpers of test_live_view.py) receives the run's poses and states, equal
to its CSV rows at those times, and an env's steps as poses (issue 30,
item 1). Needs what test_live_view.py needs (node and the npm packages)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Dict, Tuple

import pytest

quadsim = pytest.importorskip("quadsim")

from test_live_view import CLIENT, NPM, SCENARIOS, client, columns, node, quaternion_zyx, rows_by_time  # noqa: F401,E402

from conftest import ROOT  # noqa: E402


def start_python(code: str) -> Tuple[subprocess.Popen, int]:
    """Runs `code` in a Python child; returns it and the live view's port
    (read from the first stderr line, as quad run --live prints it)."""
    proc = subprocess.Popen(
        [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT
    )
    line = proc.stderr.readline()
    assert "ws://127.0.0.1:" in line, f"no live address in {line!r}: {proc.stderr.read() if proc.poll() is not None else ''}"
    return proc, int(line.split("ws://127.0.0.1:")[1].split()[0])


def test_quadsim_run_live_serves_the_runs_poses_and_states(node: str, tmp_path: Path):
    csv_path = tmp_path / "run.csv"
    code = (
        "import quadsim\n"
        f"r = quadsim.run({str(SCENARIOS / 'fig5-outer-loop.toml')!r}, live=True, port=0, speed=4, live_linger=0)\n"
        f"r.to_csv({str(csv_path)!r})\n"
    )
    proc, port = start_python(code)
    viewer = client(node, port, "read", 20, ["/tf", "/quadsim/state"])
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    assert viewer.returncode == 0, viewer.stderr
    csv = columns(csv_path)
    at = rows_by_time(csv)
    got: Dict[str, list] = {"/tf": [], "/quadsim/state": []}
    for line in viewer.stdout.splitlines():
        m = json.loads(line)
        got[m["topic"]].append((int(m["log_time"]), m["message"]))
    for topic, messages in got.items():
        assert len(messages) > 100, f"{topic}: {len(messages)} messages ({viewer.stderr})"
    for ns, tf in got["/tf"]:
        i = at[ns]
        assert [tf["translation"][k] for k in "xyz"] == [csv[k][i] for k in "xyz"]
        q = quaternion_zyx(csv["roll"][i], csv["pitch"][i], csv["yaw"][i])
        assert all(abs(tf["rotation"][k] - v) < 1e-12 for k, v in zip("xyzw", q)), (tf, q)
    for ns, state in got["/quadsim/state"]:
        i = at[ns]
        for name, column in csv.items():
            assert state[name] == column[i], (name, ns)


def test_a_python_controllers_run_is_served_live_with_its_own_channels(node: str, tmp_path: Path):
    # docs/your-controller.md's PD (examples/controllers/pd.py): its signals
    # are channels of the view's /quadsim/state as of its run.csv.
    csv_path = tmp_path / "run.csv"
    code = (
        "import sys, quadsim\n"
        f"sys.path.insert(0, {str(ROOT / 'examples' / 'controllers')!r})\n"
        "from pd import PD\n"
        f"r = quadsim.run({str(SCENARIOS / 'fig5-outer-loop.toml')!r}, controller=PD(), live=True, port=0, "
        "speed=4, live_linger=0)\n"
        f"r.to_csv({str(csv_path)!r})\n"
    )
    proc, port = start_python(code)
    viewer = client(node, port, "read", 20, ["/quadsim/state"])
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert viewer.returncode == 0, viewer.stderr
    csv = columns(csv_path)
    assert "pd_e_z" in csv
    at = rows_by_time(csv)
    states = [json.loads(line)["message"] | {"ns": int(json.loads(line)["log_time"])} for line in viewer.stdout.splitlines()]
    assert len(states) > 100, viewer.stderr
    for state in states:
        i = at[state["ns"]]
        for name in ("x", "z", "pd_e_x", "pd_e_z"):
            assert state.get(name, 0.0) == csv[name][i], (name, state["ns"])


def test_the_live_options_are_checked_naming_them():
    with pytest.raises(quadsim.ArgumentError, match="speed"):
        quadsim.run(str(SCENARIOS / "fig3-inner-loop.toml"), live=True, speed=0)
    with pytest.raises(quadsim.ArgumentError, match="port"):
        quadsim.run(str(SCENARIOS / "fig3-inner-loop.toml"), live=True, port=70000)
    with pytest.raises(quadsim.ArgumentError, match="live=True"):
        quadsim.run(str(SCENARIOS / "fig3-inner-loop.toml"), port=0)


def test_an_env_in_render_mode_foxglove_streams_its_poses(node: str):
    # The env waits for a line on stdin (the viewer subscribed) before it
    # steps; it prints each step's time and position.
    code = (
        "import json, sys\n"
        "from quadsim.gym import HoverEnv\n"
        "env = HoverEnv(render_mode='foxglove', live_port=0, live_speed=5)\n"
        "env.reset(seed=3)\n"
        "sys.stdin.readline()\n"
        "steps = []\n"
        "for k in range(200):\n"
        "    env.step(env.hover_action)\n"
        "    position, _, _ = env.native.pose()\n"
        "    steps.append([round((k + 1) * env.dt * 1e9), *map(float, position)])\n"
        "env.close()\n"
        "print(json.dumps(steps))\n"
    )
    proc, port = start_python(code)
    viewer_proc = subprocess.Popen(
        [node, str(CLIENT), f"ws://127.0.0.1:{port}", "read", "12", "/tf"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, NODE_PATH=str(NPM)),
    )
    # Once subscribed (its stderr says so), let the env step.
    assert "subscribed /tf" in viewer_proc.stderr.readline()
    out, err = proc.communicate("go\n", timeout=60)
    assert proc.returncode == 0, err
    viewer_out, viewer_err = viewer_proc.communicate(timeout=60)
    steps = {ns: xyz for ns, *xyz in json.loads(out.splitlines()[-1])}
    poses = [json.loads(line) for line in viewer_out.splitlines()]
    assert poses, viewer_err
    matched = 0
    for m in poses:
        ns = int(m["log_time"])
        if ns in steps:
            assert [m["message"]["translation"][k] for k in "xyz"] == steps[ns]
            matched += 1
    assert matched > 10, (matched, len(poses))
