//! The telemetry channels a Python controller declares, and the output
//! columns of a run whose layout they change.

use std::collections::HashSet;
use std::sync::{Mutex, PoisonError};

use pyo3::prelude::*;
use pyo3::types::PyString;
use quad_control::Channel;
use quad_control::telemetry::MAX_CHANNELS;

use crate::errors;

/// The telemetry channels named by a controller's `channels`, interned:
/// the loop's layout holds `&'static` channels, so each distinct list is
/// leaked once for the life of the process (a sweep of a thousand runs of
/// one controller leaks one list, not a thousand).
// NOTE: rather than a `Layout` that owns its channels: the layout is
// `Copy` and `&'static` through quad-sim, quad-output and the sweeps, and
// a Python controller's list is known when it is built, before the run.
pub(crate) fn intern(channels: Vec<(String, String, String)>) -> &'static [Channel] {
    static LISTS: Mutex<Vec<&'static [Channel]>> = Mutex::new(Vec::new());
    let mut lists = LISTS.lock().unwrap_or_else(PoisonError::into_inner);
    let same = |list: &&&'static [Channel]| {
        list.len() == channels.len()
            && list
                .iter()
                .zip(&channels)
                .all(|(c, (n, u, d))| c.name == n && c.unit == u && c.doc == d)
    };
    if let Some(list) = lists.iter().find(same) {
        return list;
    }
    let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
    let list: &'static [Channel] = Box::leak(
        channels
            .into_iter()
            .map(|(n, u, d)| Channel::new(leak(n), leak(u), leak(d)))
            .collect::<Vec<_>>()
            .into_boxed_slice(),
    );
    lists.push(list);
    list
}

/// The channels a controller object declares (`channels`: names, or
/// `(name, unit[, meaning])` tuples), checked.
pub(super) fn declared_channels(
    object: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<&'static [Channel]> {
    let Ok(declared) = object.getattr("channels") else {
        return Ok(&[]);
    };
    if declared.is_none() {
        return Ok(&[]);
    }
    let bad = |what: String| errors::argument(format!("controller {name}: channels: {what}"));
    let mut out = Vec::new();
    let mut seen = HashSet::new();
    for item in declared
        .try_iter()
        .map_err(|_| bad("expected a list of names or of (name, unit, meaning) tuples".into()))?
    {
        let item = item?;
        let (n, u, d): (String, String, String) = if item.is_instance_of::<PyString>() {
            (item.extract()?, "1".into(), String::new())
        } else if let Ok((n, u)) = item.extract::<(String, String)>() {
            (n, u, String::new())
        } else if let Ok(t) = item.extract::<(String, String, String)>() {
            t
        } else {
            return Err(bad(format!(
                "{}: expected a name or a (name, unit, meaning) tuple",
                crate::args::shown(&item)
            )));
        };
        let ok = !n.is_empty()
            && n.chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            && !n.starts_with(|c: char| c.is_ascii_digit());
        if !ok {
            return Err(bad(format!(
                "{n:?} is not a channel name (lower case letters, digits and _)"
            )));
        }
        if quad_sim::channels::core_index(&n).is_some() {
            return Err(bad(format!("{n:?} is one of quadsim's own channels")));
        }
        if !seen.insert(n.clone()) {
            return Err(bad(format!("{n:?} is named twice")));
        }
        out.push((n, u, d));
    }
    if out.len() > MAX_CHANNELS {
        return Err(bad(format!(
            "{} channels; at most {MAX_CHANNELS}",
            out.len()
        )));
    }
    Ok(intern(out))
}

/// The CSV columns of `columns` (row indices of a run of `from`'s layout)
/// in a run of `to`'s: quadsim's own channels stay, a telemetry channel is
/// found by name, and the default (every channel) stays every channel.
pub(crate) fn remap_columns(
    from: quad_sim::channels::Layout,
    to: quad_sim::channels::Layout,
    columns: &[usize],
) -> PyResult<Vec<usize>> {
    if columns.iter().copied().eq(from.file_order()) {
        return Ok(to.file_order().collect());
    }
    columns
        .iter()
        .map(|&i| {
            let name = from.channel(i).name;
            to.index_of(name).ok_or_else(|| {
                errors::scenario(format!(
                    "output.channels: the controller logs no `{name}`; its channels are {:?}",
                    to.controller().iter().map(|c| c.name).collect::<Vec<_>>()
                ))
            })
        })
        .collect()
}
