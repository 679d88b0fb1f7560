"""The CLI's MCAP files, in both `output.mcap_encoding`s, pass the official
reader (PyPI `mcap`), and their foxglove.* messages conform to Foxglove's
published JSON schemas (scripts/check_mcap.py, which validates with
`jsonschema`; protobuf messages decoded with `protobuf` from the schemas
the file holds). Every message of the default (protobuf) file decodes, and
its poses and states are the run's CSV rows at their times."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

pytest.importorskip("mcap")
pytest.importorskip("jsonschema")
pytest.importorskip("google.protobuf")


@pytest.mark.parametrize("encoding", ["protobuf", "json"])
@pytest.mark.parametrize("scenario", ["fig5-outer-loop", "full-mission"])
def test_cli_mcap_passes_the_official_reader_and_the_foxglove_schemas(quad_cli: Path, scenario: str, encoding: str, tmp_path: Path):
    proc = subprocess.run(
        [str(quad_cli), "run", str(ROOT / "scenarios" / f"{scenario}.toml"), "--out", str(tmp_path), "--format", "mcap", "--quiet",
         "--set", f'output.mcap_encoding="{encoding}"'],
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


def test_every_protobuf_message_decodes_to_the_runs_csv_rows(quad_cli: Path, tmp_path: Path):
    import math

    from conftest import mcap_decoded, read_csv

    proc = subprocess.run(
        [str(quad_cli), "run", str(ROOT / "scenarios" / "fig5-outer-loop.toml"), "--out", str(tmp_path), "--format", "csv,mcap", "--quiet"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    table = read_csv(tmp_path / "run.csv")
    header = table["header"]
    rows = {round(r[0] * 1e9): r for r in table["rows"]}
    col = {name: k for k, name in enumerate(header)}

    def quaternion_zyx(roll: float, pitch: float, yaw: float):
        sr, cr = math.sin(roll / 2), math.cos(roll / 2)
        sp, cp = math.sin(pitch / 2), math.cos(pitch / 2)
        sy, cy = math.sin(yaw / 2), math.cos(yaw / 2)
        return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)

    counts: dict = {}
    for channel, message, value in mcap_decoded(tmp_path / "run.mcap"):
        assert channel.message_encoding == "protobuf", channel.topic
        topic = channel.topic
        counts[topic] = counts.get(topic, 0) + 1
        row = rows[message.log_time]  # every message is at a row's time
        if topic == "/tf":
            assert [value["translation"][k] for k in "xyz"] == [row[col[k]] for k in "xyz"]
            q = quaternion_zyx(row[col["roll"]], row[col["pitch"]], row[col["yaw"]])
            assert all(abs(value["rotation"][k] - v) < 1e-12 for k, v in zip("xyzw", q)), (value, q)
            assert value["timestamp"]["sec"] * 10**9 + value["timestamp"]["nsec"] == message.log_time
        elif topic == "/reference/pose":
            pose = value["pose"]
            assert [pose["position"][k] for k in "xyz"] == [row[col[f"{k}_ref"]] for k in "xyz"]
            q = quaternion_zyx(row[col["roll_ref"]], row[col["pitch_ref"]], row[col["yaw_ref"]])
            assert all(abs(pose["orientation"][k] - v) < 1e-12 for k, v in zip("xyzw", q))
        elif topic == "/quadsim/state":
            # Every channel, bit for bit (the CSV's numbers round-trip).
            assert list(value) == header
            assert [value[name] for name in header] == row
        elif topic in ("/path", "/reference/path"):
            assert value["frame_id"] == "world" and value["poses"]
            last = value["poses"][-1]["position"]
            if topic == "/path":
                assert [last[k] for k in "xyz"] == [row[col[k]] for k in "xyz"]
        else:
            assert topic == "/quadsim/vehicle", topic
            assert [e["id"] for e in value["entities"]] == ["vehicle", "wind"]
    # 100 Hz per-row topics over the run (output.mcap_rate), 20 paths, one reference path.
    assert counts["/tf"] == counts["/quadsim/state"] == counts["/reference/pose"] > 1000
    assert counts["/path"] == 20 and counts["/reference/path"] == 1
