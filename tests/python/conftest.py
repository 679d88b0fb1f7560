"""Shared fixtures of the Python binding tests (run with pytest from the
repository root, with quadsim installed: `pip install ./crates/quad-py`)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import Dict, List

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))


@pytest.fixture(scope="session")
def quad_cli() -> Path:
    """The `quad` binary (target/debug or target/release), built by
    `cargo build -p quad-cli`; the CLI comparisons skip without it."""
    env = os.environ.get("QUAD_CLI")
    candidates = [Path(env)] if env else [ROOT / "target" / "debug" / "quad", ROOT / "target" / "release" / "quad"]
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    pytest.skip("the quad CLI is not built: run `cargo build -p quad-cli` (or set QUAD_CLI)")


def run_cli(quad: Path, scenario: Path, out: Path, extra: List[str] = ()) -> subprocess.CompletedProcess:
    cmd = [str(quad), "run", str(scenario), "--out", str(out), "--format", "csv,summary", "--quiet", *extra]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode in (0, 1), f"{cmd} exited {proc.returncode}: {proc.stderr}"
    return proc


def read_csv(path: Path) -> Dict[str, List[float]]:
    """Reads a quadsim CSV with Python's float(): the writer prints the
    shortest decimal that parses back to the same f64, so this is exact."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [[float(v) for v in line.split(",")] for line in f if line.strip()]
    return {"header": header, "rows": rows}  # type: ignore[dict-item]


def mcap_decoded(path: Path):
    """Every message of the MCAP file at `path`, in file order, as
    `(channel, message, value)`: `value` the message as a dict, JSON
    parsed or protobuf decoded with the schema the file holds (every field,
    defaults too, times as {sec, nsec}; scripts/check_mcap.py's decoding)."""
    import sys

    from mcap.reader import make_reader

    sys.path.insert(0, str(ROOT / "scripts"))
    from check_mcap import proto_to_json, protobuf_decoder

    decoders = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            if channel.message_encoding == "json":
                yield channel, message, __import__("json").loads(message.data)
                continue
            assert channel.message_encoding == "protobuf", channel.message_encoding
            if schema.id not in decoders:
                decoders[schema.id] = protobuf_decoder(schema)
            yield channel, message, proto_to_json(decoders[schema.id](message.data))


def rotorpy_vehicle(base: dict, vehicle: dict) -> dict:
    """A copy of RotorPy's vehicle dict `base` (rotorpy/vehicles/*_params.py)
    with quadsim's `[vehicle]` mass, inertia, rotor coefficients and limits,
    and its rotors placed as ARCHITECTURE.md's "+" (rotor 1 on -x, turning
    as RotorPy's `rotor_directions` say); the tests against RotorPy add the
    keys of what they compare."""
    import copy

    import numpy as np

    p = copy.deepcopy(base)
    ixx, iyy, izz = vehicle["inertia"]
    arm = vehicle["arm_length"]
    p.update(
        {
            "mass": vehicle["mass"],
            "Ixx": ixx,
            "Iyy": iyy,
            "Izz": izz,
            "Ixy": 0.0,
            "Ixz": 0.0,
            "Iyz": 0.0,
            "num_rotors": 4,
            "rotor_pos": {
                "r1": np.array([-arm, 0.0, 0.0]),
                "r2": np.array([0.0, -arm, 0.0]),
                "r3": np.array([arm, 0.0, 0.0]),
                "r4": np.array([0.0, arm, 0.0]),
            },
            "rotor_directions": np.array([-1, 1, -1, 1]),
            "k_eta": vehicle["thrust_coefficient"],
            "k_m": vehicle["torque_coefficient"],
            "rotor_speed_min": vehicle["rotor_speed_min"],
            "rotor_speed_max": vehicle["rotor_speed_max"],
        }
    )
    return p
