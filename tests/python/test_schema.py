"""The published JSON Schemas (schemas/*.schema.json, generated from
quad-sim's serde structs) accept every shipped scenario and sweep file and
refuse broken ones as the scenario reader does: an unknown key, a mistyped
value, a key of another segment kind or controller kind, a value outside
the range the validation enforces. The files are read as an editor with a
TOML schema does: TOML to JSON, validated by `jsonschema`."""

from __future__ import annotations

import copy
import json
import sys
from pathlib import Path
from typing import Any, Dict

import pytest

from conftest import ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python < 3.11
    tomllib = pytest.importorskip("tomli")

jsonschema = pytest.importorskip("jsonschema")

SCENARIO_FILES = sorted((ROOT / "scenarios").glob("*.toml"))
SWEEP_FILES = sorted((ROOT / "scenarios" / "sweeps").glob("*.toml"))


def validator(name: str) -> Any:
    schema = json.loads((ROOT / "schemas" / f"{name}.schema.json").read_text())
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    assert cls is jsonschema.Draft7Validator, "Taplo reads draft-07"
    return cls(schema)


@pytest.fixture(scope="module")
def scenario_schema() -> Any:
    return validator("scenario")


@pytest.fixture(scope="module")
def sweep_schema() -> Any:
    return validator("sweep")


def load(path: Path) -> Dict[str, Any]:
    with open(path, "rb") as f:
        return tomllib.load(f)


def errors(v: Any, doc: Dict[str, Any]) -> list:
    return sorted(v.iter_errors(doc), key=lambda e: list(e.absolute_path))


def test_the_shipped_files_are_found():
    assert len(SCENARIO_FILES) >= 8 and SWEEP_FILES
    assert {"full-mission.toml", "starter.toml", "fig3-inner-loop.toml"} <= {p.name for p in SCENARIO_FILES}


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=lambda p: p.name)
def test_every_shipped_scenario_is_valid(scenario_schema, path: Path):
    assert errors(scenario_schema, load(path)) == []


@pytest.mark.parametrize("path", SWEEP_FILES, ids=lambda p: p.name)
def test_every_shipped_sweep_is_valid(sweep_schema, path: Path):
    assert errors(sweep_schema, load(path)) == []


def full_mission() -> Dict[str, Any]:
    return load(ROOT / "scenarios" / "full-mission.toml")


def segment(doc: Dict[str, Any], kind: str) -> Dict[str, Any]:
    return next(s for s in doc["mission"] if s["type"] == kind)


def broken(change) -> Dict[str, Any]:
    doc = copy.deepcopy(full_mission())
    change(doc)
    return doc


BROKEN_SCENARIOS = {
    "unknown top-level key": lambda d: d.update(vehicles={"mass": 1.0}),
    "unknown key in [sim]": lambda d: d["sim"].update(durration=3.0),
    "unknown key in [vehicle]": lambda d: d.setdefault("vehicle", {}).update(masss=0.7),
    "string for a number": lambda d: d["sim"].update(duration="55"),
    "float for the integer seed": lambda d: d["sim"].update(seed=1.5),
    "two numbers for a 3-vector": lambda d: d.setdefault("wind", {}).update(mean=[1.0, 0.0]),
    "unknown segment type": lambda d: d["mission"][0].update(type="loiter"),
    "segment without a type": lambda d: segment(d, "hover").pop("type"),
    "a take-off key in a hover segment": lambda d: segment(d, "hover").update(altitude=2.0),
    "a hover key missing its required duration": lambda d: segment(d, "hover").pop("duration"),
    "unknown trajectory shape": lambda d: d["mission"].insert(
        1, {"type": "trajectory", "shape": "square", "altitude": 1.0, "radius": 1.0, "period": 5.0, "duration": 5.0}
    ),
    "an SMC key for the PID": lambda d: d.update(controller={"kind": "pid", "preset": "tuned"}),
    "unknown controller kind": lambda d: d.update(controller={"kind": "lqr"}),
    "unknown SMC preset": lambda d: d.update(controller={"preset": "fast"}),
    "negative duration": lambda d: d["sim"].update(duration=-1.0),
    "zero plant step": lambda d: d["sim"].update(plant_dt=0.0),
    "plant step above 0.05 s": lambda d: d["sim"].update(plant_dt=0.1),
    "decimation 0": lambda d: d.setdefault("output", {}).update(decimation=0),
    "negative noise sigma": lambda d: d.setdefault("noise", {}).update(position={"sigma": [0.01, -0.01, 0.0]}),
    "tilt_max of π/2": lambda d: d.update(controller={"tilt_max": 1.5707963267948966}),
    "SMC gain above 1e4": lambda d: d.update(controller={"gains": {"z": {"switching": 2e4}}}),
    "no waypoints": lambda d: d["mission"].insert(1, {"type": "waypoints", "points": []}),
}


