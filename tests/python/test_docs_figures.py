"""The checker of the generated figures (scripts/docs_figures.py) fails
when a block differs from what its command gives, naming the page, the
block and the command; and every block names a known command. The full
check of every page is a step of scripts/test of its own."""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def figures(quad_cli):
    os.environ["QUAD_CLI"] = str(quad_cli)
    spec = importlib.util.spec_from_file_location("docs_figures", ROOT / "scripts/docs_figures.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["docs_figures"] = module
    spec.loader.exec_module(module)
    return module


def copy_pages(tmp_path: Path) -> Path:
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    shutil.copytree(ROOT / "docs", tmp_path / "docs", ignore=shutil.ignore_patterns("img"))
    return tmp_path


def test_every_block_names_a_generator_or_a_file_that_exists(figures):
    found = figures.blocks()
    assert len(found) >= 10, found
    for page, command, _ in found:
        if command.startswith(figures.SELF):
            assert command.split()[1] in figures.GENERATORS, (page, command)
        else:
            assert (ROOT / command.split()[0]).is_file(), (page, command)


def test_a_changed_figure_fails_the_check_naming_page_block_and_command(figures, tmp_path, capsys):
    root = copy_pages(tmp_path)
    page = root / "docs/pid.md"
    assert figures.check(["pid-gains"], root=root) == 0
    text = page.read_text()
    changed = text.replace("| vertical position | P ", "| vertical position | P 9", 1)
    assert changed != text
    page.write_text(changed)
    assert figures.check(["pid-gains"], root=root) == 1
    out = capsys.readouterr().out
    assert "docs/pid.md, block pid-gains" in out
    assert "python scripts/docs_figures.py --write pid-gains" in out
    assert "-| vertical position | P 9" in out
    # --write mends it.
    assert figures.check(["pid-gains"], write=True, root=root) == 0
    assert page.read_text() == text


def test_the_claims_table_counts_the_seeds_it_states(figures):
    table = figures.claims(3)
    rows = table.splitlines()
    assert "met on seeds 1-3" in rows[0]
    assert len(rows) == 2 + 12
    for row in rows[2:]:
        met = row.split(" | ")[3]
        n, of = (int(x) for x in met.split(" / "))
        assert of == 3 and 0 <= n <= 3, row


def test_the_performance_table_names_what_it_measured(figures):
    """README.md's timings (scripts/perf-table) are not reproducible, so
    they are not regenerated; the block must say when, at which commit of
    this history, on which machine and load they were taken, and give every
    timed line a ratio to the reference of the same run."""
    import re
    import subprocess

    [(page, body)] = [(p, b) for p, c, b in figures.blocks() if c == "scripts/perf-table"]
    assert page == "README.md"
    head = body.split("\n\n")[0]
    m = re.search(r"on (\d{4}-\d\d-\d\d \d\d:\d\d UTC) at commit `([0-9a-f]{7,40})`", head)
    assert m, head
    commit = m.group(2)
    known = subprocess.run(["git", "merge-base", "--is-ancestor", commit, "HEAD"], cwd=ROOT)
    assert known.returncode == 0, f"README.md's performance table names {commit}, not a commit of this history"
    assert re.search(r"load average [\d.]+ [\d.]+ [\d.]+ before and [\d.]+ [\d.]+ [\d.]+ after", head), head
    assert "cores" in head, head
    rows = [r for r in body.splitlines() if r.startswith("| ") and not r.startswith("| what ")]
    assert len(rows) >= 10, rows
    for row in rows:
        what, time, ratio, command = (c.strip() for c in row.strip("|").split(" | "))
        assert command.startswith("`"), row
        if "instructions" not in what:
            assert re.search(r"\d", ratio), f"no ratio to the reference: {row}"
