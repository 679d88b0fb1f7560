"""Ctrl-C stops a run and a sweep promptly, and sweeps report progress
(issue "Reliability", item 3; issue "first hour": a progress display)."""

from __future__ import annotations

import signal
import threading
import time

import pytest

import quadsim
from conftest import ROOT

ROBUSTNESS = str(ROOT / "scenarios" / "sweeps" / "robustness.toml")
STARTER = ROOT / "scenarios" / "starter.toml"


def interrupt_after(seconds: float) -> threading.Timer:
    """Sends this process SIGINT (what Ctrl-C does) after `seconds`."""
    timer = threading.Timer(seconds, signal.raise_signal, (signal.SIGINT,))
    timer.start()
    return timer


def test_ctrl_c_stops_a_long_run_within_100_ms():
    # 10,000 s of hover at 1 kHz: seconds of computation on any machine.
    long = {"sim.duration": 10_000.0, "mission[1].duration": 10_000.0, "output.decimation": 100}
    start = time.perf_counter()
    quadsim.run(STARTER, **{"sim.duration": 20.0, "mission[1].duration": 20.0})
    per_second = (time.perf_counter() - start) / 20.0
    assert per_second * 10_000 > 0.5, "the long run must outlast the interrupt"
    timer = interrupt_after(0.2)
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        quadsim.run(STARTER, **long)
    late = time.perf_counter() - start - 0.2
    timer.cancel()
    assert late < 0.1, f"stopped {late * 1000:.0f} ms after the signal"


def test_ctrl_c_stops_a_sweep_and_progress_is_reported():
    seen = []
    s = quadsim.sweep(ROBUSTNESS, runs=40, progress=lambda done, total: seen.append((done, total)))
    assert len(s) == 40
    assert seen and seen[-1] == (40, 40)
    assert all(t == 40 for _, t in seen) and [d for d, _ in seen] == sorted(d for d, _ in seen)
    # 100,000 runs take about a minute here; the signal comes after 0.3 s.
    timer = interrupt_after(0.3)
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        quadsim.sweep(ROBUSTNESS, runs=100_000, progress=False)
    late = time.perf_counter() - start - 0.3
    timer.cancel()
    assert late < 0.1, f"stopped {late * 1000:.0f} ms after the signal"


def test_a_progress_callback_that_raises_stops_the_sweep():
    def fail(done, total):
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        quadsim.sweep(ROBUSTNESS, runs=2000, progress=fail)


def test_a_billion_run_sweep_starts_at_once_and_ctrl_c_stops_it():
    # It used to allocate every result up front and kill the interpreter.
    timer = interrupt_after(0.5)
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        quadsim.Sweep(ROBUSTNESS, runs=10**9).run(progress=None)
    timer.cancel()
    assert time.perf_counter() - start < 1.0
    with pytest.raises(KeyboardInterrupt):
        interrupt_after(0.3)
        quadsim.Sweep(ROBUSTNESS, runs=2**64 - 1).run()


def executors():
    """The executors a sweep runs on: thread and process pools, and a
    local Dask cluster when distributed is installed."""
    from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

    yield "threads", lambda: ThreadPoolExecutor(max_workers=2)
    yield "processes", lambda: ProcessPoolExecutor(max_workers=2)
    try:
        import distributed
    except ImportError:
        return

    class DaskExecutor:
        def __enter__(self):
            self.client = distributed.Client(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None)
            return self.client.get_executor()

        def __exit__(self, *exc):
            self.client.close()

    yield "dask", DaskExecutor


@pytest.mark.parametrize("kind, make", list(executors()), ids=[k for k, _ in executors()])
def test_ctrl_c_stops_a_sweep_on_an_executor_within_100_ms_and_frees_its_workers(kind, make):
    # Issue 28, item 11: the batches already running went on (25,000 runs
    # each) and the `with` block waited; 30 s later the process had not
    # exited. Each batch polls a flag every 20 ms and stops.
    with make() as executor:
        # Workers up first (a process pool forks on its first task).
        assert len(quadsim.sweep(ROBUSTNESS, runs=4, executor=executor, progress=False)) == 4

        def round_trip():
            t = time.perf_counter()
            assert [f.result(timeout=5) for f in [executor.submit(abs, -i) for i in range(4)]] == [0, 1, 2, 3]
            return time.perf_counter() - t

        # NOTE: `free` is the time four tiny tasks wait beyond their round
        # trip on idle workers (the executor's own latency, tens of ms for
        # Dask on a loaded machine, is not what is measured); a batch that
        # did not stop would hold its worker for seconds. The best of five
        # tries: on a loaded 2-core machine one try can lose its core for
        # longer than the bound; the mechanism (a 20 ms poll) is measured.
        idle = min(round_trip() for _ in range(3))
        tries = []
        for _ in range(5):
            timer = interrupt_after(0.5)
            start = time.perf_counter()
            with pytest.raises(KeyboardInterrupt):
                quadsim.sweep(ROBUSTNESS, runs=100_000, executor=executor, batch_size=25_000, progress=False)
            late = time.perf_counter() - start - 0.5
            timer.cancel()
            # The running batches have stopped: both workers take new work at once.
            free = max(0.0, round_trip() - idle)
            tries.append((late, free))
            if late < 0.1 and free < 0.1:
                break
        late, free = min(tries, key=max)  # the try whose worse figure is the best
        closing = time.perf_counter()
    closing = time.perf_counter() - closing
    assert late < 0.1, f"{kind}: KeyboardInterrupt {late * 1000:.0f} ms after the signal (tries: {tries})"
    assert free < 0.1, (
        f"{kind}: the workers were busy for {free * 1000:.0f} ms more than an idle round trip "
        f"of {idle * 1000:.0f} ms (tries: {tries})"
    )
    assert closing < 2.0, f"{kind}: closing the executor took {closing:.1f} s"
