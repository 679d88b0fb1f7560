"""The shipped Foxglove layout (docs/foxglove/quadsim-layout.json) loads the
panels it names: its panel tree and its panel configurations name the same
panels, each of a kind it configures, and every topic, frame and message
path it references is in the MCAP file of a shipped scenario (and, in
test_live_view.py, among the live server's channels)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Dict, List, Set, Tuple

import pytest

from conftest import ROOT, mcap_decoded

LAYOUT = ROOT / "docs" / "foxglove" / "quadsim-layout.json"
# The panels the layout configures, and what each config must hold.
PANEL_KINDS = {"3D": {"topics", "followTf", "cameraState"}, "Plot": {"paths", "title"}}


def panel_ids(node) -> List[str]:
    """The panel ids of a react-mosaic tree (Foxglove's `layout` key)."""
    if isinstance(node, str):
        return [node]
    assert set(node) >= {"first", "second", "direction"}, node
    assert node["direction"] in ("row", "column"), node
    return panel_ids(node["first"]) + panel_ids(node["second"])


def references(layout: dict) -> Tuple[Set[str], List[Tuple[str, List[str]]], Set[str]]:
    """(topics, message paths as (topic, field path), frames) the layout names."""
    topics: Set[str] = set()
    paths: List[Tuple[str, List[str]]] = []
    frames: Set[str] = set()
    for pid, config in layout["configById"].items():
        kind = pid.split("!")[0]
        if kind == "3D":
            topics |= set(config["topics"])
            frames.add(config["followTf"])
            frames |= {k.split(":", 1)[1] for k in config.get("transforms", {}) if k.startswith("frame:")}
        elif kind == "Plot":
            for p in config["paths"]:
                topic, _, rest = p["value"].partition(".")
                topics.add(topic)
                paths.append((topic, rest.split(".")))
    return topics, paths, frames


def load_layout() -> dict:
    return json.loads(LAYOUT.read_text())


def test_the_layouts_panel_tree_and_configs_name_the_same_panels():
    layout = load_layout()
    assert set(layout) >= {"configById", "layout", "globalVariables", "userNodes"}
    ids = panel_ids(layout["layout"])
    assert len(ids) == len(set(ids)), ids
    assert set(ids) == set(layout["configById"]), (ids, list(layout["configById"]))
    kinds = {pid.split("!")[0] for pid in ids}
    assert kinds == set(PANEL_KINDS), kinds
    for pid, config in layout["configById"].items():
        missing = PANEL_KINDS[pid.split("!")[0]] - set(config)
        assert not missing, (pid, missing)
        if pid.startswith("Plot!"):
            for p in config["paths"]:
                assert p["enabled"] and p["value"].startswith("/"), p


@pytest.fixture(scope="module")
def mcap_messages(quad_cli: Path, tmp_path_factory) -> Dict[str, object]:
    pytest.importorskip("mcap.reader")
    pytest.importorskip("google.protobuf")
    out = tmp_path_factory.mktemp("layout")
    subprocess.run(
        [str(quad_cli), "run", str(ROOT / "scenarios" / "full-mission.toml"), "--out", str(out), "--format", "mcap", "--quiet"],
        check=True,
        cwd=ROOT,
    )
    first: Dict[str, object] = {}
    child_frames: Set[str] = set()
    for channel, message, value in mcap_decoded(out / "run.mcap"):
        if channel.topic == "/tf":
            child_frames |= set(value[k] for k in ("parent_frame_id", "child_frame_id"))
        if channel.topic not in first:
            first[channel.topic] = (channel.message_encoding, value)
    first["frames"] = child_frames
    return first


def test_every_topic_frame_and_message_path_of_the_layout_is_in_the_mcap(mcap_messages):
    topics, paths, frames = references(load_layout())
    missing = topics - set(mcap_messages)
    assert not missing, f"topics of the layout not in run.mcap: {sorted(missing)}"
    assert frames <= mcap_messages["frames"], (frames, mcap_messages["frames"])
    for topic, fields in paths:
        # The default encoding, the SDK's protobuf, decoded with the file's schema.
        encoding, value = mcap_messages[topic]
        assert encoding == "protobuf", (topic, encoding)
        for field in fields:
            assert field in value, f"{topic}.{'.'.join(fields)}: no {field!r} in {sorted(value)[:10]}..."
            value = value[field]
        assert isinstance(value, (int, float)), (topic, fields, value)
