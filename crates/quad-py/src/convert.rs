//! Conversions between Python values and TOML or JSON values, and dotted
//! scenario keys (`vehicle.mass`, `mission[1].altitude`).

use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use quad_scenario::Override;

/// A Python value as a TOML value: bool, int, float, str, a sequence (list,
/// tuple, numpy array) or a mapping with str keys (entries whose value is
/// `None` are left out). `what` names the value in errors.
pub fn to_toml(value: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    to_toml_at(value, what, 0)
}

/// The deepest nesting of dicts and lists a Python value may have: the
/// limit the TOML parser gives scenario text (`toml`'s recursion limit), so
/// a dict and its TOML text are refused alike. Without it a dict that
/// contains itself, or one nested 10,000 deep, overflowed the stack (a
/// segfault of the interpreter).
pub const MAX_DEPTH: usize = 80;

/// The `ScenarioError` of a value nested deeper than [`MAX_DEPTH`] at `what`.
fn too_deep(what: &str) -> PyErr {
    // NOTE: the key of a self-referential dict repeats itself MAX_DEPTH
    // times; its start says where it is.
    let mut at: String = what.chars().take(60).collect();
    if at.len() < what.len() {
        at.push('…');
    }
    crate::errors::scenario(format!(
        "{at}: nested more than {MAX_DEPTH} dicts or lists deep (a dict or list that contains \
         itself?): cannot recurse further; max recursion depth met"
    ))
}

/// [`to_toml`] of a value `depth` dicts or lists down.
fn to_toml_at(value: &Bound<'_, PyAny>, what: &str, depth: usize) -> PyResult<toml::Value> {
    if depth > MAX_DEPTH {
        return Err(too_deep(what));
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        let i: i64 = value.extract().map_err(|_| {
            crate::errors::scenario(format!(
                "{what}: the integer {value} does not fit in a TOML integer (-2**63 to 2**63 - 1)"
            ))
        })?;
        return Ok(toml::Value::Integer(i));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(dict_to_table_at(dict, what, depth)?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()?
            .enumerate()
            .map(|(i, item)| to_toml_at(&item?, &format!("{what}[{i}]"), depth + 1))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    // numpy arrays and scalars (np.int64 is not an int): their Python form.
    if value.hasattr("tolist")? {
        let plain = value.call_method0("tolist")?;
        if !plain.is(value) {
            return to_toml_at(&plain, what, depth + 1);
        }
    }
    if value.is_none() {
        return Err(crate::errors::argument(format!(
            "{what}: None has no TOML form; leave the key out instead"
        )));
    }
    let ty = value.get_type().name()?;
    Err(crate::errors::argument(format!(
        "{what}: a {ty} has no TOML form (use bool, int, float, str, a list or a dict)"
    )))
}

/// A Python dict with str keys as a TOML table; `None` values are left out.
pub fn dict_to_table(dict: &Bound<'_, PyDict>, what: &str) -> PyResult<toml::Table> {
    dict_to_table_at(dict, what, 0)
}

/// [`dict_to_table`] of a dict `depth` dicts or lists down.
fn dict_to_table_at(dict: &Bound<'_, PyDict>, what: &str, depth: usize) -> PyResult<toml::Table> {
    if depth > MAX_DEPTH {
        return Err(too_deep(what));
    }
    let mut table = toml::Table::new();
    for (k, v) in dict.iter() {
        let key: String = k.extract().map_err(|_| {
            crate::errors::argument(format!(
                "{what}: keys must be str, got {}",
                k.repr().map_or_else(|_| "?".into(), |r| r.to_string())
            ))
        })?;
        if v.is_none() {
            continue;
        }
        let path = if what.is_empty() {
            key.clone()
        } else {
            format!("{what}.{key}")
        };
        table.insert(key, to_toml_at(&v, &path, depth + 1)?);
    }
    Ok(table)
}

/// A TOML value as a Python value (tables as dicts, arrays as lists, dates
/// as their TOML text).
pub fn from_toml<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(s) => s.into_bound_py_any(py)?,
        toml::Value::Integer(i) => i.into_bound_py_any(py)?,
        toml::Value::Float(f) => f.into_bound_py_any(py)?,
        toml::Value::Boolean(b) => b.into_bound_py_any(py)?,
        toml::Value::Datetime(d) => d.to_string().into_bound_py_any(py)?,
        toml::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(from_toml(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(table) => table_to_dict(py, table)?.into_any(),
    })
}

/// A TOML table as a Python dict.
pub fn table_to_dict<'py>(py: Python<'py>, table: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (k, v) in table {
        dict.set_item(k, from_toml(py, v)?)?;
    }
    Ok(dict)
}

