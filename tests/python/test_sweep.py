"""quadsim.sweep: the rows and summary of `quad sweep`, whatever runs them
(threads, a thread or process pool, a Dask cluster, any batch size); bad
sweeps raise the CLI's messages; results pickle; the sweep plots render."""

from __future__ import annotations

import json
import multiprocessing
import pickle
import shutil
import subprocess
from concurrent.futures import Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable, List

import numpy as np
import pytest

import quadsim
from conftest import ROOT

ROBUSTNESS = ROOT / "scenarios" / "sweeps" / "robustness.toml"
BASE = ROOT / "scenarios" / "fig6-outer-loop-disturbed.toml"
# A short version of the shipped sweep: 12 runs of 4.5 s (the step at 1 s,
# metrics and pass criteria from 4 s on).
RUNS = 12
SHORT = ["sim.duration=4.5"]


def cli_sweep(quad: Path, out: Path, *args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    cmd = [str(quad), "sweep", *args, "--out", str(out), "--quiet"]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)


def csv_bytes(result: quadsim.SweepResult, tmp_path: Path, name: str = "runs.csv") -> bytes:
    path = tmp_path / name
    result.to_csv(path)
    return path.read_bytes()


def assert_same_rows(a: quadsim.SweepResult, b: quadsim.SweepResult) -> None:
    assert a.columns == b.columns
    assert np.array_equal(a.index, b.index) and np.array_equal(a.seed, b.seed)
    assert np.array_equal(a.passed, b.passed)
    assert a.termination == b.termination and a.messages == b.messages and a.overrides == b.overrides
    for name in a.parameters + a.metrics:
        # Bit for bit, NaN included.
        assert a[name].view(np.uint64).tobytes() == b[name].view(np.uint64).tobytes(), name
    assert a.summary == b.summary


@pytest.fixture(scope="module")
def local() -> quadsim.SweepResult:
    return quadsim.sweep(ROBUSTNESS, runs=RUNS, overrides=SHORT)


# --- the CLI's rows --------------------------------------------------------


def test_rows_and_summary_are_the_clis(quad_cli: Path, local: quadsim.SweepResult, tmp_path: Path):
    proc = cli_sweep(quad_cli, tmp_path / "cli", str(ROBUSTNESS), "--runs", str(RUNS), "--set", SHORT[0])
    assert proc.returncode == 0, proc.stderr
    cli_csv = (tmp_path / "cli" / "runs.csv").read_bytes()
    assert csv_bytes(local, tmp_path) == cli_csv
    with open(tmp_path / "cli" / "sweep.json") as f:
        cli = json.load(f)
    assert local.summary == cli
    # In the file's order too.
    assert list(local.summary) == list(cli) and list(local.summary["metrics"]) == list(cli["metrics"])
    local.to_summary(tmp_path / "sweep.json")
    assert (tmp_path / "sweep.json").read_bytes() == (tmp_path / "cli" / "sweep.json").read_bytes()

    # The arrays are the CSV's columns (empty = NaN).
    lines = cli_csv.decode().splitlines()
    header = lines[0].split(",")
    assert local.columns == header
    rows = [line.split(",") for line in lines[1:]]
    assert len(local) == len(rows) == RUNS
    for j, name in enumerate(header):
        cells = [r[j] for r in rows]
        if name in local.parameters or name in local.metrics:
            expected = np.array([float(c) if c else np.nan for c in cells])
            np.testing.assert_array_equal(local[name], expected, err_msg=name)
            assert local[name].dtype == np.float64
        elif name == "passed":
            assert local.passed.tolist() == [c == "1" for c in cells]
        elif name == "termination":
            assert local.termination == cells
        else:
            assert local[name].tolist() == [int(c) for c in cells], name


def test_seed_and_overrides_are_the_clis(quad_cli: Path, tmp_path: Path):
    overrides = {"sim.duration": 4.2, "wind.dryden.wind_speed_20ft": 2.0}
    result = quadsim.sweep(str(ROBUSTNESS), runs=4, seed=7, overrides=overrides)
    proc = cli_sweep(
        quad_cli, tmp_path / "cli", str(ROBUSTNESS), "--runs", "4", "--seed", "7",
        "--set", "sim.duration=4.2", "--set", "wind.dryden.wind_speed_20ft=2.0",
    )
    assert proc.returncode == 0, proc.stderr
    assert csv_bytes(result, tmp_path) == (tmp_path / "cli" / "runs.csv").read_bytes()
    assert result.sweep.seed == 7 and result.summary["seed"] == 7
    assert result.summary["overrides"][-2:] == ["sim.duration=4.2", "wind.dryden.wind_speed_20ft=2.0"]


