//! From TOML text (and `--set` overrides) to the typed [`Scenario`], with
//! errors that point at the file, line and column, and name the key.

use serde::de::DeserializeOwned;

use super::error::{Location, ScenarioError};
use super::schema::Scenario;

/// Parses scenario text. `origin` names it in errors (a path or `<string>`).
/// `overrides` are `KEY=VALUE` strings with dotted keys
/// (`vehicle.mass=0.8`, `mission[1].altitude=2`), applied in order.
pub fn parse(source: &str, origin: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    if overrides.is_empty() {
        // Straight from the text: errors keep their spans.
        let de = toml::Deserializer::parse(source).map_err(|e| syntax(origin, source, &e))?;
        return deserialize(de, origin, Some(source));
    }
    let mut table: toml::Table = toml::from_str(source).map_err(|e| syntax(origin, source, &e))?;
    for arg in overrides {
        apply_override(&mut table, arg)?;
    }
    deserialize(table, origin, None)
}

/// Parses a `[sweep]`-style or other document of type `D` with the same
/// error reporting as scenarios.
pub fn parse_document<D: DeserializeOwned>(source: &str, origin: &str) -> Result<D, ScenarioError> {
    let de = toml::Deserializer::parse(source).map_err(|e| syntax(origin, source, &e))?;
    deserialize(de, origin, Some(source))
}

fn syntax(origin: &str, source: &str, e: &toml::de::Error) -> ScenarioError {
    ScenarioError::Syntax {
        origin: origin.to_string(),
        at: e.span().map(|s| Location::boxed(source, s)),
        message: e.message().trim().to_string(),
    }
}

fn deserialize<'de, D, T>(de: D, origin: &str, source: Option<&str>) -> Result<T, ScenarioError>
where
    D: serde::Deserializer<'de, Error = toml::de::Error>,
    T: serde::Deserialize<'de>,
{
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let at = source
            .zip(inner.span())
            .map(|(s, span)| Location::boxed(s, span));
        classify(origin, at, &path, inner.message())
    })
}

/// Turns serde's message into an unknown-key or a type error.
fn classify(origin: &str, at: Option<Box<Location>>, path: &str, message: &str) -> ScenarioError {
    let origin = origin.to_string();
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let (field, expected) = rest.split_once('`').unwrap_or((rest, ""));
        let allowed = backticked(expected);
        let parent = path
            .rsplit_once('.')
            .map(|(p, _)| p)
            .filter(|_| path.ends_with(field));
        let parent = match parent {
            Some(p) => Some(p.to_string()),
            None if path == field || path == "." || path.is_empty() => None,
            None => Some(path.to_string()),
        };
        let join = |k: &str| match &parent {
            Some(p) => format!("{p}.{k}"),
            None => k.to_string(),
        };
        let suggestion = renamed(field)
            .filter(|new| allowed.iter().any(|a| a == new))
            .or_else(|| nearest(field, &allowed))
            .map(join);
        return ScenarioError::UnknownKey {
            origin,
            at,
            key: join(field),
            suggestion,
            allowed,
        };
    }
    let key = if path == "." {
        String::new()
    } else {
        path.to_string()
    };
    if let Some(rest) = message.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        let key = if key.is_empty() {
            field.to_string()
        } else {
            format!("{key}.{field}")
        };
        return ScenarioError::Type {
            origin,
            at,
            key,
            message: "this key is required".to_string(),
        };
    }
    ScenarioError::Type {
        origin,
        at,
        key,
        message: message.trim().to_string(),
    }
}

/// Keys that were renamed, with their new names: an old file gets the new
/// name as its suggestion (the nearest name by spelling can be another
/// quantity: `drag_coeff` is nearest to `drag_coefficient`, the
/// translational drag, but was the rotor's torque coefficient).
const RENAMED: [(&str, &str); 2] = [
    ("thrust_coeff", "thrust_coefficient"),
    ("drag_coeff", "torque_coefficient"),
];

fn renamed(key: &str) -> Option<&'static str> {
    RENAMED
        .iter()
        .find(|(old, _)| *old == key)
        .map(|(_, new)| *new)
}

/// The backticked words of serde's "expected one of `a`, `b`" text.
fn backticked(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The candidate closest to `word`, if reasonably close.
pub(crate) fn nearest<'a>(word: &str, candidates: &'a [String]) -> Option<&'a str> {
    candidates
        .iter()
        .map(|c| (strsim::damerau_levenshtein(word, c), c))
        .filter(|(d, c)| *d <= (c.len().max(word.len()) / 2).max(2))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c.as_str())
}

