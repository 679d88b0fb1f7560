#!/usr/bin/env python3
"""Prints the table of docs/estimator.md ("The gains of the full mission"):
the full mission flown with and without the state estimator, and over its
gains. The same code as the page's generated block (`scripts/docs_figures.py`,
block `estimator-gains`, which the test command checks); to rewrite the
page: `python scripts/docs_figures.py --write estimator-gains`.

Usage: .venv/bin/python scripts/measure_smoothness.py
Needs quadsim installed (pip install ./crates/quad-py) and numpy.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import docs_figures  # noqa: E402

if __name__ == "__main__":
    print(docs_figures.estimator_gains(), end="")