def test_a_run_replays_alone_with_its_overrides(local: quadsim.SweepResult):
    i = int(np.nanargmax(local["position_max_error"]))
    replay = quadsim.run(BASE, overrides=local.overrides[i])
    m = replay.metrics
    assert m is not None
    assert m["axes"]["x"]["rmse"] == local["x_rmse"][i]
    assert m["axes"]["z"]["max_abs_error"] == local["z_max_error"][i]
    assert m["max_tilt"] == local["max_tilt"][i]
    assert m["chattering"]["u2"] == local["chattering_u2"][i]
    assert replay.passed == bool(local.passed[i])
    assert replay.scenario["sim.seed"] == int(local.seed[i])


# --- execution modes give the same rows ------------------------------------


def test_one_and_two_threads_give_the_same_rows(local: quadsim.SweepResult, tmp_path: Path):
    one = quadsim.sweep(ROBUSTNESS, runs=RUNS, overrides=SHORT, threads=1)
    two = quadsim.sweep(ROBUSTNESS, runs=RUNS, overrides=SHORT, threads=2)
    assert_same_rows(one, two)
    assert_same_rows(one, local)
    assert csv_bytes(one, tmp_path, "1.csv") == csv_bytes(two, tmp_path, "2.csv")


def test_thread_pool_and_batch_sizes_give_the_local_rows(local: quadsim.SweepResult):
    with ThreadPoolExecutor(max_workers=2) as pool:
        for batch_size in (None, 1, 5, RUNS, 100):
            assert_same_rows(quadsim.sweep(ROBUSTNESS, runs=RUNS, overrides=SHORT, executor=pool, batch_size=batch_size), local)


def test_process_pool_gives_the_local_rows(local: quadsim.SweepResult):
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=2, mp_context=context) as pool:
        assert_same_rows(quadsim.sweep(ROBUSTNESS, runs=RUNS, overrides=SHORT, executor=pool, batch_size=5), local)


class RecordingExecutor(Executor):
    """Runs each task in this process after a pickle round trip of the
    function and its arguments, as a remote worker would receive them;
    calls `before_first` once, before the first task runs."""

    def __init__(self, before_first: Callable[[], None] = lambda: None) -> None:
        self.batches: List[Any] = []
        self.before_first = before_first

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        if not self.batches:
            self.before_first()
        self.batches.append(args[1:3])
        fn, args, kwargs = pickle.loads(pickle.dumps((fn, args, kwargs)))
        future: Future = Future()
        future.set_result(pickle.loads(pickle.dumps(fn(*args, **kwargs))))
        return future


def test_batches_are_contiguous_and_workers_need_no_files(tmp_path: Path):
    # The sweep and its scenario in a folder deleted before any batch runs:
    # the workers get the texts, not the paths.
    folder = tmp_path / "sweeps"
    folder.mkdir()
    shutil.copy(BASE, tmp_path / BASE.name)
    shutil.copy(ROBUSTNESS, folder / ROBUSTNESS.name)
    def delete() -> None:
        shutil.rmtree(folder)
        (tmp_path / BASE.name).unlink()

    executor = RecordingExecutor(before_first=delete)
    result = quadsim.sweep(folder / ROBUSTNESS.name, runs=7, overrides=SHORT, executor=executor, batch_size=3)
    assert not folder.exists()
    assert executor.batches == [(0, 3), (3, 6), (6, 7)]
    assert result.index.tolist() == list(range(7))
    local = quadsim.sweep(ROBUSTNESS, runs=7, overrides=SHORT)
    assert result.to_pandas().equals(local.to_pandas())
    assert result.termination == local.termination and result.overrides == local.overrides
    # Only the base scenario's name differs (it was copied elsewhere).
    assert result.summary["scenario"] == str(tmp_path / BASE.name)


def test_default_batch_size_is_about_four_batches_per_worker():
    from quadsim._sweep import default_batch_size

    with ThreadPoolExecutor(max_workers=2) as pool:
        assert default_batch_size(1000, pool) == 125
        assert default_batch_size(3, pool) == 1


