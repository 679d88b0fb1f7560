"""``quadsim.sweep``: Monte Carlo sweeps (``quad sweep``) from Python, on
every local core or in batches on any ``concurrent.futures.Executor``.

The runs themselves are quad-sim's (Rust, without the GIL): run ``i`` of a
sweep depends only on the master seed and ``i``, so a sweep split into
batches of indices, flown anywhere and put back in index order, gives
exactly (bit for bit) the rows of the local sweep.
"""

from __future__ import annotations

import math
import os
import shutil
import socket
import sys
import tempfile
from concurrent.futures import FIRST_COMPLETED, Executor, wait
from typing import Any, Callable, List, Mapping, Optional, Sequence, Tuple, Union

from ._quadsim import ArgumentError, Sweep, SweepResult, _sweep_batch, _sweep_concat

__all__ = ["sweep", "default_batch_size"]

_Source = Union[str, "os.PathLike[str]", Sweep]
_Overrides = Union[Mapping[str, Any], Sequence[str], None]

#: Batches per worker when ``batch_size`` is not given: small enough to
#: balance uneven runs, large enough to keep the per-batch cost (pickling
#: the sweep's texts, validating it on the worker) small.
BATCHES_PER_WORKER = 4


def _workers(executor: Executor) -> int:
    """How many tasks ``executor`` runs at once, as far as it tells."""
    n = getattr(executor, "_max_workers", None)  # ThreadPool/ProcessPoolExecutor
    if isinstance(n, int) and n > 0:
        return n
    client = getattr(executor, "_client", None)  # dask.distributed's ClientExecutor
    if client is not None:
        try:
            return max(1, sum(client.nthreads().values()))
        except Exception:  # pragma: no cover - depends on the cluster
            pass
    return os.cpu_count() or 1


def default_batch_size(runs: int, executor: Executor) -> int:
    """Runs per batch: about ``BATCHES_PER_WORKER`` batches per worker."""
    return max(1, math.ceil(runs / (BATCHES_PER_WORKER * _workers(executor))))


_Progress = Union[bool, Callable[[int, int], Any], None]

#: How often, s, a sweep on an executor checks for Ctrl-C while it waits.
_POLL = 0.01

#: Longest wait, s, for the running batches to stop after an interrupt
#: (they poll their flag every 10 ms; the runs in flight finish first).
STOP_WAIT = 2.0