@pytest.mark.parametrize("change", list(BROKEN_SCENARIOS.values()), ids=list(BROKEN_SCENARIOS))
def test_a_broken_scenario_is_refused(scenario_schema, change):
    assert errors(scenario_schema, full_mission()) == []
    assert errors(scenario_schema, broken(change)), "accepted"


def test_the_controller_kind_may_be_left_out_and_each_kind_takes_its_own_keys(scenario_schema):
    for controller in (
        {},
        {"preset": "paper", "gains": {"roll": {"slope": 2.0}}},
        {"kind": "smc", "switching": {"attitude": {"kind": "sat", "boundary_layer": 0.1}}},
        {"kind": "pid", "gains": {"roll_rate": {"p": 0.15}}, "model": {"mass": 0.7}},
        {"kind": "se3", "gains": {"attitude_yaw": 2.0}},
    ):
        assert errors(scenario_schema, broken(lambda d: d.update(controller=controller))) == [], controller


BROKEN_SWEEPS = {
    "unknown key in [sweep]": lambda d: d["sweep"].update(run=10),
    "no [sweep] table": lambda d: d.update(other=d.pop("sweep")),
    "unknown distribution": lambda d: d["sweep"]["parameter"][0].update(distribution="triangular"),
    "unknown parameter key": lambda d: d["sweep"]["parameter"][0].update(lo=0.0),
    "zero runs": lambda d: d["sweep"].update(runs=0),
    "string for runs": lambda d: d["sweep"].update(runs="10"),
}


@pytest.mark.parametrize("change", list(BROKEN_SWEEPS.values()), ids=list(BROKEN_SWEEPS))
def test_a_broken_sweep_is_refused(sweep_schema, change):
    doc = load(SWEEP_FILES[0])
    assert errors(sweep_schema, doc) == []
    change(doc)
    assert errors(sweep_schema, doc), "accepted"


def test_every_field_has_a_description():
    # The reference page and the editors' hover text come from them.
    for name in ("scenario", "sweep"):
        schema = json.loads((ROOT / "schemas" / f"{name}.schema.json").read_text())
        missing = []

        def walk(node: Any, where: str) -> None:
            if isinstance(node, dict):
                for key, prop in node.get("properties", {}).items():
                    # The tags (`type`, `kind`) are constants, named by their variant.
                    if "const" not in prop and not prop.get("description"):
                        missing.append(f"{where}.{key}")
                for k, v in node.items():
                    walk(v, f"{where}/{k}")
            elif isinstance(node, list):
                for i, v in enumerate(node):
                    walk(v, f"{where}[{i}]")

        walk(schema, name)
        assert missing == [], missing


def test_the_taplo_configuration_associates_every_shipped_file_with_its_schema():
    # .taplo.toml (README, "Scenario files in an editor"): the last rule
    # that matches a file gives its schema.
    config = load(ROOT / ".taplo.toml")
    rules = config["rule"]

    def schema_of(path: Path) -> str:
        rel = path.relative_to(ROOT)
        found = ""
        for rule in rules:
            if any(glob_match(rel, g) for g in rule["include"]):
                found = rule["schema"]["path"]
        return found

    for path in SCENARIO_FILES:
        assert schema_of(path) == "./schemas/scenario.schema.json", path
    for path in SWEEP_FILES:
        assert schema_of(path) == "./schemas/sweep.schema.json", path
    for rule in rules:
        assert (ROOT / rule["schema"]["path"]).is_file()


def glob_match(rel: Path, pattern: str) -> bool:
    """A glob with `**` (any folders, none included) as Taplo reads it."""
    import re

    regex = ""
    i = 0
    while i < len(pattern):
        if pattern.startswith("**/", i):
            regex += "(?:[^/]+/)*"
            i += 3
        elif pattern[i] == "*":
            regex += "[^/]*"
            i += 1
        else:
            regex += re.escape(pattern[i])
            i += 1
    return re.fullmatch(regex, rel.as_posix()) is not None


# Taplo itself (`@taplo/cli` from npm, which scripts/test installs into
# target/npm): each mistake is reported on its own line with a message that
# names it (issue 32, item 6), never Taplo's "not valid under any of the
# schemas listed in the 'oneOf'".
TAPLO = ROOT / "target" / "npm" / "node_modules" / ".bin" / "taplo"