# --- Dask ------------------------------------------------------------------


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(
        processes=True, n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
    )
    client = distributed.Client(cluster)
    client.wait_for_workers(2, timeout=60)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def test_dask_cluster_gives_the_local_rows(dask_client, local: quadsim.SweepResult, tmp_path: Path):
    executor = dask_client.get_executor()
    result = quadsim.sweep(ROBUSTNESS, runs=RUNS, overrides=SHORT, executor=executor)
    assert_same_rows(result, local)
    assert csv_bytes(result, tmp_path, "dask.csv") == csv_bytes(local, tmp_path, "local.csv")
    # Both workers took part (the default: about four batches per worker).
    from quadsim._sweep import default_batch_size

    assert default_batch_size(RUNS, executor) == 2
    odd = quadsim.sweep(ROBUSTNESS, runs=RUNS, overrides=SHORT, executor=executor, batch_size=5)
    assert_same_rows(odd, local)


# --- sweeps from text, Sweep objects, argument errors -----------------------


def test_sweep_text_resolves_the_scenario_against_the_current_directory(monkeypatch, local: quadsim.SweepResult):
    text = ROBUSTNESS.read_text().replace('"../fig6-outer-loop-disturbed.toml"', '"scenarios/fig6-outer-loop-disturbed.toml"')
    monkeypatch.chdir(ROOT)
    result = quadsim.sweep(text, runs=RUNS, overrides=SHORT)
    assert result.sweep.scenario == "scenarios/fig6-outer-loop-disturbed.toml"
    for name in result.parameters + result.metrics:
        assert result[name].tobytes() == local[name].tobytes()


def test_sweep_objects(local: quadsim.SweepResult):
    s = quadsim.Sweep(ROBUSTNESS)
    assert (s.name, s.runs, s.seed) == ("robustness", 16, 42)
    assert s.parameters[0] == "vehicle.mass" and len(s.parameters) == 8
    assert s.scenario_text == BASE.read_text()
    short = s.replace(runs=RUNS, overrides=SHORT)
    assert short.runs == RUNS and short.overrides[-1] == SHORT[0]
    assert_same_rows(quadsim.sweep(short), local)
    assert_same_rows(quadsim.sweep(s, runs=RUNS, overrides=SHORT), local)
    assert_same_rows(short.run(threads=1, start=0, stop=RUNS), local)
    assert_same_rows(quadsim.Sweep(s, runs=RUNS, overrides=SHORT).run(), local)
    part = short.run(start=3, stop=5)
    assert part.index.tolist() == [3, 4]
    assert part["x_rmse"].tobytes() == local["x_rmse"][3:5].tobytes()
    back = pickle.loads(pickle.dumps(short))
    assert repr(back) == repr(short) and back.overrides == short.overrides


def test_bad_arguments():
    with pytest.raises(ValueError, match="threads"):
        quadsim.sweep(ROBUSTNESS, runs=2, threads=0)
    # Thousands of threads for CPU-bound runs only add scheduling (issue 14).
    with pytest.raises(ValueError, match="threads must be 1 to 256, got 5000"):
        quadsim.sweep(ROBUSTNESS, runs=2, threads=5000)
    with pytest.raises(TypeError, match="executor"):
        quadsim.sweep(ROBUSTNESS, runs=2, batch_size=2)
    with pytest.raises(ValueError, match="batch_size"):
        quadsim.sweep(ROBUSTNESS, runs=2, executor=ThreadPoolExecutor(1), batch_size=0)
    with pytest.raises(ValueError, match="runs 3..9"):
        quadsim.Sweep(ROBUSTNESS, runs=4).run(start=3, stop=9)
    with pytest.raises(TypeError, match="sweep file"):
        quadsim.sweep(42)  # type: ignore[arg-type]


# --- bad sweeps: the CLI's messages ------------------------------------------

SWEEP = """[sweep]
name = "t"
scenario = "hover.toml"
runs = 2
seed = 1

[[sweep.parameter]]
key = "vehicle.mass"
distribution = "uniform"
low = 0.6
high = 0.7
"""

HOVER = """name = "hover"
[sim]
duration = 1.0
[vehicle]
preset = "paper"
[initial]
position = [0.0, 0.0, 1.0]
rotors = "hover"
[[mission]]
type = "hover"
duration = 5.0
"""


