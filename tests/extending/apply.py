"""Applies docs/extending.md's controller and wind-model recipes to a copy
of the workspace, touching only the files the recipes name.

Usage: apply.py FIXTURES WORKSPACE. Prints the files it changed or added,
one per line, sorted. Each edit inserts text at an anchor that must occur
exactly as written (an anchor that moved is an error naming it: the recipe
then needs its update)."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

FIXTURES = Path(sys.argv[1])
WS = Path(sys.argv[2])
touched: set[str] = set()


def copy(src: str, dst: str) -> None:
    s, d = FIXTURES / src, WS / dst
    if s.is_dir():
        shutil.copytree(s, d)
        touched.update(str(p.relative_to(WS)) for p in d.rglob("*") if p.is_file())
    else:
        d.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(s, d)
        touched.add(dst)


def after(path: str, anchor: str, text: str, count: int = 1) -> None:
    """Inserts `text` after each of the `count` occurrences of `anchor`."""
    p = WS / path
    s = p.read_text()
    found = s.count(anchor)
    if found != count:
        sys.exit(f"{path}: anchor {anchor!r} found {found} times, expected {count}")
    p.write_text(s.replace(anchor, anchor + text))
    touched.add(path)


def replace(path: str, old: str, new: str) -> None:
    """Replaces `old`, which must occur once in `path`, by `new`."""
    p = WS / path
    text = p.read_text()
    if text.count(old) != 1:
        sys.exit(f"{path}: anchor {old!r} found {text.count(old)} times, expected 1")
    p.write_text(text.replace(old, new))
    touched.add(path)


# A flight controller: its crate, its scenario spec, one entry in the list.
copy("controller/quad-pd", "crates/quad-pd")
after("Cargo.toml", '    "crates/quad-se3",\n', '    "crates/quad-pd",\n', count=2)
after(
    "Cargo.toml",
    'quad-se3 = { path = "crates/quad-se3", default-features = false }\n',
    'quad-pd = { path = "crates/quad-pd", default-features = false }\n',
)
after("crates/quad-controllers/Cargo.toml", '"quad-se3/std"', ', "quad-pd/std"')
after("crates/quad-controllers/Cargo.toml", '"quad-se3/serde"', ', "quad-pd/serde"')
after(
    "crates/quad-controllers/Cargo.toml",
    "quad-se3 = { workspace = true }\n",
    "quad-pd = { workspace = true }\n",
)
after("crates/quad-controllers/src/lib.rs", "pub use quad_se3;\n", "pub use quad_pd;\n")
after(
    "crates/quad-controllers/src/lib.rs",
    "            Se3, \"se3\", quad_se3, Se3Spec;\n",
    "            /// A cascaded PD controller (quad-pd, docs/extending.md's fixture).\n"
    "            Pd, \"pd\", quad_pd, PdSpec;\n",
)
after("ARCHITECTURE.md", "`quad-guidance`, `quad-smc`, `quad-pid`, `quad-se3`", ", `quad-pd`")
copy("controller/pd.rs", "crates/quad-scenario/src/controller/pd.rs")
copy("controller/pd.toml", "crates/quad-scenario/src/controller/pd.toml")
after("crates/quad-scenario/src/controller/mod.rs", "mod model;\n", "mod pd;\n")
after(
    "crates/quad-scenario/src/controller/mod.rs",
    "pub use model::ModelSpec;\n",
    "pub use pd::PdSpec;\n",
)
def bump_protocol() -> None:
    """Bumps quad-pil's protocol `VERSION`: the wire's types changed."""
    wire = WS / "crates/quad-pil/src/wire.rs"
    text = wire.read_text()
    marker = "pub const VERSION: u16 = "
    start = text.index(marker) + len(marker)
    end = text.index(";", start)
    wire.write_text(text[:start] + str(int(text[start:end]) + 1) + text[end:])
    touched.add("crates/quad-pil/src/wire.rs")


# The wire's configuration enum has a new variant.
bump_protocol()

# A wind model: its file, its term in `Wind`, its scenario table and build.
copy("wind/shear.rs", "crates/quad-model/src/wind/shear.rs")
mod = "crates/quad-model/src/wind/mod.rs"
after(mod, "mod gust;\n", "mod shear;\n")
after(mod, "pub use gust::{Gust, Gusts, MAX_GUSTS};\n", "pub use shear::ShearConfig;\n")
after(
    mod,
    "    pub turbulence: Option<DrydenConfig>,\n",
    "    /// Power-law wind shear; `None` (the default) for none.\n"
    "    pub shear: Option<ShearConfig>,\n",
)
after(mod, "        turbulence: None,\n", "        shear: None,\n")
after(mod, "    turbulence: Option<Dryden>,\n", "    shear: Option<ShearConfig>,\n")
replace(
    mod,
    "            turbulence,\n        })",
    "            turbulence,\n            shear: config.shear,\n        })",
)
after(
    mod,
    "        let mut v = self.mean + self.gusts.velocity(t);\n",
    "        if let Some(shear) = &self.shear {\n"
    "            v += shear.velocity(position.z);\n"
    "        }\n",
)
after(
    mod,
    "            turbulence.validate()?;\n        }\n",
    "        if let Some(shear) = &self.shear {\n            shear.validate()?;\n        }\n",
)
schema = "crates/quad-scenario/src/schema/environment.rs"
after(
    schema,
    "    pub dryden: Option<DrydenSpec>,\n}\n",
    "\n/// `[wind.shear]`: a power-law shear, `v(z) = reference (z / height)^exponent`.\n"
    "#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]\n"
    "#[serde(deny_unknown_fields)]\n"
    "pub struct ShearSpec {\n"
    "    /// Horizontal wind `[x, y]` at `height`, m/s, world frame.\n"
    "    pub reference: [f64; 2],\n"
    "    /// Height of `reference`, m (> 0).\n"
    "    #[schemars(extend(\"exclusiveMinimum\" = 0))]\n"
    "    pub height: f64,\n"
    "    /// Exponent, in [0, 1].\n"
    "    #[schemars(range(min = 0, max = 1))]\n"
    "    pub exponent: f64,\n"
    "}\n",
)
after(
    schema,
    "    pub dryden: Option<DrydenSpec>,\n",
    "    /// Power-law wind shear (`[wind.shear]`); absent = none.\n"
    "    pub shear: Option<ShearSpec>,\n",
)
build = "crates/quad-scenario/src/build/environment.rs"
replace(
    build,
    "        turbulence,\n    };\n",
    "        turbulence,\n"
    "        shear: w.shear.as_ref().map(|s| quad_model::wind::ShearConfig {\n"
    "            reference: Vector3::new(s.reference[0], s.reference[1], 0.0),\n"
    "            height: s.height,\n"
    "            exponent: s.exponent,\n"
    "        }),\n"
    "    };\n",
)

# An output format: its `Format`, its `[output]` flag, its writer.
fmt = "crates/quad-scenario/src/format.rs"
after(fmt, "    Summary,\n}\n", "")  # anchor check only
text = (WS / fmt).read_text()
text = text.replace(
    "    Summary,\n}\n",
    "    Summary,\n    /// `run.jsonl`: the logged rows as JSON lines.\n    Jsonl,\n}\n",
    1,
)
text = text.replace(
    "pub const ALL: [Format; 3] = [Format::Csv, Format::Mcap, Format::Summary];",
    "pub const ALL: [Format; 4] = [Format::Csv, Format::Mcap, Format::Summary, Format::Jsonl];",
)
text = text.replace('            Format::Summary => "summary",\n', '            Format::Summary => "summary",\n            Format::Jsonl => "jsonl",\n')
text = text.replace(
    '            Format::Summary => "summary.json",\n',
    '            Format::Summary => "summary.json",\n            Format::Jsonl => "run.jsonl",\n',
)
text = text.replace(
    '            Format::Summary => {\n                "scenario, seed, termination (reason, time, message), metrics and pass/fail"\n            }\n',
    '            Format::Summary => {\n                "scenario, seed, termination (reason, time, message), metrics and pass/fail"\n            }\n'
    '            Format::Jsonl => "every logged channel, one JSON object per logged row",\n',
)
if text.count("Jsonl") != 5:
    sys.exit(f"{fmt}: the format's anchors moved ({text.count('Jsonl')} of 5 edits made)")
(WS / fmt).write_text(text)
spec = "crates/quad-scenario/src/schema/mod.rs"
after(
    spec,
    "    /// Write `summary.json`. Default true.\n    pub summary: bool,\n",
    "    /// Write `run.jsonl`. Default false.\n    pub jsonl: bool,\n",
)
after(spec, "            Format::Summary => self.summary,\n", "            Format::Jsonl => self.jsonl,\n")
after(spec, "            summary: true,\n", "            jsonl: false,\n")
copy("output/jsonl.rs", "crates/quad-output/src/jsonl.rs")
after("crates/quad-output/src/lib.rs", "mod format;\n", "pub mod jsonl;\n")
after(
    "crates/quad-output/src/format.rs",
    "            summary::write(path, &record)\n        }\n",
    "        Format::Jsonl => jsonl::write(path, &flight.log),\n",
)
after(
    "crates/quad-output/src/format.rs",
    "use crate::{OutputError, csv, mcap, summary};",
    "\nuse crate::jsonl;",
)

# A mission segment kind: `turn`, hold the position and turn to a yaw.
mission_rs = "crates/quad-guidance/src/mission.rs"
replace(
    mission_rs,
    "    /// Autonomous landing below the current reference; ends at touchdown with\n",
    "    /// Hold the current reference position, turned to `yaw`, for\n"
    "    /// `duration` s.\n"
    "    Turn {\n"
    "        /// Heading, rad (finite).\n"
    "        yaw: T,\n"
    "        /// Hold time, s (> 0).\n"
    "        duration: T,\n"
    "    },\n"
    "    /// Autonomous landing below the current reference; ends at touchdown with\n",
)
after(
    mission_rs,
    "            Segment::Land(l) => l.validate(),\n",
    "            Segment::Turn { yaw, duration } => {\n"
    "                check_finite(\"Turn.yaw\", *yaw)?;\n"
    "                check_positive(\"Turn.duration\", *duration)\n"
    "            }\n",
)
runner = "crates/quad-guidance/src/runner.rs"
after(
    runner,
    "            Segment::Hover { .. } => Active::Hover { t0, hold: from },\n",
    "            Segment::Turn { yaw, .. } => Active::Hover {\n"
    "                t0,\n"
    "                hold: Carry {\n"
    "                    position: from.position,\n"
    "                    yaw: wrap_angle(yaw),\n"
    "                },\n"
    "            },\n",
)
replace(
    runner,
    "            (Segment::GoTo { dwell, .. }, Active::GoTo { t0, path }) => {\n",
    "            (Segment::Turn { duration, .. }, Active::Hover { t0, hold }) => {\n"
    "                let setpoint = Setpoint::Position(hold.reference());\n"
    "                timed(*t0, *duration, now, setpoint, Phase::Hovering, Some(*hold))\n"
    "            }\n"
    "            (Segment::GoTo { dwell, .. }, Active::GoTo { t0, path }) => {\n",
)
after(
    "crates/quad-sim/src/metrics/scope.rs",
    "            | Segment::PositionStep { .. }\n",
    "            | Segment::Turn { .. }\n",
)
schema_mission = "crates/quad-scenario/src/schema/mission.rs"
after(schema_mission, "    /// Autonomous landing.\n    Land(LandSpec),\n", "    /// Hold the position, turned to a heading.\n    Turn(TurnSpec),\n")
after(schema_mission, "    /// [`LandSpec`].\n    Land,\n", "    /// [`TurnSpec`].\n    Turn,\n")
text = (WS / schema_mission).read_text()
for old, new in [
    ("pub const ALL: [SegmentKind; 8] = [", "pub const ALL: [SegmentKind; 9] = ["),
    ("        Self::Land,\n    ];", "        Self::Land,\n        Self::Turn,\n    ];"),
    ('            Self::Land => "land",\n', '            Self::Land => "land",\n            Self::Turn => "turn",\n'),
    (
        "            Self::Land => SegmentSpec::Land(LandSpec::deserialize(d)?),\n",
        "            Self::Land => SegmentSpec::Land(LandSpec::deserialize(d)?),\n"
        "            Self::Turn => SegmentSpec::Turn(TurnSpec::deserialize(d)?),\n",
    ),
    (
        "            Self::Land(_) => SegmentKind::Land,\n",
        "            Self::Land(_) => SegmentKind::Land,\n            Self::Turn(_) => SegmentKind::Turn,\n",
    ),
]:
    if text.count(old) != 1:
        sys.exit(f"{schema_mission}: anchor {old!r} found {text.count(old)} times, expected 1")
    text = text.replace(old, new)
text += (
    "\n/// `type = \"turn\"`: hold the current reference position, turned to `yaw`,\n"
    "/// for `duration`.\n"
    "#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]\n"
    "#[serde(deny_unknown_fields)]\n"
    "pub struct TurnSpec {\n"
    "    /// Heading, rad.\n"
    "    pub yaw: f64,\n"
    "    /// How long, s (> 0).\n"
    "    #[schemars(extend(\"exclusiveMinimum\" = 0))]\n"
    "    pub duration: f64,\n"
    "}\n"
)
(WS / schema_mission).write_text(text)
after(
    "crates/quad-scenario/src/build/mission.rs",
    "            SegmentSpec::Land(s) => push(&mut mission, Segment::Land(land(s)))?,\n",
    "            SegmentSpec::Turn(s) => push(\n"
    "                &mut mission,\n"
    "                Segment::Turn {\n"
    "                    yaw: s.yaw,\n"
    "                    duration: s.duration,\n"
    "                },\n"
    "            )?,\n",
)
# A turn references no height of its own (it holds the current one).
after(
    "crates/quad-scenario/src/build/mission.rs",
    "        SegmentSpec::Idle(_) | SegmentSpec::Hover(_) | SegmentSpec::Land(_) => Vec::new(),\n",
    "        SegmentSpec::Turn(_) => Vec::new(),\n",
)
# The wire's `Segment` has a new variant: a second bump.
bump_protocol()

for path in sorted(touched):
    print(path)
