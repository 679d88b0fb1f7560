"""``python -m quadsim plot LOG [--out DIR] [--format png|pdf|svg] [--dpi N]``:
the figures of a run.csv or run.mcap (PNG at 300 dpi, or vector PDF/SVG)."""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from typing import List, Optional


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m quadsim", description="quadsim helpers")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plot", help="write the figures of a run (run.csv or run.mcap): PNG, PDF or SVG")
    p.add_argument("log", help="a run.csv or run.mcap written by `quad run` or Result.to_csv/to_mcap")
    p.add_argument("--out", help="output folder (default: the log's folder)")
    p.add_argument("--format", choices=["png", "pdf", "svg"], default="png", help="file format: png (raster, default), pdf or svg (vector)")
    p.add_argument("--dpi", type=int, default=300, help="resolution of PNG files, dots per inch (default 300)")
    args = parser.parse_args(argv)

    import matplotlib

    if "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    from . import plot

    try:
        log = plot.load(args.log)
    except (OSError, ValueError) as e:
        print(f"error: {args.log}: {e}", file=sys.stderr)
        return 2
    out = args.out or os.path.dirname(os.path.abspath(args.log))
    with warnings.catch_warnings(record=True) as skipped:
        warnings.simplefilter("always")
        try:
            paths = plot.save_all(log, out, dpi=args.dpi, format=args.format)
        except ValueError as e:
            paths = []
            error = str(e)
        else:
            error = ""
    for w in skipped:
        print(f"note: {w.message}", file=sys.stderr)
    if error:
        print(f"error: {args.log}: {error}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
