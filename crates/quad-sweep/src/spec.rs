//! `[sweep]` as written to the parts of a [`Sweep`](super::Sweep): its
//! name, seed, fixed overrides, parameters and their laws, the samples per
//! grid point and the boundary search; every refusal at its line in the
//! sweep file.

use super::boundary::{Boundary, check_bracket};
use super::law::{Law, Parameter, law, literal};
use super::schema::SweepSpec;
use quad_scenario::{Context, KeyPath, Override, ScenarioError, Spans};

/// What `[sweep]` says, validated on its own (the keys are tried on the base
/// scenario afterwards).
pub(super) struct Parts {
    pub name: String,
    pub seed: u64,
    pub overrides: Vec<String>,
    pub parameters: Vec<Parameter>,
    pub samples: usize,
    pub boundary: Option<Boundary>,
}

/// The number of grid points, `None` when it does not fit a `usize`.
pub(super) fn grid_points(parameters: &[Parameter]) -> Option<usize> {
    parameters
        .iter()
        .filter_map(|p| match &p.law {
            Law::Grid(v) => Some(v.len()),
            _ => None,
        })
        .try_fold(1usize, usize::checked_mul)
}

/// `prefix=value` overrides for every leaf of `value` (a table of
/// `[sweep.overrides]` sets each of its keys).
fn flatten(prefix: &str, value: &toml::Value, out: &mut Vec<String>) {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                flatten(&format!("{prefix}.{k}"), v, out);
            }
        }
        v => out.push(format!("{prefix}={v}")),
    }
}

impl Parts {
    /// Validates `spec`, read from `text` (for the places of its keys),
    /// named `origin`.
    pub(super) fn of(spec: SweepSpec, text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let spans = Spans::of(text);
        let cx = Context {
            origin,
            spans: Some(&spans),
        };
        if spec.name.trim().is_empty()
            || spec.name.contains(['/', '\\'])
            || spec.name == "."
            || spec.name == ".."
        {
            return Err(cx.invalid(
                "sweep.name",
                format!("{:?}", spec.name),
                "must be a non-empty name without path separators, not `.` or `..` (it names the output folder)",
            ));
        }
        let mut overrides = Vec::new();
        for (k, v) in &spec.overrides {
            flatten(k, v, &mut overrides);
        }
        let mut parameters = Vec::new();
        for (i, p) in spec.parameter.iter().enumerate() {
            let at = format!("sweep.parameter[{i}]");
            let key = p.key.trim().to_string();
            let path = KeyPath::parse(&key)
                .map_err(|message| cx.invalid(format!("{at}.key"), format!("{key:?}"), message))?;
            parameters.push(Parameter {
                law: law(&cx, p, &at)?,
                key,
                path,
            });
        }
        let grid = grid_points(&parameters).ok_or_else(|| {
            cx.invalid(
                "sweep.parameter",
                "",
                format!(
                    "make more grid points than a count can hold ({})",
                    usize::MAX
                ),
            )
        })?;
        // A key swept twice made two runs.csv columns of one name and a
        // replay line that set it twice (the second value winning).
        for (i, p) in parameters.iter().enumerate() {
            if let Some(first) = parameters[..i].iter().position(|q| q.path == p.path) {
                return Err(cx.invalid(
                    format!("sweep.parameter[{i}].key"),
                    format!("{:?}", p.key),
                    format!(
                        "is already swept by sweep.parameter[{first}]; list each key once \
                         (a grid takes all its values in one `values`)"
                    ),
                ));
            }
        }
        let any_grid = parameters.iter().any(|p| matches!(p.law, Law::Grid(_)));
        let any_random = parameters.iter().any(|p| !matches!(p.law, Law::Grid(_)));
        let samples = match (any_grid, any_random, spec.runs) {
            (_, _, Some(0)) => return Err(cx.invalid("sweep.runs", 0, "must be at least 1")),
            (true, false, None) => 1,
            (true, false, Some(n)) if n == grid => 1,
            (true, false, Some(n)) => {
                return Err(cx.invalid(
                    "sweep.runs",
                    n,
                    format!(
                        "must be absent or equal to the number of grid points ({grid}) when every parameter is a grid"
                    ),
                ));
            }
            (_, _, Some(n)) => n,
            // A boundary-only sweep: no Monte Carlo runs.
            (false, false, None) if spec.boundary.is_some() => 0,
            (_, _, None) => {
                return Err(cx.missing(
                    "sweep.runs",
                    "is required with random parameters (or none): the number of samples",
                ));
            }
        };
        if grid.checked_mul(samples).is_none() {
            return Err(cx.invalid(
                "sweep.runs",
                samples,
                format!(
                    "times the {grid} grid points makes more runs than a count can hold ({})",
                    usize::MAX
                ),
            ));
        }
        let boundary = spec
            .boundary
            .map(|b| -> Result<Boundary, ScenarioError> {
                let tolerance =
                    check_bracket(b.from, b.to, b.tolerance, "`from`").map_err(|e| {
                        cx.invalid(
                            format!("sweep.boundary.{}", e.field),
                            literal(e.value),
                            e.message,
                        )
                    })?;
                let key = b.key.trim().to_string();
                let path = KeyPath::parse(&key).map_err(|message| {
                    cx.invalid("sweep.boundary.key", format!("{key:?}"), message)
                })?;
                let option_sets = b
                    .options
                    .iter()
                    .map(|o| Override::parse(o))
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(Boundary {
                    key,
                    path,
                    from: b.from,
                    to: b.to,
                    tolerance,
                    options: b.options,
                    option_sets,
                })
            })
            .transpose()?;
        Ok(Self {
            name: spec.name,
            seed: spec.seed,
            overrides,
            parameters,
            samples,
            boundary,
        })
    }
}
