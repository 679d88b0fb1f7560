"""The examples folder runs as examples/README.md says: the quickstart
notebook executes headless (nbclient), the shipped hover policy passes the
hover criterion of docs/rl.md from numpy alone and writes a valid MCAP file
and a plot, and the ES training script runs (a two-generation smoke run)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

EXAMPLES = ROOT / "examples"
NOTEBOOK = EXAMPLES / "quickstart.ipynb"
POLICY = EXAMPLES / "hover_policy.json"


# Runs a script with torch made unimportable (an `import torch` anywhere in
# it raises ImportError), whether or not torch is installed.
WITHOUT_TORCH = "import runpy, sys; sys.modules['torch'] = None; sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__')"


def run(args, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {**os.environ, "MPLBACKEND": "Agg", "RAYON_NUM_THREADS": "1"}
    cmd = [sys.executable, "-c", WITHOUT_TORCH, *map(str, args)]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def test_the_notebook_is_committed_without_outputs():
    nbformat = pytest.importorskip("nbformat")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, "the notebook has no code cells"
    assert all(c.outputs == [] and c.execution_count is None for c in code), "strip the notebook's outputs before committing"


def test_the_quickstart_notebook_runs_headless(monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("RAYON_NUM_THREADS", "2")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    # Jupyter starts a notebook in its own folder; so does this.
    nbclient.NotebookClient(nb, timeout=180, kernel_name="python3", resources={"metadata": {"path": str(EXAMPLES)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "full-mission: PASS" in text
    assert re.search(r"robustness: 64 runs, success rate \d+%", text)
    images = [o for o in outputs if o.output_type == "display_data" and "image/png" in o.get("data", {})]
    assert len(images) >= 6, f"{len(images)} figures shown, expected the 6 plots"


def test_the_hover_policy_file_is_small_and_says_how_it_was_made():
    doc = json.loads(POLICY.read_text())
    assert doc["format"] == "quadsim-hover-policy/1"
    assert POLICY.stat().st_size < 16_000, "a few KB"
    assert doc["training"]["command"].startswith("python3 examples/train_hover_es.py")
    assert isinstance(doc["training"]["seed"], int) and doc["training"]["env_steps"] > 0
    assert doc["env"] == {"id": "quadsim/Hover-v0", "kwargs": {"action_mode": "attitude"}, "episode_steps": 500}
    assert doc["evaluation"]["episodes"] == 100 and doc["evaluation"]["passed"]


def test_the_hover_policy_hovers_from_numpy_alone_and_writes_its_mcap_and_plot(tmp_path):
    proc = run([EXAMPLES / "fly_hover_policy.py"], cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    m = re.search(r"hover criterion: (\d+) of 100 episodes succeed", proc.stdout)
    assert m, proc.stdout
    successes = int(m.group(1))
    assert successes >= 95, proc.stdout
    # The count stored beside the weights is the one flown here: the
    # evaluation is deterministic.
    assert successes == json.loads(POLICY.read_text())["evaluation"]["successes"]

    out = tmp_path / "out" / "hover-policy"  # the default, relative to the current folder
    mcap_file, png = out / "hover.mcap", out / "hover.png"
    from mcap.reader import make_reader

    with open(mcap_file, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        counts = {c.topic: summary.statistics.channel_message_counts[c.id] for c in summary.channels.values()}
        states = [json.loads(m.data) for _, ch, m in reader.iter_messages(topics=["/quadsim/state"])]
    assert counts["/quadsim/state"] == counts["/tf"] == 501
    assert {"/reference/pose", "/reference/path", "/path"} <= set(counts)
    assert states[-1]["t"] == pytest.approx(5.0) and states[-1]["distance"] < 0.1
    # The same checks as a run's run.mcap: the published Foxglove schemas
    # byte for byte, every message valid.
    pytest.importorskip("jsonschema")
    check = run([ROOT / "scripts" / "check_mcap.py", mcap_file, "--quiet"], cwd=ROOT)
    assert check.returncode == 0, check.stdout + check.stderr

    import matplotlib.image

    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    height, width, _ = matplotlib.image.imread(png).shape
    assert width > 400 and height > 300


def test_the_fly_script_refuses_bad_arguments(tmp_path):
    proc = run([EXAMPLES / "fly_hover_policy.py", "--policy", tmp_path / "missing.json"], cwd=tmp_path)
    assert proc.returncode != 0 and "missing.json: no such file" in proc.stderr
    (tmp_path / "bad.json").write_text('{"format": "something else"}')
    proc = run([EXAMPLES / "fly_hover_policy.py", "--policy", tmp_path / "bad.json"], cwd=tmp_path)
    assert proc.returncode != 0 and "not a hover policy" in proc.stderr
    proc = run([EXAMPLES / "fly_hover_policy.py", "--episodes", "0"], cwd=tmp_path)
    assert proc.returncode == 2 and "--episodes 0: must be positive" in proc.stderr


def test_the_training_script_runs_and_its_policy_flies(tmp_path):
    out = tmp_path / "policy.json"
    args = ["--generations", "2", "--population", "4", "--episodes", "2", "--eval-every", "1", "--out", out]
    proc = run([EXAMPLES / "train_hover_es.py", *args], cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "gen    2" in proc.stdout and "hover criterion (held-out seeds" in proc.stdout
    doc = json.loads(out.read_text())
    assert doc["policy"]["parameters"] == 22 * 4 + 4
    assert doc["training"]["generations_run"] == 2 and doc["training"]["env_steps"] == 2 * 4 * 2 * 500
    # An untrained policy: the fly script evaluates it and says it fails.
    fly = run([EXAMPLES / "fly_hover_policy.py", "--policy", out, "--episodes", "10", "--no-outputs"], cwd=tmp_path)
    assert fly.returncode == 1 and "FAIL" in fly.stdout, fly.stdout + fly.stderr
    bad = run([EXAMPLES / "train_hover_es.py", "--population", "3", "--out", out], cwd=tmp_path)
    assert bad.returncode == 2 and "--population 3: must be even" in bad.stderr
    bad = run([EXAMPLES / "train_hover_es.py", "--out", tmp_path / "no-such-folder" / "p.json"], cwd=tmp_path)
    assert bad.returncode == 2 and "does not exist" in bad.stderr
