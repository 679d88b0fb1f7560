//! serde's errors, said as [`ScenarioError`]s: an unknown key with the
//! nearest valid one and the keys allowed there, a missing key, a value of
//! the wrong type; each with its dotted key and, from a file, its place.

use super::error::{Location, ScenarioError};
use super::spans::Spans;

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

/// The error of deserializing the value at `path` (dotted, as
/// [`serde_path_to_error`] names it; empty at the root) with serde's
/// `message`, located by `spans` when the key is in the file.
pub(crate) fn classify(
    origin: &str,
    spans: Option<&Spans>,
    path: &str,
    message: &str,
) -> ScenarioError {
    let origin = origin.to_string();
    let value_at = |p: &str| spans.and_then(|s| s.value(p));
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let (field, expected) = rest.split_once('`').unwrap_or((rest, ""));
        let allowed = backticked(expected);
        // serde's path names the unknown key itself, or its table.
        let parent = match path.strip_suffix(field) {
            Some("") => None,
            Some(p) if p.ends_with('.') => Some(p.trim_end_matches('.').to_string()),
            _ if path.is_empty() || path == "." => None,
            _ => Some(path.to_string()),
        };
        let join = |k: &str| match &parent {
            Some(p) => format!("{p}.{k}"),
            None => k.to_string(),
        };
        let key = join(field);
        let suggestion = renamed(field)
            .filter(|new| allowed.iter().any(|a| a == new))
            .or_else(|| nearest(field, &allowed))
            .map(join);
        return ScenarioError::UnknownKey {
            origin,
            at: spans.and_then(|s| s.key(&key)),
            key,
            suggestion,
            allowed,
            tagged: None,
        };
    }
    let key = if path == "." {
        String::new()
    } else {
        path.to_string()
    };
    if let Some(rest) = message.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        let table = key.clone();
        let key = if key.is_empty() {
            field.to_string()
        } else {
            format!("{key}.{field}")
        };
        return ScenarioError::Type {
            origin,
            at: value_at(&table),
            key,
            message: "this key is required".to_string(),
        };
    }
    let message = match message.strip_prefix("invalid length ") {
        Some(rest) if rest.ends_with("expected fewer elements in array") => {
            let n = rest.split(',').next().unwrap_or("?");
            format!("an array of {n} elements is too long for this key")
        }
        _ => plain(message.trim()),
    };
    ScenarioError::Type {
        origin,
        at: value_at(&key),
        key,
        message,
    }
}

/// serde's `message` without the Rust types it names (`expected struct
/// GustSpec` is `expected a table`) and with its numbers short (`1e308`,
/// not 309 digits).
fn plain(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(at) = rest.find("expected ") {
        let (before, after) = rest.split_at(at + "expected ".len());
        out.push_str(before);
        let (what, tail) = [
            ("struct ", "a table"),
            ("tuple struct ", "a value"),
            ("enum ", "one of its names"),
        ]
        .iter()
        .find_map(|(kind, said)| {
            let name_and_tail = after.strip_prefix(kind)?;
            let end = name_and_tail
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(name_and_tail.len());
            Some((*said, &name_and_tail[end..]))
        })
        .unwrap_or(("", after));
        out.push_str(what);
        rest = tail;
    }
    out.push_str(rest);
    quad_sim::text::short_numbers(&out)
}

/// A syntax error of the TOML reader, or (for an integer beyond TOML's
/// 64-bit range, which the reader reports by position) a value error of the
/// key there.
pub(crate) fn syntax(origin: &str, source: &str, e: &toml::de::Error) -> ScenarioError {
    let message = e.message().trim();
    if message.contains("value was too large") {
        let spans = Spans::of(source);
        let key = e
            .span()
            .and_then(|s| spans.path_at(s.start))
            .unwrap_or("")
            .to_string();
        return ScenarioError::Type {
            origin: origin.to_string(),
            at: e.span().map(|s| Location::boxed(source, s)),
            key,
            message: format!(
                "integer out of range: TOML integers are 64-bit signed, at most {}",
                i64::MAX
            ),
        };
    }
    ScenarioError::Syntax {
        origin: origin.to_string(),
        at: e.span().map(|s| Location::boxed(source, s)),
        message: message.to_string(),
    }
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
        .filter(|(d, c)| *d <= (c.len().max(word.len()) / 3).max(2))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c.as_str())
}

#[cfg(test)]
mod tests {
    //! Unknown keys get their nearest valid name (or their new one).

    use super::*;

    #[test]
    fn unknown_keys_name_the_nearest_and_the_allowed() {
        let e = classify(
            "s.toml",
            None,
            "vehicle.masss",
            "unknown field `masss`, expected one of `preset`, `mass`, `gravity`",
        );
        match e {
            ScenarioError::UnknownKey {
                key,
                suggestion,
                allowed,
                ..
            } => {
                assert_eq!(key, "vehicle.masss");
                assert_eq!(suggestion.as_deref(), Some("vehicle.mass"));
                assert_eq!(allowed, ["preset", "mass", "gravity"]);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn serde_messages_name_no_rust_type_and_print_numbers_short() {
        let long = format!("{}", 1e30_f64);
        let said = plain(&format!(
            "invalid type: floating point `{long}.0`, expected struct GustSpec"
        ));
        assert_eq!(
            said,
            "invalid type: floating point `1e30`, expected a table"
        );
        assert_eq!(
            plain("invalid type: string \"a\", expected enum Shape"),
            "invalid type: string \"a\", expected one of its names"
        );
        assert_eq!(plain("expected a sequence"), "expected a sequence");
    }

    #[test]
    fn renamed_keys_suggest_their_new_names() {
        for (old, new) in RENAMED {
            let message = format!(
                "unknown field `{old}`, expected one of `mass`, `{new}`, `drag_coefficient`"
            );
            match classify("s.toml", None, &format!("vehicle.{old}"), &message) {
                ScenarioError::UnknownKey { suggestion, .. } => {
                    assert_eq!(suggestion, Some(format!("vehicle.{new}")));
                }
                other => panic!("{other:?}"),
            }
        }
    }
}
