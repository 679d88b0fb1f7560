"""Errors: one hierarchy, the CLI's messages."""

from __future__ import annotations

from pathlib import Path

import pytest

import quadsim
from conftest import ROOT

FIG5 = ROOT / "scenarios" / "fig5-outer-loop.toml"


def test_hierarchy():
    assert issubclass(quadsim.ScenarioError, quadsim.QuadsimError)
    assert issubclass(quadsim.ScenarioError, ValueError)
    assert issubclass(quadsim.SimulationError, RuntimeError)
    assert issubclass(quadsim.SimulationError, quadsim.QuadsimError)
    assert issubclass(quadsim.OutputError, OSError)
    assert issubclass(quadsim.OutputError, quadsim.QuadsimError)
    assert issubclass(quadsim.QuadsimError, Exception)
    assert quadsim.ScenarioError.__module__ == "quadsim"


def test_bad_toml_has_line_and_column():
    with pytest.raises(quadsim.ScenarioError) as e:
        quadsim.run('name = "x"\n[sim]\nduration = 1.0.0\n')
    assert str(e.value).startswith("<string>:3:")


def test_unknown_key_suggests_the_nearest():
    with pytest.raises(quadsim.ScenarioError, match=r"unknown key `vehicle.masss`") as e:
        quadsim.run({"name": "x", "vehicle": {"masss": 0.7}})
    assert "did you mean `vehicle.mass`?" in str(e.value)


def test_unknown_key_in_a_file_names_file_line_and_column(tmp_path: Path):
    p = tmp_path / "bad.toml"
    p.write_text('name = "x"\n[vehicle]\nmasss = 0.7\n')
    with pytest.raises(quadsim.ScenarioError) as e:
        quadsim.Scenario.load(p)
    assert str(e.value).startswith(f"{p}:3:1: unknown key `vehicle.masss`")


def test_invalid_value():
    with pytest.raises(quadsim.ScenarioError, match=r"vehicle\.mass"):
        quadsim.run(FIG5, **{"vehicle.mass": -1.0})


def test_wrong_type():
    with pytest.raises(quadsim.ScenarioError, match=r"sim\.duration"):
        quadsim.run(FIG5, **{"sim.duration": "long"})


def test_bad_overrides():
    with pytest.raises(quadsim.ScenarioError, match="expected KEY=VALUE"):
        quadsim.run(FIG5, overrides=["vehicle.mass"])
    with pytest.raises(quadsim.ScenarioError, match=r"mission\[9\]"):
        quadsim.run(FIG5, **{"mission[9].duration": 1.0})
    # The override holds the mistake, not the file (issue 32, item 6).
    with pytest.raises(quadsim.ScenarioError, match="^override vehicle.mas=1.0: unknown key `vehicle.mas`"):
        quadsim.run(FIG5, **{"vehicle.mas": 1.0})
    with pytest.raises(quadsim.ScenarioError, match=r"^override vehicle.mass=-1.0: invalid value for `vehicle\.mass`"):
        quadsim.run(FIG5, overrides=["vehicle.mass=-1.0"])
    with pytest.raises(TypeError, match="no TOML form"):
        quadsim.run(FIG5, **{"vehicle.mass": object()})


def test_a_scenario_without_a_mission_says_so_and_tables_alone_need_none():
    with pytest.raises(quadsim.ScenarioError, match="`mission` has no entries"):
        quadsim.run({"name": "x"})
    # A vehicle, a controller or an env world is a scenario's tables: no
    # mission needed there.
    quadsim.Plant(params={"mass": 0.7})
    quadsim.Smc()


def test_missing_file():
    with pytest.raises(quadsim.ScenarioError, match="cannot read the scenario") as e:
        quadsim.run("no/such/scenario.toml")
    assert isinstance(e.value, ValueError)


def test_scenario_edits_are_checked_at_once():
    sc = quadsim.Scenario.load(FIG5)
    with pytest.raises(quadsim.ScenarioError, match="did you mean `sim.duration`"):
        sc["sim.duraton"] = 3.0
    assert sc["sim.duration"] == 10.0  # unchanged on error
    sc["vehicle.mass"] = -1.0  # well-formed: only validate() sees it is invalid
    with pytest.raises(quadsim.ScenarioError, match=r"vehicle\.mass"):
        sc.validate()


