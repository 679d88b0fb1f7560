//! Where each key of a scenario file is: the source's byte ranges of every
//! key and value by dotted path (`vehicle.mass`, `mission[1].altitude`,
//! `wind.mean[0]`), so that errors found after parsing (a type error, a
//! value out of range) still point at the file's line and column.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

use toml::de::{DeTable, DeValue};

use super::error::Location;

/// Byte ranges of a key and of its value in the source.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Entry {
    key: Range<usize>,
    value: Range<usize>,
}

/// The locations of a source's keys and values, by dotted path.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Spans {
    source: Arc<str>,
    entries: HashMap<String, Entry>,
}

impl Spans {
    /// Indexes `source`, whose syntax is valid (an unparsable source gives
    /// an empty index).
    pub fn of(source: &str) -> Self {
        let mut entries = HashMap::new();
        if let Ok(root) = DeTable::parse(source) {
            walk_table(root.get_ref(), "", &mut entries);
        }
        Self {
            source: Arc::from(source),
            entries,
        }
    }

    /// True when nothing is indexed (no source).
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The location of the value at `path`, if the source has it.
    pub fn value(&self, path: &str) -> Option<Box<Location>> {
        let e = self.entries.get(path)?;
        Some(Location::boxed(&self.source, e.value.clone()))
    }

    /// The location of the key at `path` (for an unknown key), if the
    /// source has it.
    pub fn key(&self, path: &str) -> Option<Box<Location>> {
        let e = self.entries.get(path)?;
        Some(Location::boxed(&self.source, e.key.clone()))
    }

    /// The path whose value starts at byte `start` (to name the key of an
    /// error the TOML reader located by position only).
    pub fn path_at(&self, start: usize) -> Option<&str> {
        self.entries
            .iter()
            .filter(|(_, e)| e.value.start == start)
            .map(|(p, _)| p.as_str())
            .max_by_key(|p| p.len())
    }

    /// Forgets `path` and every path below it (an override replaced them:
    /// their errors are the override's, not the file's).
    pub fn forget(&mut self, path: &str) {
        self.entries.retain(|p, _| {
            !(p == path
                || p.strip_prefix(path)
                    .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('[')))
        });
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

fn walk_table(table: &DeTable<'_>, prefix: &str, out: &mut HashMap<String, Entry>) {
    for (key, value) in table {
        let path = join(prefix, key.get_ref());
        out.insert(
            path.clone(),
            Entry {
                key: key.span(),
                value: value.span(),
            },
        );
        walk_value(value.get_ref(), &path, out);
    }
}

fn walk_value(value: &DeValue<'_>, path: &str, out: &mut HashMap<String, Entry>) {
    match value {
        DeValue::Table(t) => walk_table(t, path, out),
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.insert(
                    p.clone(),
                    Entry {
                        key: item.span(),
                        value: item.span(),
                    },
                );
                walk_value(item.get_ref(), &p, out);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    //! Every key, table and array element of a file is found by its path.

    use super::*;

    const SOURCE: &str = "name = \"a\"\n[vehicle]\nmass = 0.8\ninertia = [1.0, 2.0, 3.0]\n\
                          [[mission]]\ntype = \"hover\"\nduration = 2.0\n\
                          [noise]\nposition = { sigma = [0.1, 0.2, 0.3] }\n";

    #[test]
    fn keys_values_and_elements_have_their_lines_and_columns() {
        let spans = Spans::of(SOURCE);
        let at = |l: Option<Box<Location>>| l.map(|l| (l.line, l.column));
        assert_eq!(at(spans.value("vehicle.mass")), Some((3, 8)));
        assert_eq!(at(spans.key("vehicle.mass")), Some((3, 1)));
        assert_eq!(at(spans.value("vehicle.inertia[1]")), Some((4, 17)));
        assert_eq!(at(spans.value("mission[0].duration")), Some((7, 12)));
        assert_eq!(at(spans.value("noise.position.sigma[2]")), Some((9, 33)));
        assert_eq!(spans.value("vehicle.gravity"), None);
        let start = SOURCE.find("0.8").unwrap();
        assert_eq!(spans.path_at(start), Some("vehicle.mass"));
    }

    #[test]
    fn forgetting_a_key_forgets_what_is_below_it() {
        let mut spans = Spans::of(SOURCE);
        spans.forget("vehicle.inertia");
        assert!(spans.value("vehicle.inertia").is_none());
        assert!(spans.value("vehicle.inertia[0]").is_none());
        assert!(spans.value("vehicle.mass").is_some());
        spans.forget("mission[0]");
        assert!(spans.value("mission[0].type").is_none());
    }
}
