"""``python -m quadsim``: quadsim's helpers that need Python.

- ``plot LOG [--out DIR] [--format png|pdf|svg] [--dpi N]``: the figures of
  a run.csv or run.mcap (PNG at 300 dpi, or vector PDF/SVG).
- ``run SCENARIO --controller module:Class [--controller-arg KEY=VALUE]...``:
  ``quad run`` with a Python controller (docs/your-controller.md): the
  scenario's loop, guidance, evaluation and files, its report. Without
  ``--controller``, the scenario's own (``controller.kind = "python"``,
  ``controller.entry``, ``controller.args``), or its built-in one.
- ``sweep SWEEP --controller module:Class [...] [--workers N | --dask N]``:
  ``quad sweep`` with a Python controller built for each run, here or on a
  process pool or a Dask LocalCluster of N workers.

Exit codes of ``run`` and ``sweep`` (those of ``quad``): 0 the run passed
(a sweep: it ran, every row written); 1 the run diverged or failed a pass
criterion; 2 bad input (scenario, sweep, argument, a controller that cannot
be imported or built) or a file that could not be written; 3 the controller
failed in flight (``quadsim.ControllerError``: it raised, returned what is
not a command, or exceeded ``--timeout``; the traceback is printed), as
``quad``'s 3 is a processor-in-the-loop board that failed; 130 stopped by
Ctrl-C (no file written).
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from typing import Any, Callable, List, Optional, Sequence


#: Exit codes of ``run`` and ``sweep`` (the module doc).
# NOTE: an output that cannot be written is 2, as it is for `quad` (whose 4
# is the live view's port); 3 is the controller, as `quad`'s 3 is the board's.
EXIT_PASSED, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_CONTROLLER, EXIT_OUTPUT, EXIT_INTERRUPTED = 0, 1, 2, 3, 2, 130


def _value(text: str) -> Any:
    """A ``--controller-arg`` value: a Python literal (number, bool, list,
    tuple, string in quotes), else the text itself."""
    import ast

    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def _factory(entry: Optional[str], args: Sequence[str]) -> Optional[Callable[[], Any]]:
    """``module:Class`` with ``KEY=VALUE`` keyword arguments, as a picklable
    factory; None without ``--controller`` (the scenario's own)."""
    from ._entry import factory

    kwargs = {}
    for a in args:
        key, eq, value = a.partition("=")
        if not eq or not key.isidentifier():
            raise ValueError(f"--controller-arg {a!r}: expected KEY=VALUE with KEY a keyword argument")
        kwargs[key] = _value(value)
    if entry is None:
        if kwargs:
            raise ValueError("--controller-arg applies to --controller: give it too")
        return None
    return factory(entry, kwargs)


def _controller_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--controller", metavar="MODULE:CLASS", help="the Python controller: a class (or function returning one) of an importable module, e.g. pd:PD (default: the scenario's controller.entry)")
    p.add_argument("--controller-arg", action="append", default=[], metavar="KEY=VALUE", help="a keyword argument of the class (a Python literal, else a string); repeatable")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scenario key, as quad's --set; repeatable")
    p.add_argument("--timeout", type=float, help="longest wall time of one controller update, s")
    p.add_argument("--out", help="output folder (default out/NAME)")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")


def _run(args: argparse.Namespace) -> int:
    import quadsim

    try:
        factory = _factory(args.controller, args.controller_arg)
        scenario = quadsim.Scenario(args.scenario).replace(args.set)
        if factory is not None:
            try:
                controller = factory()
            except TypeError as e:
                raise ValueError(f"--controller {args.controller}: {e}") from e
        else:
            controller = None
        result = quadsim.run(
            scenario,
            controller=controller,
            interface=args.interface,
            abstraction=args.abstraction,
            timeout=args.timeout,
        )
    except quadsim.ControllerError as e:
        import traceback

        if e.__cause__ is not None:
            traceback.print_exception(type(e.__cause__), e.__cause__, e.__cause__.__traceback__, file=sys.stderr)
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONTROLLER
    except (quadsim.QuadsimError, ValueError, TypeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    out = args.out or os.path.join("out", result.name)
    formats = args.format.split(",") if args.format else None
    try:
        os.makedirs(out, exist_ok=True)
        paths = result.write_files(out, formats)
    except OSError as e:
        print(f"error: {out}: {e}", file=sys.stderr)
        return EXIT_OUTPUT
    except quadsim.QuadsimError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_OUTPUT if isinstance(e, quadsim.OutputError) else EXIT_BAD_INPUT
    if not args.quiet:
        print(f"{result.name}: {result.controller}: {result.termination_message}")
        for f in result.failures:
            print(f"  failed: {f['message']}")
        print("passed" if result.passed else "FAILED")
        for path in paths:
            print(path)
    return EXIT_PASSED if result.passed else EXIT_FAILED


def _sweep(args: argparse.Namespace) -> int:
    import quadsim

    executor = None
    cluster = client = None
    try:
        factory = _factory(args.controller, args.controller_arg)
        if args.workers and args.dask:
            raise ValueError("--workers and --dask: choose one")
        if args.workers:
            from concurrent.futures import ProcessPoolExecutor

            executor = ProcessPoolExecutor(max_workers=args.workers)
        elif args.dask:
            import distributed

            cluster = distributed.LocalCluster(n_workers=args.dask, threads_per_worker=1, dashboard_address=None)
            client = distributed.Client(cluster)
            executor = client.get_executor()
        result = quadsim.sweep(
            args.sweep,
            runs=args.runs,
            seed=args.seed,
            overrides=args.set or None,
            controller=factory,
            timeout=args.timeout,
            executor=executor,
            progress=False if args.quiet else None,
        )
    except quadsim.ControllerError as e:
        import traceback

        if e.__cause__ is not None:
            traceback.print_exception(type(e.__cause__), e.__cause__, e.__cause__.__traceback__, file=sys.stderr)
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONTROLLER
    except (quadsim.QuadsimError, ValueError, TypeError, ImportError) as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        elif executor is not None:
            executor.shutdown()
    out = args.out or os.path.join("out", result.name)
    try:
        os.makedirs(out, exist_ok=True)
        result.to_csv(os.path.join(out, "runs.csv"))
        result.to_summary(os.path.join(out, "sweep.json"))
    except (quadsim.OutputError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_OUTPUT
    if not args.quiet:
        print(f"{result.name}: {len(result)} runs, {result.success_rate:.1%} passed")
        print(os.path.join(out, "runs.csv"))
        print(os.path.join(out, "sweep.json"))
    return EXIT_PASSED


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m quadsim", description="quadsim helpers")
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="fly a scenario with a Python controller (quad run with --controller)")
    r.add_argument("scenario", help="a scenario file")
    _controller_options(r)
    r.add_argument("--format", help="files to write: csv,mcap,summary (default: the scenario's [output])")
    r.add_argument("--interface", choices=["quadsim", "rotorpy"], help="the controller's interface (default: rotorpy for a class of a rotorpy module)")
    r.add_argument("--abstraction", help="RotorPy's control abstraction (cmd_motor_speeds, cmd_ctbm, ...)")
    w = sub.add_parser("sweep", help="a Monte Carlo sweep with a Python controller (quad sweep with --controller)")
    w.add_argument("sweep", help="a sweep file")
    _controller_options(w)
    w.add_argument("--runs", type=int, help="number of runs (default: the file's)")
    w.add_argument("--seed", type=int, help="master seed (default: the file's)")
    w.add_argument("--workers", type=int, help="fly the runs on a process pool of N workers")
    w.add_argument("--dask", type=int, metavar="N", help="fly the runs on a Dask LocalCluster of N workers")
    p = sub.add_parser("plot", help="write the figures of a run (run.csv or run.mcap): PNG, PDF or SVG")
    p.add_argument("log", help="a run.csv or run.mcap written by `quad run` or Result.to_csv/to_mcap")
    p.add_argument("--out", help="output folder (default: the log's folder)")
    p.add_argument("--format", choices=["png", "pdf", "svg"], default="png", help="file format: png (raster, default), pdf or svg (vector)")
    p.add_argument("--dpi", type=int, default=300, help="resolution of PNG files, dots per inch (default 300)")
    args = parser.parse_args(argv)
    if args.command in ("run", "sweep"):
        try:
            return _run(args) if args.command == "run" else _sweep(args)
        except KeyboardInterrupt:
            print("interrupted: no file written", file=sys.stderr)
            return EXIT_INTERRUPTED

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