@pytest.mark.parametrize(
    "edit, expected",
    [
        (("seed = 1", "sed = 1"), r"bad\.toml:5:1: unknown key `sweep\.sed`"),
        (("runs = 2", 'runs = "two"'), r"bad\.toml:4:\d+: .*sweep\.runs"),
        (('"vehicle.mass"', '"vehicle.mas"'), r"`sweep\.parameter\[0\]\.key` = \"vehicle\.mas\""),
        (('"uniform"', '"triangular"'), r"bad\.toml:9:\d+: .*sweep\.parameter\[0\]\.distribution"),
        (("high = 0.7", "high = 0.5"), r"sweep\.parameter\[0\]\.high"),
        (("hover.toml", "nope.toml"), r"nope\.toml"),
    ],
)
def test_bad_sweeps_raise_the_clis_message(quad_cli: Path, tmp_path: Path, monkeypatch, edit, expected):
    (tmp_path / "hover.toml").write_text(HOVER)
    (tmp_path / "bad.toml").write_text(SWEEP.replace(*edit))
    monkeypatch.chdir(tmp_path)
    with pytest.raises(quadsim.ScenarioError, match=expected) as e:
        quadsim.sweep("bad.toml")
    assert isinstance(e.value, ValueError)
    proc = cli_sweep(quad_cli, tmp_path / "out", "bad.toml", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr == f"error: {e.value}\n"
    assert not (tmp_path / "out").exists()


def test_bad_sweep_text_names_line_and_column():
    with pytest.raises(quadsim.ScenarioError) as e:
        quadsim.sweep(SWEEP.replace("runs = 2", "runs = = 2"))
    assert str(e.value).startswith("<string>:4:")
    assert "TOML syntax error" in str(e.value)


# --- results: pickle, pandas -------------------------------------------------


def test_sweep_result_pickles(local: quadsim.SweepResult, tmp_path: Path):
    for protocol in (2, pickle.HIGHEST_PROTOCOL):
        back = pickle.loads(pickle.dumps(local, protocol=protocol))
        assert_same_rows(back, local)
        assert csv_bytes(back, tmp_path) == csv_bytes(local, tmp_path, "local.csv")
        assert back.grids == local.grids and back.name == local.name


def test_to_pandas(local: quadsim.SweepResult):
    pd = pytest.importorskip("pandas")
    df = local.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == local.columns and len(df) == RUNS
    assert df["vehicle.mass"].dtype == np.float64 and df["passed"].dtype == bool
    np.testing.assert_array_equal(df["position_max_error"].to_numpy(), local["position_max_error"])
    assert df["termination"].tolist() == local.termination


def test_summary_counts(local: quadsim.SweepResult):
    s = local.summary
    assert s["runs"] == RUNS and s["passed"] == int(local.passed.sum())
    assert s["success_rate"] == local.success_rate == local.passed.mean()
    assert list(s["metrics"]) == local.metrics
    assert s["worst"][0]["overrides"] == local.overrides[s["worst"][0]["index"]]


# --- boundary search ---------------------------------------------------------

DISTURBED = HOVER + """
[[disturbance]]
start = 0.3
end = 1.0
torque = [0.0, 0.0, 0.0]

[pass]
after = 0.3
max_tilt = 0.2
"""


def test_boundary_is_the_clis(quad_cli: Path, tmp_path: Path):
    (tmp_path / "hover.toml").write_text(DISTURBED)
    (tmp_path / "b.toml").write_text('[sweep]\nname = "b"\nscenario = "hover.toml"\nruns = 1\n')
    option = 'controller.switching.attitude={kind="sign"}'
    results = quadsim.boundary(tmp_path / "b.toml", "disturbance[0].torque[0]", from_=0.0, to=2.0, tolerance=0.05, options=[option])
    proc = cli_sweep(
        quad_cli, tmp_path / "out", "b.toml", "--boundary", "disturbance[0].torque[0]",
        "--from", "0", "--to", "2", "--tolerance", "0.05", "--option", option, cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    with open(tmp_path / "out" / "boundary.json") as f:
        cli = json.load(f)
    assert len(results) == 1 and results == cli
    r = results[0]
    assert r["status"] == "found" and 0 < r["failing"] - r["passing"] <= 0.05
    with pytest.raises(quadsim.ScenarioError, match="no boundary"):
        quadsim.boundary(tmp_path / "b.toml")
    with pytest.raises(TypeError, match="from_"):
        quadsim.boundary(tmp_path / "b.toml", "disturbance[0].torque[0]", from_=0.0)


# --- plots -------------------------------------------------------------------

GRID = """[sweep]
name = "grid"
scenario = "../fig6-outer-loop-disturbed.toml"
runs = 2
seed = 3
overrides = { "controller.preset" = "tuned", "sim.duration" = 4.5, "pass.after" = 4.0, "pass.max_position_error" = 0.05, "output.metrics_from" = 4.0 }

[[sweep.parameter]]
key = "vehicle.mass"
distribution = "grid"
values = [0.5, 0.65, 0.8]

[[sweep.parameter]]
key = "wind.mean[0]"
distribution = "grid"
low = -4.0
high = 4.0
count = 3

[[sweep.parameter]]
key = "noise.position.sigma[0]"
distribution = "uniform"
low = 0.0
high = 0.02
"""


@pytest.fixture(scope="module")
def grid() -> quadsim.SweepResult:
    folder = ROOT / "scenarios" / "sweeps"
    text = GRID.replace('"../fig6', f'"{(folder / "..").resolve()}/fig6')
    return quadsim.sweep(text)


def _png(fig: Any, path: Path) -> None:
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=80)
    plt.close(fig)
    assert path.stat().st_size > 5_000, path
    img = mpimg.imread(path)
    assert float(np.var(img[..., :3])) > 1e-3, f"{path} is a single colour"


def test_robustness_map_of_a_grid_sweep(grid: quadsim.SweepResult, tmp_path: Path):
    pytest.importorskip("matplotlib")
    from quadsim import plot

    assert len(grid) == 18 and grid.grids == {"vehicle.mass": [0.5, 0.65, 0.8], "wind.mean[0]": [-4.0, 0.0, 4.0]}
    fig = plot.robustness_map(grid, "vehicle.mass", "wind.mean[0]")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "vehicle.mass [kg]" and ax.get_ylabel() == "wind.mean[0] [m/s]"
    assert fig.axes[1].get_ylabel() == "success rate"
    z = ax.collections[0].get_array()
    assert z.size == 3 * 3  # one cell per grid point
    cells = np.asarray(z).reshape(3, 3)  # (y, x)
    expected = [[grid.passed[(grid["vehicle.mass"] == m) & (grid["wind.mean[0]"] == w)].mean() for m in (0.5, 0.65, 0.8)] for w in (-4.0, 0.0, 4.0)]
    np.testing.assert_array_equal(cells, expected)
    _png(fig, tmp_path / "map.png")

    fig = plot.robustness_map(grid, "vehicle.mass", "wind.mean[0]", value="position_max_error", statistic="max")
    assert fig.axes[1].get_ylabel() == "max of position_max_error [m]"
    cells = np.asarray(fig.axes[0].collections[0].get_array()).reshape(3, 3)
    sel = (grid["vehicle.mass"] == 0.8) & (grid["wind.mean[0]"] == 4.0)
    assert cells[2, 2] == np.nanmax(grid["position_max_error"][sel])
    _png(fig, tmp_path / "map-max.png")


def test_robustness_map_of_a_random_sweep_is_binned(local: quadsim.SweepResult, tmp_path: Path):
    pytest.importorskip("matplotlib")
    from quadsim import plot

    fig = plot.robustness_map(local, "vehicle.mass", "wind.mean[0]", value="x_rmse", bins=(3, 2))
    ax = fig.axes[0]
    z = np.ma.getdata(ax.collections[0].get_array())
    assert z.size == 2 * 3
    assert fig.axes[1].get_ylabel() == "mean of x_rmse [m]"
    counts = [int(t.get_text().split("n=")[1]) for t in ax.texts if t.get_text().startswith("n=")]
    assert sum(counts) == RUNS  # every run lands in a cell
    _png(fig, tmp_path / "binned.png")
    with pytest.raises(KeyError, match="no column"):
        plot.robustness_map(local, "vehicle.mass", "wind.speed")


def test_metric_histograms(local: quadsim.SweepResult, grid: quadsim.SweepResult, tmp_path: Path):
    pytest.importorskip("matplotlib")
    from quadsim import plot

    fig = plot.metric_histograms(local)
    visible = [a for a in fig.axes if a.get_visible()]
    assert [a.get_xlabel() for a in visible][:2] == ["position_max_error [m]", "x_rmse [m]"]
    assert all(a.get_ylabel() == "runs" for a in visible)
    _png(fig, tmp_path / "hist.png")
    fig = plot.metric_histograms(grid, metrics=["position_max_error", "z_settling_time"], bins=10)
    heights = sum(p.get_height() for p in fig.axes[0].patches)
    assert heights == len(grid)  # passed and failed stacked: every run once
    _png(fig, tmp_path / "hist-grid.png")
