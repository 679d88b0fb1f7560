//! Dotted scenario keys (`vehicle.mass`, `mission[1].altitude`,
//! `wind.mean[0]`), the syntax of `--set`, of sweep parameters and of
//! Python's `Scenario[...]`: parsed once, then looked up in or set on a
//! parsed document.

use std::fmt;

/// One part of a key: a name, optionally indexed (`mission[1]`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyPart {
    /// The table key.
    pub name: String,
    /// The array index, if any.
    pub index: Option<usize>,
}

/// A parsed dotted key.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyPath {
    parts: Vec<KeyPart>,
}

impl KeyPath {
    /// Parses `key`.
    ///
    /// # Errors
    ///
    /// A message when a part is empty or an index is not `name[n]`.
    pub fn parse(key: &str) -> Result<Self, String> {
        let key = key.trim();
        if key.is_empty() {
            return Err("the key is empty".into());
        }
        let parts = key
            .split('.')
            .map(|part| {
                let part = part.trim();
                match part.split_once('[') {
                    None if part.is_empty() => Err(format!("`{key}` has an empty part")),
                    None => Ok(KeyPart {
                        name: part.to_string(),
                        index: None,
                    }),
                    Some((name, rest)) => {
                        let index = rest
                            .strip_suffix(']')
                            .and_then(|i| i.parse().ok())
                            .filter(|_| !name.is_empty())
                            .ok_or_else(|| {
                                format!("`{part}`: expected name[index], e.g. mission[0]")
                            })?;
                        Ok(KeyPart {
                            name: name.to_string(),
                            index: Some(index),
                        })
                    }
                }
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(Self { parts })
    }

    /// The parts, outermost first.
    pub fn parts(&self) -> &[KeyPart] {
        &self.parts
    }

    /// The value at this key in `root`; `None` when it is not there.
    pub fn get<'a>(&self, root: &'a toml::Value) -> Option<&'a toml::Value> {
        let mut node = root;
        for part in &self.parts {
            node = node.get(part.name.as_str())?;
            if let Some(i) = part.index {
                node = node.get(i)?;
            }
        }
        Some(node)
    }

    /// Sets this key to `value` in `root`, creating the tables on the way
    /// (not array entries, which must exist).
    ///
    /// # Errors
    ///
    /// A message when a part is not an array, an index is past the end, or
    /// a key below a value is asked for.
    pub fn set(&self, root: &mut toml::Table, value: toml::Value) -> Result<(), String> {
        let mut node = root;
        let last = self.parts.len() - 1;
        for (i, part) in self.parts.iter().enumerate() {
            let slot = match part.index {
                None if i == last => {
                    node.insert(part.name.clone(), value);
                    return Ok(());
                }
                None => node
                    .entry(part.name.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new())),
                Some(index) => {
                    let array = node
                        .get_mut(&part.name)
                        .and_then(toml::Value::as_array_mut)
                        .ok_or_else(|| {
                            format!("`{}` is not an array in the scenario", part.name)
                        })?;
                    let len = array.len();
                    let item = array.get_mut(index).ok_or_else(|| {
                        format!(
                            "`{}[{index}]` does not exist: the array has {len} entries",
                            part.name
                        )
                    })?;
                    if i == last {
                        *item = value;
                        return Ok(());
                    }
                    item
                }
            };
            node = slot.as_table_mut().ok_or_else(|| {
                format!(
                    "`{}` is a value, not a table: cannot set a key below it",
                    part.name
                )
            })?;
        }
        Ok(())
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, part) in self.parts.iter().enumerate() {
            if i > 0 {
                f.write_str(".")?;
            }
            f.write_str(&part.name)?;
            if let Some(index) = part.index {
                write!(f, "[{index}]")?;
            }
        }
        Ok(())
    }
}

/// The value at the dotted `key` (`vehicle.mass`, `mission[1].altitude`)
/// in `root`; `Ok(None)` when it is not there, `Err` with a message when
/// the key is malformed.
///
/// # Errors
///
/// A message when `key` is malformed.
pub fn lookup<'a>(root: &'a toml::Value, key: &str) -> Result<Option<&'a toml::Value>, String> {
    Ok(KeyPath::parse(key)?.get(root))
}

#[cfg(test)]
mod tests {
    //! Keys parse, print back, and reach and set values in a document.

    use super::*;

    #[test]
    fn lookup_follows_dotted_and_indexed_keys() {
        let root: toml::Value = toml::from_str(
            "[vehicle]\nmass = 0.7\n[[mission]]\ntype = \"hover\"\nduration = 2.0\n",
        )
        .unwrap();
        assert_eq!(
            lookup(&root, "vehicle.mass")
                .unwrap()
                .and_then(toml::Value::as_float),
            Some(0.7)
        );
        assert_eq!(
            lookup(&root, "mission[0].duration")
                .unwrap()
                .and_then(toml::Value::as_float),
            Some(2.0)
        );
        assert_eq!(lookup(&root, "mission[3].duration").unwrap(), None);
        assert!(lookup(&root, "mission[x]").is_err());
        assert!(lookup(&root, "a..b").is_err());
        assert!(lookup(&root, "[0]").is_err());
    }

    #[test]
    fn set_creates_tables_but_not_array_entries() {
        let mut t: toml::Table = toml::from_str("[[mission]]\ntype = \"hover\"\n").unwrap();
        let set = |t: &mut toml::Table, k: &str, v: f64| {
            KeyPath::parse(k).unwrap().set(t, toml::Value::Float(v))
        };
        set(&mut t, "wind.dryden.airspeed", 3.0).unwrap();
        set(&mut t, "mission[0].duration", 2.0).unwrap();
        assert_eq!(t["wind"]["dryden"]["airspeed"].as_float(), Some(3.0));
        assert_eq!(t["mission"][0]["duration"].as_float(), Some(2.0));
        let e = set(&mut t, "mission[1].duration", 2.0).unwrap_err();
        assert!(e.contains("the array has 1 entries"), "{e}");
        let e = set(&mut t, "wind.dryden.airspeed.x", 2.0).unwrap_err();
        assert!(e.contains("not a table"), "{e}");
        let e = set(&mut t, "wind[0]", 2.0).unwrap_err();
        assert!(e.contains("not an array"), "{e}");
    }

    #[test]
    fn keys_print_as_written() {
        for k in ["vehicle.mass", "mission[12].points", "wind.mean[0]"] {
            assert_eq!(KeyPath::parse(k).unwrap().to_string(), k);
        }
    }
}
