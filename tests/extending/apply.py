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
after("ARCHITECTURE.md", "2. `quad-guidance`, `quad-smc`, `quad-pid`, `quad-se3`", ", `quad-pd`")
copy("controller/pd.rs", "crates/quad-scenario/src/controller/pd.rs")
copy("controller/pd.toml", "crates/quad-scenario/src/controller/pd.toml")
after("crates/quad-scenario/src/controller/mod.rs", "mod model;\n", "mod pd;\n")
after(
    "crates/quad-scenario/src/controller/mod.rs",
    "pub use model::ModelSpec;\n",
    "pub use pd::PdSpec;\n",
)
# The wire's configuration enum has a new variant.
wire = WS / "crates/quad-pil/src/wire.rs"
text = wire.read_text()
marker = "pub const VERSION: u16 = "
start = text.index(marker) + len(marker)
end = text.index(";", start)
wire.write_text(text[:start] + str(int(text[start:end]) + 1) + text[end:])
touched.add("crates/quad-pil/src/wire.rs")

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
after(mod, "            turbulence,\n        })", "")  # anchor check only
text = (WS / mod).read_text().replace(
    "            turbulence,\n        })", "            turbulence,\n            shear: config.shear,\n        })", 1
)
(WS / mod).write_text(text)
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
after(
    build,
    "        turbulence,\n    };\n",
    "",
)
text = (WS / build).read_text().replace(
    "        turbulence,\n    };\n",
    "        turbulence,\n"
    "        shear: w.shear.as_ref().map(|s| quad_model::wind::ShearConfig {\n"
    "            reference: Vector3::new(s.reference[0], s.reference[1], 0.0),\n"
    "            height: s.height,\n"
    "            exponent: s.exponent,\n"
    "        }),\n"
    "    };\n",
    1,
)
(WS / build).write_text(text)

for path in sorted(touched):
    print(path)