def test_output_error(tmp_path: Path):
    r = quadsim.run(FIG5, **{"sim.duration": 0.1})
    with pytest.raises(quadsim.OutputError, match="cannot write") as e:
        r.to_csv(tmp_path / "missing" / "dir" / "run.csv")
    assert isinstance(e.value, OSError)


def test_bad_plant_and_controller_configs():
    with pytest.raises(quadsim.ScenarioError, match=r"vehicle\.masss"):
        quadsim.Plant(params={"masss": 1.0})
    with pytest.raises(quadsim.ScenarioError):
        quadsim.Smc("fastest")
    with pytest.raises(ValueError, match="12 numbers"):
        quadsim.Smc().update([0.0] * 11, (0, 0, 1), 0.001)


def test_seeds_out_of_range_raise_scenario_errors_that_name_them():
    # Issue "Reliability", item 8: not pyo3's OverflowError or TypeError.
    sweep = str(ROOT / "scenarios" / "sweeps" / "robustness.toml")
    calls = {
        "Plant(seed=-1)": lambda: quadsim.Plant(seed=-1),
        "Plant(seed=2**64)": lambda: quadsim.Plant(seed=2**64),
        "Plant(seed=1.5)": lambda: quadsim.Plant(seed=1.5),
        "Sweep(seed=-1)": lambda: quadsim.Sweep(sweep, seed=-1),
        "Sweep(seed=2**64)": lambda: quadsim.Sweep(sweep, seed=2**64),
        "Sweep.replace(seed=-3)": lambda: quadsim.Sweep(sweep).replace(seed=-3),
        "boundary(seed=-1)": lambda: quadsim.boundary(sweep, "vehicle.mass", from_=0.6, to=0.7, seed=-1),
    }
    for name, call in calls.items():
        with pytest.raises(quadsim.ScenarioError, match=r"seed must be an integer from 0 to 2\*\*64 - 1"):
            call()
    # The sweep's master seed is a u64: 2**63 is a seed.
    assert quadsim.Sweep(sweep, seed=2**63).seed == 2**63
    # A scenario key takes TOML integers (i64): the error names the key.
    with pytest.raises(quadsim.ScenarioError, match=r"sim.seed: the integer 9223372036854775808 does not fit"):
        quadsim.run(ROOT / "scenarios" / "starter.toml", **{"sim.seed": 2**63})


def _self_referential_dict() -> dict:
    d: dict = {"name": "x", "wind": {}}
    d["wind"]["x"] = d
    return d


def _self_referential_list() -> list:
    items: list = [0.0]
    items.append(items)
    return items


def _nested(depth: int) -> dict:
    d: dict = {}
    for _ in range(depth):
        d = {"a": d}
    return d


@pytest.mark.parametrize(
    "make",
    [
        # A scenario dict that contains itself, through a dict or a list.
        lambda: quadsim.run(_self_referential_dict()),
        lambda: quadsim.run({"name": "x", "wind": {"mean": _self_referential_list()}}),
        # A scenario dict nested 10,000 deep (once a stack overflow).
        lambda: quadsim.run({"name": "x", "wind": _nested(10_000)}),
        # The same as override values.
        lambda: quadsim.run(str(FIG5), {"wind": _self_referential_dict()}),
        lambda: quadsim.run(str(FIG5), {"wind.mean": _self_referential_list()}),
        lambda: quadsim.run(str(FIG5), wind=_nested(10_000)),
        lambda: quadsim.Scenario.load(str(FIG5)).replace({"wind": _nested(10_000)}),
        lambda: quadsim.Scenario(_self_referential_dict()),
    ],
)
def test_a_value_that_contains_itself_or_nests_too_deep_is_a_scenario_error(make):
    with pytest.raises(quadsim.ScenarioError, match="max recursion depth met"):
        make()


def test_a_dict_as_deep_as_toml_text_allows_is_read():
    # 70 levels: within the limit; refused for its unknown key, not its depth.
    with pytest.raises(quadsim.ScenarioError) as e:
        quadsim.run({"name": "x", "wind": _nested(70)})
    assert "max recursion depth" not in str(e.value)
