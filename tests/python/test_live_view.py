"""`quad run --live` and `quad replay` serve a run to Foxglove's own client
library (npm @foxglove/ws-protocol, the SDK's protobuf schemas decoded by
protobufjs; tests/python/live_client.cjs): the poses, scenes and states a
viewer receives are the run's CSV rows at those times, and a viewer that
subscribes, stops reading and disconnects leaves the run's files byte for
byte those of a run without the view (issue 30, item 1).

Needs node and the npm packages that scripts/test installs into target/npm
(@foxglove/ws-protocol, ws, protobufjs); without them these tests fail
saying so, unless QUADSIM_SKIP_LIVE_VIEW=1."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import time
from pathlib import Path
from typing import Dict, List, Tuple

import pytest

from conftest import ROOT, read_csv

NPM = Path(os.environ.get("QUADSIM_NPM", ROOT / "target" / "npm")) / "node_modules"
PACKAGES = ["@foxglove/ws-protocol", "ws", "protobufjs"]
CLIENT = Path(__file__).with_name("live_client.cjs")
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="module")
def node() -> str:
    exe = shutil.which("node")
    missing = [p for p in PACKAGES if not (NPM / p).is_dir()]
    if exe is None or missing:
        what = "node (Debian: apt-get install nodejs npm)" if exe is None else f"the npm packages {missing} in {NPM}"
        message = (
            f"the live-view tests need {what}: scripts/test installs them "
            f"(npm install --prefix target/npm @foxglove/ws-protocol@0.8.0 ws@8.23.4 protobufjs@8.8.1); "
            "QUADSIM_SKIP_LIVE_VIEW=1 skips these tests"
        )
        if os.environ.get("QUADSIM_SKIP_LIVE_VIEW"):
            pytest.skip(message)
        pytest.fail(message)
    return exe


def start_live(quad: Path, args: List[str]) -> Tuple[subprocess.Popen, int]:
    """Starts `quad` with --live on a free port; returns it and the port
    (read from its first stderr line)."""
    proc = subprocess.Popen([str(quad), *args], stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, cwd=ROOT)
    line = proc.stderr.readline()
    assert "ws://127.0.0.1:" in line, f"no live address in {line!r}"
    port = int(line.split("ws://127.0.0.1:")[1].split()[0])
    return proc, port


def client(node: str, port: int, mode: str, seconds: float, topics: List[str]) -> subprocess.CompletedProcess:
    env = dict(os.environ, NODE_PATH=str(NPM))
    return subprocess.run(
        [node, str(CLIENT), f"ws://127.0.0.1:{port}", mode, str(seconds), *topics],
        capture_output=True,
        text=True,
        env=env,
        timeout=seconds + 40,
    )


def quaternion_zyx(roll: float, pitch: float, yaw: float) -> Tuple[float, float, float, float]:
    sr, cr = math.sin(roll / 2), math.cos(roll / 2)
    sp, cp = math.sin(pitch / 2), math.cos(pitch / 2)
    sy, cy = math.sin(yaw / 2), math.cos(yaw / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def columns(path: Path) -> Dict[str, List[float]]:
    table = read_csv(path)
    return {name: [row[k] for row in table["rows"]] for k, name in enumerate(table["header"])}


def rows_by_time(csv: Dict[str, List[float]]) -> Dict[int, int]:
    return {round(t * 1e9): i for i, t in enumerate(csv["t"])}


def test_a_viewer_receives_the_runs_poses_scenes_and_states(quad_cli: Path, node: str, tmp_path: Path):
    out = tmp_path / "live"
    proc, port = start_live(
        quad_cli,
        ["run", str(SCENARIOS / "fig5-outer-loop.toml"), "--out", str(out), "--quiet", "--live", "--port", "0", "--speed", "4", "--live-linger", "0"],
    )
    viewer = client(node, port, "read", 20, ["/tf", "/quadsim/vehicle", "/quadsim/state"])
    assert proc.wait(timeout=60) == 0, proc.stderr.read()
    assert viewer.returncode == 0, viewer.stderr
    csv = columns(out / "run.csv")
    at = rows_by_time(csv)
    got: Dict[str, list] = {"/tf": [], "/quadsim/vehicle": [], "/quadsim/state": []}
    for line in viewer.stdout.splitlines():
        m = json.loads(line)
        got[m["topic"]].append((int(m["log_time"]), m["message"]))
    for topic, messages in got.items():
        assert len(messages) > 100, f"{topic}: {len(messages)} messages ({viewer.stderr})"

    for ns, tf in got["/tf"]:
        i = at[ns]  # every message is at a row's time
        assert (tf["parentFrameId"], tf["childFrameId"]) == ("world", "base_link")
        assert tf["timestamp"]["seconds"] * 1_000_000_000 + tf["timestamp"]["nanos"] == ns
        assert [tf["translation"][k] for k in "xyz"] == [csv[k][i] for k in "xyz"]
        q = quaternion_zyx(csv["roll"][i], csv["pitch"][i], csv["yaw"][i])
        assert all(abs(tf["rotation"][k] - v) < 1e-12 for k, v in zip("xyzw", q)), (tf, q)

    for ns, state in got["/quadsim/state"]:
        i = at[ns]
        for name, column in csv.items():
            assert state[name] == column[i], (name, ns)

    for ns, scene in got["/quadsim/vehicle"]:
        i = at[ns]
        vehicle, wind = scene["entities"]
        assert (vehicle["id"], vehicle["frameId"], vehicle["frameLocked"]) == ("vehicle", "base_link", True)
        assert (wind["id"], wind["frameId"]) == ("wind", "world")
        discs = vehicle["cylinders"]
        assert len(discs) == 4
        # ARCHITECTURE.md: rotor 1 at -l x_b, 2 at -l y_b, 3 at +l x_b, 4 at +l y_b.
        l = discs[2]["pose"]["position"]["x"]
        assert l > 0
        for disc, (dx, dy) in zip(discs, [(-1, 0), (0, -1), (1, 0), (0, 1)]):
            p = disc["pose"]["position"]
            assert (p["x"], p["y"]) == (dx * l, dy * l)
        # Shaded by speed: the faster rotor is the redder.
        speeds = [csv[f"w{k}"][i] for k in range(1, 5)]
        reds = [d["color"]["r"] - d["color"]["b"] for d in discs]
        fast, slow = speeds.index(max(speeds)), speeds.index(min(speeds))
        assert reds[fast] >= reds[slow]
        # The thrust arrow, when there is thrust.
        assert len(vehicle["arrows"]) == (1 if csv["u1"][i] > 0 else 0)


def test_a_stalled_viewer_leaves_the_files_byte_identical(quad_cli: Path, node: str, tmp_path: Path):
    scenario = str(SCENARIOS / "full-mission.toml")
    plain = tmp_path / "plain"
    subprocess.run([str(quad_cli), "run", scenario, "--out", str(plain), "--quiet"], check=True, cwd=ROOT)
    live = tmp_path / "live"
    start = time.monotonic()
    proc, port = start_live(
        quad_cli,
        ["run", scenario, "--out", str(live), "--quiet", "--live", "--port", "0", "--speed", "20", "--live-linger", "0"],
    )
    viewer = client(node, port, "stall", 1.0, [])
    assert proc.wait(timeout=60) == 0, proc.stderr.read()
    elapsed = time.monotonic() - start
    assert viewer.returncode == 0, viewer.stderr
    report = json.loads(viewer.stdout)
    assert report["stalled"] >= 1, viewer.stderr
    # The server dropped what the stalled viewer could not take (its queue
    # keeps the newest 1024 messages): seconds of sim time are missing
    # between two states it read (the stall was 20 s of sim time at 20x).
    assert report["gap"] > 2.0, report
    # 55 s of flight at 20x: about 2.8 s, whatever the viewer does.
    assert elapsed < 15, elapsed
    names = sorted(p.name for p in plain.iterdir())
    assert names == sorted(p.name for p in live.iterdir())
    for name in names:
        assert (plain / name).read_bytes() == (live / name).read_bytes(), name


def test_replay_serves_a_recorded_run(quad_cli: Path, node: str, tmp_path: Path):
    out = tmp_path / "run"
    subprocess.run([str(quad_cli), "run", str(SCENARIOS / "fig3-inner-loop.toml"), "--out", str(out), "--quiet", "--format", "mcap"], check=True, cwd=ROOT)
    proc, port = start_live(quad_cli, ["replay", str(out), "--live", "--port", "0", "--speed", "3", "--live-linger", "0"])
    viewer = client(node, port, "read", 20, ["/tf", "/quadsim/state"])
    assert proc.wait(timeout=60) == 0, proc.stderr.read()
    topics = {json.loads(line)["topic"] for line in viewer.stdout.splitlines()}
    assert topics == {"/tf", "/quadsim/state"}, viewer.stderr


def test_a_port_in_use_is_exit_4_naming_it(quad_cli: Path, tmp_path: Path):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        proc = subprocess.run(
            [str(quad_cli), "run", str(SCENARIOS / "fig3-inner-loop.toml"), "--out", str(tmp_path / "x"), "--quiet", "--live", "--port", str(port)],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=30,
        )
    assert proc.returncode == 4, proc.stderr
    assert f"127.0.0.1:{port}" in proc.stderr and "--port" in proc.stderr
    assert not (tmp_path / "x" / "run.csv").exists()


def test_the_live_server_serves_every_topic_of_the_shipped_layout(quad_cli: Path, node: str, tmp_path: Path):
    from test_foxglove_layout import load_layout, references

    proc, port = start_live(
        quad_cli,
        ["run", str(SCENARIOS / "full-mission.toml"), "--out", str(tmp_path / "run"), "--quiet", "--live", "--port", "0", "--live-linger", "0", "--speed", "20"],
    )
    viewer = client(node, port, "advertise", 10, [])
    assert proc.wait(timeout=60) == 0, proc.stderr.read()
    advertised = {c["topic"]: c for c in json.loads(viewer.stdout)["advertised"]}
    topics, _, _ = references(load_layout())
    assert topics <= set(advertised), sorted(topics - set(advertised))
    # Every topic is the SDK's protobuf, the plots' quadsim.State too (the
    # channels run.mcap is written through).
    assert advertised["/quadsim/state"]["encoding"] == "protobuf"
    assert advertised["/quadsim/state"]["schemaName"] == "quadsim.State"
    assert {c["encoding"] for c in advertised.values()} == {"protobuf"}
    assert advertised["/quadsim/vehicle"]["schemaName"] == "foxglove.SceneUpdate"