/// Applies one `KEY=VALUE` override to the parsed table. VALUE is read as a
/// TOML value (`0.8`, `true`, `[1, 2, 3]`, `"sat"`); anything that is not
/// valid TOML is taken as a string.
fn apply_override(table: &mut toml::Table, arg: &str) -> Result<(), ScenarioError> {
    let err = |message: String| ScenarioError::Override {
        arg: arg.to_string(),
        message,
    };
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| err("expected KEY=VALUE, e.g. vehicle.mass=0.8".into()))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(err("the key is empty".into()));
    }
    let value = parse_value(value.trim());
    let parts = split_key(key).map_err(err)?;
    let mut node = table;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        let slot = match part.index {
            None if last => {
                node.insert(part.name.to_string(), value);
                return Ok(());
            }
            None => node
                .entry(part.name.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            Some(index) => {
                let array = node
                    .get_mut(part.name)
                    .and_then(toml::Value::as_array_mut)
                    .ok_or_else(|| {
                        err(format!("`{}` is not an array in the scenario", part.name))
                    })?;
                let len = array.len();
                let item = array.get_mut(index).ok_or_else(|| {
                    err(format!(
                        "`{}[{index}]` does not exist: the array has {len} entries",
                        part.name
                    ))
                })?;
                if last {
                    *item = value;
                    return Ok(());
                }
                item
            }
        };
        node = slot.as_table_mut().ok_or_else(|| {
            err(format!(
                "`{}` is a value, not a table: cannot set a key below it",
                part.name
            ))
        })?;
    }
    Ok(())
}

/// The value at the dotted `key` (`vehicle.mass`, `mission[1].altitude`, the
/// syntax of `--set`) in `root`; `Ok(None)` when it is not there, `Err` with
/// a message when the key is malformed.
pub fn lookup<'a>(root: &'a toml::Value, key: &str) -> Result<Option<&'a toml::Value>, String> {
    let mut node = root;
    for part in split_key(key)? {
        let Some(next) = node.get(part.name) else {
            return Ok(None);
        };
        node = match part.index {
            None => next,
            Some(i) => match next.get(i) {
                Some(item) => item,
                None => return Ok(None),
            },
        };
    }
    Ok(Some(node))
}

fn parse_value(text: &str) -> toml::Value {
    let doc = format!("v = {text}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(text.to_string())),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

struct KeyPart<'a> {
    name: &'a str,
    index: Option<usize>,
}

fn split_key(key: &str) -> Result<Vec<KeyPart<'_>>, String> {
    key.split('.')
        .map(|part| {
            let part = part.trim();
            match part.split_once('[') {
                None if part.is_empty() => Err(format!("`{key}` has an empty part")),
                None => Ok(KeyPart {
                    name: part,
                    index: None,
                }),
                Some((name, rest)) => {
                    let index = rest
                        .strip_suffix(']')
                        .and_then(|i| i.parse().ok())
                        .ok_or_else(|| {
                            format!("`{part}`: expected name[index], e.g. mission[0]")
                        })?;
                    Ok(KeyPart {
                        name,
                        index: Some(index),
                    })
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_key_names_path_and_nearest() {
        let e = parse("name = \"a\"\n[vehicle]\nmasss = 1.0\n", "s.toml", &[]).unwrap_err();
        match &e {
            ScenarioError::UnknownKey {
                key,
                suggestion,
                at,
                ..
            } => {
                assert_eq!(key, "vehicle.masss");
                assert_eq!(suggestion.as_deref(), Some("vehicle.mass"));
                let at = at.as_ref().unwrap();
                assert_eq!((at.line, at.column), (3, 1));
            }
            other => panic!("{other:?}"),
        }
        assert!(
            e.to_string()
                .starts_with("s.toml:3:1: unknown key `vehicle.masss`"),
            "{e}"
        );
    }

    #[test]
    fn renamed_keys_suggest_their_new_names() {
        for (old, new) in RENAMED {
            let src = format!("name = \"a\"\n[vehicle]\n{old} = 1e-5\n");
            match parse(&src, "s.toml", &[]).unwrap_err() {
                ScenarioError::UnknownKey { suggestion, .. } => {
                    assert_eq!(suggestion, Some(format!("vehicle.{new}")));
                }
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn syntax_error_has_line_and_column() {
        let e = parse("name = \"a\"\n[sim]\nduration = 1.0.0\n", "s.toml", &[]).unwrap_err();
        assert!(
            matches!(&e, ScenarioError::Syntax { at: Some(l), .. } if l.line == 3),
            "{e:?}"
        );
    }

    #[test]
    fn overrides_set_nested_and_indexed_keys() {
        let src = "name = \"a\"\n[[mission]]\ntype = \"takeoff\"\naltitude = 1.0\n";
        let s = parse(
            src,
            "s.toml",
            &[
                "vehicle.mass=0.8".into(),
                "mission[0].altitude=2".into(),
                "sim.seed=7".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.vehicle.mass, Some(0.8));
        assert_eq!(s.mission[0].altitude, Some(2.0));
        assert_eq!(s.sim.seed, 7);
    }

    #[test]
    fn override_of_unknown_key_is_an_unknown_key_error() {
        let e = parse("name = \"a\"\n", "s.toml", &["vehicle.mas=0.8".into()]).unwrap_err();
        assert!(
            matches!(&e, ScenarioError::UnknownKey { key, .. } if key == "vehicle.mas"),
            "{e:?}"
        );
    }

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
    }

    #[test]
    fn malformed_override_is_rejected() {
        let e = parse("name = \"a\"\n", "s.toml", &["vehicle.mass".into()]).unwrap_err();
        assert!(matches!(e, ScenarioError::Override { .. }));
    }
}
