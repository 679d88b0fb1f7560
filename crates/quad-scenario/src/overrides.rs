//! `--set KEY=VALUE` overrides: a key and a TOML value, parsed once, then
//! set on a parsed [`Document`](super::Document) (never on text).

use super::error::ScenarioError;
use super::key::KeyPath;

/// One override: `vehicle.mass=0.8`, `mission[1].altitude=2`.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// As given (for messages), or `KEY=<value>` for an override built in
    /// code.
    pub arg: String,
    /// The key.
    pub key: KeyPath,
    /// The value.
    pub value: toml::Value,
}

impl Override {
    /// Parses `KEY=VALUE`. VALUE is read as a TOML value (`0.8`, `true`,
    /// `[1, 2, 3]`, `"sat"`, `{ kind = "sat", boundary_layer = 0.2 }`);
    /// anything that is not valid TOML is taken as a string.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Override`] naming the argument.
    pub fn parse(arg: &str) -> Result<Self, ScenarioError> {
        let err = |message: String| ScenarioError::Override {
            arg: arg.to_string(),
            message,
        };
        let (key, value) = arg
            .split_once('=')
            .ok_or_else(|| err("expected KEY=VALUE, e.g. vehicle.mass=0.8".into()))?;
        let key = KeyPath::parse(key).map_err(err)?;
        Ok(Self {
            arg: arg.to_string(),
            key,
            value: parse_value(value.trim()).map_err(err)?,
        })
    }

    /// An override of `key` with `value`, built in code (a sweep's sampled
    /// value, Python's `Scenario[key] = value`): no text is parsed.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Override`] when `key` is malformed.
    pub fn new(key: &str, value: toml::Value) -> Result<Self, ScenarioError> {
        let arg = format!("{key}={value}");
        let key = KeyPath::parse(key).map_err(|message| ScenarioError::Override {
            arg: arg.clone(),
            message,
        })?;
        Ok(Self { arg, key, value })
    }

    /// Parses every argument.
    ///
    /// # Errors
    ///
    /// The first malformed one's.
    pub fn parse_all(args: &[String]) -> Result<Vec<Self>, ScenarioError> {
        args.iter().map(|a| Self::parse(a)).collect()
    }
}

/// A TOML value from its text; text that is not a TOML value is a string.
///
/// # Errors
///
/// Text that is a TOML value followed by more TOML (`0.8` then a new line
/// and `[limits]`): one `--set` sets one key, and what follows the value
/// would otherwise be dropped without a word.
fn parse_value(text: &str) -> Result<toml::Value, String> {
    // NOTE: a one-key document is how the toml crate reads a lone value.
    let doc = format!("v = {text}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) => {
            let value = t.remove("v");
            if let Some(extra) = t.keys().next() {
                return Err(format!(
                    "the value is followed by more TOML (`{extra}`); one --set sets one key: \
                     pass another --set for `{extra}`"
                ));
            }
            Ok(value.unwrap_or_else(|| toml::Value::String(text.to_string())))
        }
        Err(_) => Ok(toml::Value::String(text.to_string())),
    }
}

#[cfg(test)]
mod tests {
    //! Values are TOML, or strings; malformed arguments are named.

    use super::*;

    #[test]
    fn a_value_followed_by_more_toml_is_refused_not_cut() {
        let e = Override::parse("vehicle.mass=0.8\n[limits]\nmax_speed = 1").unwrap_err();
        assert!(
            e.to_string().contains("followed by more TOML (`limits`)"),
            "{e}"
        );
        let e = Override::parse("vehicle.mass=0.8\nsim = 3").unwrap_err();
        assert!(e.to_string().contains("(`sim`)"), "{e}");
    }

    #[test]
    fn values_are_toml_or_strings() {
        let v = |arg: &str| Override::parse(arg).unwrap().value;
        assert_eq!(v("vehicle.mass=0.8"), toml::Value::Float(0.8));
        assert_eq!(v("sim.seed=7"), toml::Value::Integer(7));
        assert_eq!(
            v("controller.preset=paper"),
            toml::Value::String("paper".into())
        );
        assert_eq!(
            v("controller.preset=\"paper\""),
            toml::Value::String("paper".into())
        );
        assert!(v("wind.mean=[1, 2, 3]").is_array());
        assert!(v("controller.switching.attitude={kind=\"sat\", boundary_layer=0.2}").is_table());
        let o = Override::parse(" mission[1].altitude = 2 ").unwrap();
        assert_eq!(o.key.to_string(), "mission[1].altitude");
    }

    #[test]
    fn malformed_overrides_are_refused_with_the_argument() {
        for arg in ["vehicle.mass", "=3", "mission[x].a=1", "a..b=1"] {
            let e = Override::parse(arg).unwrap_err();
            assert!(
                matches!(&e, ScenarioError::Override { arg: a, .. } if a == arg),
                "{e:?}"
            );
        }
    }
}
