//! Every argument a caller passes, converted with an error that names it.
//!
//! pyo3's own conversions of a `#[pyfunction]`'s typed parameters raise
//! `TypeError` and `OverflowError`, which are not `QuadsimError`s, and
//! print the value in full (`10**400` as 401 digits). The bindings take
//! user arguments as Python objects and convert them here instead: a bad
//! one is an `ArgumentError` (a `ScenarioError`, so a `ValueError`, and a
//! `TypeError`) whose message names the argument, what it got (shortened)
//! and what is allowed (issue 28, item 17).

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString};

use crate::errors;

/// `value`'s repr, at most 40 characters (a 400-digit int is cut).
pub fn shown(value: &Bound<'_, PyAny>) -> String {
    let repr = value
        .repr()
        .map_or_else(|_| "?".to_owned(), |r| r.to_string());
    let chars = repr.chars().count();
    if chars <= 40 {
        repr
    } else {
        let head: String = repr.chars().take(20).collect();
        let tail: String = repr.chars().skip(chars - 8).collect();
        format!("{head}…{tail} ({chars} characters)")
    }
}

fn is_int(value: &Bound<'_, PyAny>) -> bool {
    // NOTE: numpy's integers are not `int`s but have `__index__`; a bool
    // is an `int` but never meant as a count.
    !value.is_instance_of::<PyBool>()
        && (value.is_instance_of::<PyInt>() || value.hasattr("__index__").unwrap_or(false))
}

/// Refuses, naming `name`, a value that is not an `int`, a `float` or a
/// numpy number (a bool or a string is not one).
fn expect_number(value: &Bound<'_, PyAny>, name: &str) -> PyResult<()> {
    let number = !value.is_instance_of::<PyBool>()
        && !value.is_instance_of::<PyString>()
        && (value.is_instance_of::<PyFloat>() || is_int(value) || value.hasattr("__float__")?);
    if number {
        Ok(())
    } else {
        Err(errors::argument(format!(
            "{name} = {}: expected a number",
            shown(value)
        )))
    }
}

/// A float, maybe not finite: an `int`, a `float` or a numpy number (not a
/// bool or a string); an int too large for a float is refused.
pub fn number(value: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    expect_number(value, name)?;
    value.extract::<f64>().map_err(|_| {
        errors::argument(format!(
            "{name} = {}: too large for a float (at most about 1.8e308 in magnitude)",
            shown(value)
        ))
    })
}

/// A finite float: an `int`, a `float` or a numpy number (not a bool or a
/// string).
pub fn float(value: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    expect_number(value, name)?;
    match value.extract::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) | Err(_) => Err(errors::argument(format!(
            "{name} = {}: expected a finite number (at most about 1.8e308 in magnitude)",
            shown(value)
        ))),
    }
}

/// `None` or [`float`].
pub fn optional_float(value: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<f64>> {
    value
        .filter(|v| !v.is_none())
        .map(|v| float(v, name))
        .transpose()
}

/// An integer in `[min, max]`.
pub fn integer(value: &Bound<'_, PyAny>, name: &str, min: u64, max: u64) -> PyResult<u64> {
    let range = || {
        if max == u64::MAX {
            format!("an integer of at least {min}")
        } else {
            format!("an integer from {min} to {max}")
        }
    };
    if !is_int(value) {
        return Err(errors::argument(format!(
            "{name} = {}: expected {}",
            shown(value),
            range()
        )));
    }
    match value.extract::<u64>() {
        Ok(n) if (min..=max).contains(&n) => Ok(n),
        _ => Err(errors::argument(format!(
            "{name} = {}: expected {}",
            shown(value),
            range()
        ))),
    }
}

/// A count in `[min, max]`.
pub fn count(value: &Bound<'_, PyAny>, name: &str, min: usize, max: usize) -> PyResult<usize> {
    let n = integer(value, name, min as u64, max as u64)?;
    Ok(usize::try_from(n).unwrap_or(usize::MAX))
}

/// `None` or [`count`].
pub fn optional_count(
    value: Option<&Bound<'_, PyAny>>,
    name: &str,
    min: usize,
    max: usize,
) -> PyResult<Option<usize>> {
    value
        .filter(|v| !v.is_none())
        .map(|v| count(v, name, min, max))
        .transpose()
}

/// A `str`.
pub fn string(value: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    value
        .extract::<String>()
        .map_err(|_| errors::argument(format!("{name} = {}: expected a str", shown(value))))
}

/// `None` or [`string`].
pub fn optional_string(value: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<String>> {
    value
        .filter(|v| !v.is_none())
        .map(|v| string(v, name))
        .transpose()
}

/// A path: a `str` or an `os.PathLike`.
pub fn path(value: &Bound<'_, PyAny>, name: &str) -> PyResult<PathBuf> {
    value.extract::<PathBuf>().map_err(|_| {
        errors::argument(format!(
            "{name} = {}: expected a path (str or os.PathLike)",
            shown(value)
        ))
    })
}
