"""The Python snippets and the shell commands of README.md and docs/*.md
run as written.

Every ```python block of a page runs, in order, in one namespace per page
(a later block may use what an earlier one made), in a fresh folder that
holds the repository's `scenarios` (the snippets' paths are relative to the
repository root, where a reader runs them). A block with an
`if __name__ == "__main__":` guard is a script: it runs as one, in its own
interpreter, as a reader pasting it into a file would. A comment line
`<!-- not run: why -->` right before a block skips it (said in the test's
output); `<!-- needs: module -->` skips it when the module is not installed.

The ```sh blocks of a page run the same way: concatenated, in order, in one
bash session (`set -euo pipefail`), in such a folder, with the `quad` under
test and this interpreter's `python3` first on the PATH (the docs assume
`quad` installed, `cargo install --path crates/quad-cli`).
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import List, NamedTuple

import pytest

from conftest import ROOT

BLOCK = re.compile(r"(?:<!--\s*(?P<marker>[^>]*?)\s*-->\s*\n)?```(?P<lang>python|sh)\n(?P<code>.*?)^```", re.S | re.M)
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


class Snippet(NamedTuple):
    line: int
    code: str
    marker: str


def snippets(page: Path, lang: str) -> List[Snippet]:
    text = page.read_text()
    return [
        Snippet(text.count("\n", 0, m.start("code")) + 1, m.group("code"), (m.group("marker") or "").strip())
        for m in BLOCK.finditer(text)
        if m.group("lang") == lang
    ]


PAGES_WITH_SNIPPETS = [p for p in PAGES if snippets(p, "python")]
PAGES_WITH_COMMANDS = [p for p in PAGES if snippets(p, "sh")]


def test_every_page_with_snippets_is_collected():
    assert {"README.md", "python.md"} <= {p.name for p in PAGES_WITH_SNIPPETS}
    assert {"README.md", "reproduction.md"} <= {p.name for p in PAGES_WITH_COMMANDS}


def skip_reason(s: Snippet) -> str:
    """Why a snippet is not run ("" when it is)."""
    if s.marker.startswith("not run:"):
        return s.marker
    if s.marker.startswith("needs:"):
        module = s.marker.split(":", 1)[1].strip()
        if importlib.util.find_spec(module) is None:
            return f"needs {module}, not installed"
    return ""


@pytest.mark.parametrize("page", PAGES_WITH_SNIPPETS, ids=lambda p: p.name)
def test_the_python_snippets_of_a_page_run_as_written(page: Path, tmp_path: Path, monkeypatch):
    os.symlink(ROOT / "scenarios", tmp_path / "scenarios")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "docs_snippet"}
    skipped = []
    for s in snippets(page, "python"):
        where = f"{page.relative_to(ROOT)}:{s.line}"
        if skip_reason(s):
            skipped.append(f"{where} ({skip_reason(s)})")
            continue
        if 'if __name__ == "__main__":' in s.code:
            script = tmp_path / f"snippet_{s.line}.py"
            script.write_text(s.code)
            proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600)
            assert proc.returncode == 0, f"{where}: the script exited {proc.returncode}:\n{proc.stderr[-3000:]}"
            continue
        try:
            exec(compile(s.code, where, "exec"), namespace)
        except Exception as e:  # the page's line in the message, not this file's
            raise AssertionError(f"{where}: {type(e).__name__}: {e}") from e
    if skipped:
        print("not run:", *skipped, sep="\n  ")


@pytest.mark.parametrize("page", PAGES_WITH_COMMANDS, ids=lambda p: p.name)
def test_the_shell_commands_of_a_page_run_as_written(page: Path, tmp_path: Path, quad_cli: Path):
    os.symlink(ROOT / "scenarios", tmp_path / "scenarios")
    run = [s for s in snippets(page, "sh") if not skip_reason(s)]
    assert run, f"{page.name}: every block is skipped"
    script = "set -euo pipefail\n" + "".join(f"# {page.name}:{s.line}\n{s.code}" for s in run)
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("CI", None)
    env["PATH"] = os.pathsep.join([str(quad_cli.parent), str(Path(sys.executable).parent), env.get("PATH", "")])
    proc = subprocess.run(["bash", "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, f"{page.name}: exited {proc.returncode}:\n{proc.stderr[-3000:]}"


def test_the_test_command_is_never_silent_for_a_minute(tmp_path):
    """scripts/test's heartbeat (scripts/heartbeat.sh): a silent step gets a
    line naming it at every interval, and nothing outlives the script."""
    script = (
        f"set -euo pipefail; cd {ROOT}; HEARTBEAT_SECONDS=1; start=$SECONDS; "
        "source scripts/heartbeat.sh; step 'a silent step'; sleep 3.5; step 'done'"
    )
    proc = subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    beats = [l for l in proc.stdout.splitlines() if "still running" in l]
    assert len(beats) >= 2 and all("a silent step" in b for b in beats), proc.stdout
    assert "==> [0m0" in proc.stdout