TAPLO_MISTAKES = [
    # (what, the scenario's text with the mistake on the line marked `# <-`,
    #  what the message says, the marked line mended)
    ("a typo in [vehicle]", '[vehicle]\nmas = 0.8  # <-\ngravity = 9.81\n', '"mas" is not one of', "mass = 0.8"),
    (
        "a typo in the PID's [controller]",
        '[controller]\nkind = "pid"\ngainz = 3  # <-\n',
        '"gainz" is not one of',
        "",
    ),
    (
        "a value out of range in the SMC's [controller]",
        '[controller]\nkind = "smc"\ntilt_max = 3.0  # <-\n',
        "maximum",
        "tilt_max = 0.5",
    ),
    (
        "an unknown controller kind",
        '[controller]\nkind = "lqr"  # <-\n',
        '"lqr" is not one of ["smc","pid","se3","python"]',
        'kind = "se3"',
    ),
    (
        "a key of another segment type",
        '[[mission]]\ntype = "takeoff"\naltitude = 1.0\nduration = 1.0  # <-\n',
        '"duration" is not one of',
        "",
    ),
    (
        "a mistyped segment value",
        '[[mission]]\ntype = "takeoff"\naltitude = "high"  # <-\n',
        'is not of type "number"',
        "altitude = 1.0",
    ),
    (
        "an unknown segment type",
        '[[mission]]\ntype = "hoverr"  # <-\nduration = 1.0\n',
        '"hoverr" is not one of',
        'type = "hover"',
    ),
    (
        "a take-off below the ground",
        '[[mission]]\ntype = "takeoff"\naltitude = -1.0  # <-\n',
        "minimum of 0",
        "altitude = 1.0",
    ),
]


@pytest.fixture(scope="module")
def taplo_report(tmp_path_factory) -> Dict[str, list]:
    """Taplo's `check` of every mistake's file and of its mended twin, in
    one run (each run starts Taplo's WebAssembly, seconds): the (line,
    message) pairs per file name."""
    import os
    import re
    import subprocess

    if not TAPLO.exists():
        if os.environ.get("QUADSIM_REQUIRE_TAPLO"):
            pytest.fail(f"{TAPLO} is missing (scripts/test installs @taplo/cli there)")
        pytest.skip("@taplo/cli not installed (scripts/test installs it into target/npm)")
    folder = tmp_path_factory.mktemp("taplo")
    files = []
    for n, (_, text, _, mend) in enumerate(TAPLO_MISTAKES):
        body = 'name = "x"\n\n' + text
        (folder / f"bad{n}.toml").write_text(body)
        lines = [mend if l.endswith("# <-") else l for l in body.splitlines()]
        (folder / f"good{n}.toml").write_text("\n".join(l for l in lines if l) + "\n")
        files += [folder / f"bad{n}.toml", folder / f"good{n}.toml"]
    schema = (ROOT / "schemas" / "scenario.schema.json").as_uri()
    out = subprocess.run(
        [str(TAPLO), "check", "--no-auto-config", "--colors", "never", "--schema", schema, *map(str, files)],
        capture_output=True,
        text=True,
        timeout=120,
        env={"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "RUST_LOG": "warn"},
    )
    report: Dict[str, list] = {f.name: [] for f in files}
    message = None
    for line in (out.stdout + out.stderr).splitlines():
        if line.startswith("error: "):
            message = line[len("error: ") :]
        m = re.search(r"┌─ (.*):(\d+):\d+$", line)
        if m and message is not None:
            report.setdefault(Path(m.group(1)).name, []).append((int(m.group(2)), message))
            message = None
    return report


@pytest.mark.parametrize("n", range(len(TAPLO_MISTAKES)), ids=[m[0] for m in TAPLO_MISTAKES])
def test_taplo_reports_each_mistake_on_its_line_with_a_specific_message(taplo_report, n):
    what, text, says, _ = TAPLO_MISTAKES[n]
    body = 'name = "x"\n\n' + text
    line = next(i for i, l in enumerate(body.splitlines(), 1) if l.endswith("# <-"))
    errors = taplo_report[f"bad{n}.toml"]
    assert any(k == line and says in m for k, m in errors), f"{what}: line {line}, {says!r} not in {errors}"
    assert not any("any of the schemas" in m for _, m in errors), errors
    assert taplo_report[f"good{n}.toml"] == [], f"{what}, mended: {taplo_report[f'good{n}.toml']}"