/// A JSON value as a Python value (`null` as `None`).
pub fn from_json<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as J;
    Ok(match value {
        J::Null => py.None().into_bound(py),
        J::Bool(b) => b.into_bound_py_any(py)?,
        J::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_bound_py_any(py)?,
            (None, Some(u)) => u.into_bound_py_any(py)?,
            _ => n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?,
        },
        J::String(s) => s.into_bound_py_any(py)?,
        J::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(from_json(py, item)?)?;
            }
            list.into_any()
        }
        J::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, from_json(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// The overrides (the CLI's `--set`) of Python arguments: a dict
/// `{key: value}`, or a list of `"KEY=VALUE"` strings, then the keyword
/// arguments (where `__` stands for `.`: `sim__duration=5`). Python values
/// become TOML values directly; only `"KEY=VALUE"` strings are parsed.
pub fn overrides(
    positional: Option<&Bound<'_, PyAny>>,
    keywords: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<Override>> {
    let mut out = Vec::new();
    if let Some(p) = positional.filter(|p| !p.is_none()) {
        if let Ok(dict) = p.cast::<PyDict>() {
            for (k, v) in dict.iter() {
                out.push(assignment(&k.extract::<String>()?, &v)?);
            }
        } else if p.is_instance_of::<PyString>() {
            return Err(crate::errors::argument(
                "overrides: expected a dict {\"vehicle.mass\": 0.8} or a list of \"KEY=VALUE\" strings, got a str",
            ));
        } else {
            for item in p.try_iter()? {
                let text = item?.extract::<String>().map_err(|_| {
                    crate::errors::argument(
                        "overrides: a list of overrides must hold \"KEY=VALUE\" strings",
                    )
                })?;
                out.push(Override::parse(&text).map_err(|e| crate::errors::from_scenario(&e))?);
            }
        }
    }
    if let Some(kw) = keywords {
        for (k, v) in kw.iter() {
            let key = k.extract::<String>()?.replace("__", ".");
            out.push(assignment(&key, &v)?);
        }
    }
    Ok(out)
}

/// The override of `key` with the TOML form of `value`.
pub fn assignment(key: &str, value: &Bound<'_, PyAny>) -> PyResult<Override> {
    let value = to_toml(value, key)?;
    Override::new(key, value).map_err(|e| crate::errors::from_scenario(&e))
}

/// The overrides as `KEY=VALUE` strings (what the CLI's `--set` would say).
pub fn args(overrides: &[Override]) -> Vec<String> {
    overrides.iter().map(|o| o.arg.clone()).collect()
}

/// The value at dotted `key` in `root`, or `None` when it is not there
/// (quad-sim's `--set` key syntax; a malformed key is a `KeyError`).
pub fn lookup<'a>(root: &'a toml::Value, key: &str) -> PyResult<Option<&'a toml::Value>> {
    quad_scenario::lookup(root, key).map_err(|e| {
        PyKeyError::new_err(format!(
            "{e} (expected a dotted key such as vehicle.mass or mission[1].altitude)"
        ))
    })
}

/// A sequence of exactly `N` floats (list, tuple, numpy array).
pub fn floats<const N: usize>(value: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; N]> {
    let plain = if value.hasattr("tolist")? {
        value.call_method0("tolist")?
    } else {
        value.clone()
    };
    let shape = value
        .getattr("shape")
        .ok()
        .map(|s| format!(" (an array of shape {})", crate::args::shown(&s)))
        .unwrap_or_default();
    let v: Vec<f64> = plain.extract().map_err(|_| {
        crate::errors::argument(format!(
            "{what} = {}{shape}: expected a sequence of {N} numbers",
            crate::args::shown(value)
        ))
    })?;
    let v: [f64; N] = v.try_into().map_err(|v: Vec<f64>| {
        crate::errors::argument(format!(
            "{what}: expected {N} numbers, got {}{shape}",
            v.len()
        ))
    })?;
    Ok(v)
}

/// A scenario built from Python values for some of its tables (the dicts
/// of `vehicle`, `initial`, `noise`, `wind`, `controller`; the list of
/// dicts of `disturbance`), everything else at its default, validated.
/// Errors name the keys as a scenario file would (`vehicle.mass`,
/// `disturbance[0].end`).
pub fn partial_plan(
    origin: &str,
    tables: &[(&str, Option<&Bound<'_, PyAny>>)],
) -> PyResult<quad_scenario::Plan> {
    let mut root = toml::Table::new();
    root.insert("name".into(), toml::Value::String("python".into()));
    for (name, value) in tables {
        if let Some(v) = value.filter(|v| !v.is_none()) {
            let value = if *name == "disturbance" {
                if !v.is_instance_of::<PyList>() && !v.is_instance_of::<PyTuple>() {
                    return Err(crate::errors::scenario(format!(
                        "{name}: expected a list of dicts of `[[{name}]]` keys of a scenario file"
                    )));
                }
                to_toml(v, name)?
            } else {
                let dict = v.cast::<PyDict>().map_err(|_| {
                    crate::errors::argument(format!(
                        "{name}: expected a dict of `[{name}]` keys of a scenario file"
                    ))
                })?;
                toml::Value::Table(dict_to_table(dict, name)?)
            };
            root.insert((*name).into(), value);
        }
    }
    quad_scenario::Document::from_table(root, origin)
        .plan_tables()
        .map_err(|e| crate::errors::from_scenario(&e))
}

/// A seed argument: a Python int from 0 to 2**64 − 1, or `None`. Anything
/// else is a `ScenarioError` naming `what` (pyo3's own `u64` conversion
/// raises `OverflowError` or `TypeError`, which are not `QuadsimError`s).
pub fn seed(value: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<u64>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    let bad = || {
        crate::errors::argument(format!(
            "{what} must be an integer from 0 to 2**64 - 1, got {}",
            crate::args::shown(value)
        ))
    };
    if value.is_instance_of::<PyBool>() || !value.is_instance_of::<PyInt>() {
        return Err(bad());
    }
    value.extract::<u64>().map(Some).map_err(|_| bad())
}
