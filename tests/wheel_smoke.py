"""The wheel's smoke test, run by scripts/test in a fresh venv with only
the wheel and gymnasium installed and no cargo or rustc on the PATH: a
Gymnasium env made before any import of quadsim, a scenario, a sweep.
Usage: wheel_smoke.py CHECKOUT."""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

root = Path(sys.argv[1]).resolve()
assert shutil.which("cargo") is None and shutil.which("rustc") is None, "Rust is on the PATH"

import gymnasium as gym  # noqa: E402

# The ids are there before quadsim is imported (the wheel's .pth hook).
assert "quadsim" not in sys.modules
env = gym.make("quadsim/Hover-v0")
assert env.spec is not None and env.spec.max_episode_steps == 500, env.spec

import quadsim  # noqa: E402

assert "site-packages" in quadsim.__file__, quadsim.__file__

r = quadsim.run(str(root / "scenarios" / "starter.toml"))
assert r.passed, r.summary
with tempfile.TemporaryDirectory() as out:
    r.to_csv(Path(out) / "run.csv")
    assert (Path(out) / "run.csv").stat().st_size > 0

s = quadsim.sweep(str(root / "scenarios" / "sweeps" / "robustness.toml"), runs=4)
assert len(s) == 4, len(s)

obs, info = env.reset(seed=1)
for _ in range(50):
    obs, reward, terminated, truncated, info = env.step(env.unwrapped.hover_action)
assert obs.shape == (22,) and not terminated
print(f"wheel smoke test: {quadsim.__file__}: run passed, a 4-run sweep, 50 env steps")