class _Interrupted:
    """The flag an executor's batches poll (``_sweep_batch``'s
    ``cancelled``): true once the file at ``path``, there while the sweep
    runs, is gone. A Ctrl-C reaches only the process that submitted the
    batches; the file's removal reaches every worker on this machine
    (threads, processes, a local Dask cluster), a batch that starts after
    it included, and the flag pickles as its path and host. A worker on
    another host cannot see the file and is never told to stop."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.host = socket.gethostname()

    def __call__(self) -> bool:
        return self.host == socket.gethostname() and not os.path.exists(self.path)


def _progress(progress: _Progress, name: str, total: int) -> Tuple[Optional[Callable[[int, int], Any]], Callable[[], None]]:
    """The ``progress(done, total)`` callback for ``progress`` and a function
    that closes its display. ``None``: a bar in a notebook or an interactive
    terminal (tqdm's when installed, a line on stderr otherwise), nothing
    elsewhere; ``True``: a bar; ``False``: nothing; a callable: itself."""
    if progress is False:
        return None, lambda: None
    if callable(progress) and progress is not True:
        return progress, lambda: None
    if progress is None:
        stderr = sys.stderr
        interactive = stderr is not None and hasattr(stderr, "isatty") and stderr.isatty()
        if not ("ipykernel" in sys.modules or interactive):
            return None, lambda: None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        tqdm = None
    if tqdm is not None:
        bar = tqdm(total=total, unit="run", desc=name)
        return (lambda done, _total: bar.update(done - bar.n)), bar.close

    def line(done: int, total: int) -> None:
        print(f"\r{name}: {done}/{total} runs", end="", file=sys.stderr, flush=True)

    return line, lambda: print(file=sys.stderr)


def _plan(source: _Source, runs: Optional[int], seed: Optional[int], overrides: _Overrides) -> Sweep:
    if isinstance(source, Sweep) and runs is None and seed is None and not overrides:
        return source
    return Sweep(source, runs=runs, seed=seed, overrides=overrides)


def sweep(
    sweep: _Source,
    *,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    overrides: _Overrides = None,
    threads: Optional[int] = None,
    executor: Optional[Executor] = None,
    batch_size: Optional[int] = None,
    progress: _Progress = None,
    controller: Optional[Callable[[], Any]] = None,
    timeout: Optional[float] = None,
) -> SweepResult:
    """Runs a Monte Carlo sweep, as ``quad sweep`` does, and returns its rows.

    ``sweep``: the path of a sweep file (``scenarios/sweeps/robustness.toml``),
    its TOML text (``scenario = ...`` then relative to the current directory)
    or a ``quadsim.Sweep``. ``runs``, ``seed`` and ``overrides`` (a dict or a
    list of ``"KEY=VALUE"``, after the file's fixed overrides) are
    ``quad sweep --runs/--seed/--set``. A bad sweep raises
    ``quadsim.ScenarioError`` with the CLI's message, before anything runs.

    Without ``executor``, the runs fly here on ``threads`` worker threads
    (``None``: every core), without the GIL. With ``executor`` (any
    ``concurrent.futures.Executor``: a thread or process pool, Dask's
    ``client.get_executor()``, ...), the run indices are cut into contiguous
    batches of ``batch_size`` runs (default: about four batches per worker),
    each submitted as ``_sweep_batch(sweep, start, stop, threads)`` (``threads``
    then counts per batch, default 1); the batches' rows are put back in
    index order. The submitted function is a module-level function of
    ``quadsim._quadsim`` and the ``Sweep`` pickles as its texts, so workers
    need quadsim installed but neither file. The rows are the same whatever
    the executor, batch size or number of workers.

    ``controller``: a factory (a class, or a function returning a
    controller object) of a Python controller in quadsim's interface
    (docs/your-controller.md), called once per run, on the worker that flies
    it; it must pickle (a module-level class or function) for a process pool
    or Dask. ``timeout`` (s) bounds one update. A local sweep with a Python
    controller flies its runs one after another here; on an executor, each
    batch does. The rows are the same either way.

    ``progress``: ``None`` (default) shows a progress bar in a notebook or an
    interactive terminal (tqdm's if installed) and nothing elsewhere;
    ``True`` always, ``False`` never; a callable is called as
    ``progress(done, total)`` (runs) as they finish. Ctrl-C stops a local
    sweep within a run or two's time (the runs in flight finish) and raises
    ``KeyboardInterrupt``; on an executor it cancels the batches not started
    and stops the running ones within about 10 ms plus their runs in flight
    (workers on this machine: thread and process pools, a local Dask
    cluster), then raises ``KeyboardInterrupt``, so a ``with`` block around
    the executor does not wait for them. Neither keeps the finished runs.
    """
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise ArgumentError(f"threads must be a positive integer or None (every core), got {threads!r}")
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise ArgumentError(f"batch_size must be a positive integer, got {batch_size!r}")
    plan = _plan(sweep, runs, seed, overrides)
    if executor is None:
        if batch_size is not None:
            raise ArgumentError("batch_size applies to sweeps on an executor; give executor= too")
        callback, close = _progress(progress, plan.name, plan.runs)
        try:
            if controller is not None:
                return plan.run(threads=threads, progress=callback, controller=controller, timeout=timeout)
            return plan.run(threads=threads, progress=callback)
        finally:
            close()
    if not callable(getattr(executor, "submit", None)):
        raise ArgumentError(
            f"executor must be a concurrent.futures.Executor (with submit), got {type(executor).__name__}"
        )
    n = plan.runs
    size = batch_size or default_batch_size(n, executor)
    per_batch = threads if threads is not None else 1
    flag = tempfile.mkdtemp(prefix="quadsim-sweep-")
    interrupted = _Interrupted(os.path.join(flag, "running"))
    with open(interrupted.path, "w"):
        pass
    futures = []
    callback, close = _progress(progress, plan.name, n)
    try:
        for start in range(0, n, size):
            if controller is not None:
                futures.append(
                    executor.submit(
                        _sweep_batch, plan, start, min(start + size, n), per_batch, interrupted, controller, timeout
                    )
                )
            else:
                futures.append(executor.submit(_sweep_batch, plan, start, min(start + size, n), per_batch, interrupted))
        # NOTE: waits of 10 ms, not one wait for all: a signal that lands
        # on another thread than this one (`signal.raise_signal` from a
        # timer, or the kernel's pick) raises KeyboardInterrupt here only
        # when this thread runs Python again; a wait without a timeout
        # would hold it until every batch had finished.
        pending = set(futures)
        done = 0
        while pending:
            finished, pending = wait(pending, timeout=_POLL, return_when=FIRST_COMPLETED)
            for f in finished:
                done += len(f.result())
            if callback is not None and finished:
                callback(done, n)
        parts: List[SweepResult] = [f.result() for f in futures]
    except BaseException:
        # Ctrl-C (or a batch's error): the batches not started are
        # cancelled, the running ones see the flag within 10 ms and stop
        # after their runs in flight, and this returns once they have, so
        # the executor is free (a `with` block does not wait for them). As
        # the local sweep, it keeps no runs: the interrupt is raised.
        shutil.rmtree(flag, ignore_errors=True)
        for f in futures:
            f.cancel()
        wait(futures, timeout=STOP_WAIT)
        raise
    finally:
        close()
        shutil.rmtree(flag, ignore_errors=True)
    return _sweep_concat(plan, parts)
