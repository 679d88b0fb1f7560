//! The checks every section's validation uses: a value positive, finite, a
//! vector of finite numbers; each failure an [`ScenarioError::Invalid`]
//! naming the key, the value and what is allowed, at the key's place in
//! the file when the scenario came from one.

use nalgebra::Vector3;

use crate::error::ScenarioError;
use crate::spans::Spans;

/// Where a scenario came from, for its validation errors.
#[derive(Clone, Copy, Debug)]
pub struct Context<'a> {
    /// The file, `<string>` or `<dict>`.
    pub origin: &'a str,
    /// The file's keys' places, when it came from a file.
    pub spans: Option<&'a Spans>,
}

impl Context<'_> {
    /// `key` = `value` is not allowed: `allowed` says what is. An empty
    /// `value` means the key is refused whatever its value; `"missing"`
    /// that it is required.
    pub fn invalid(
        &self,
        key: impl Into<String>,
        value: impl ToString,
        allowed: impl Into<String>,
    ) -> ScenarioError {
        let key = key.into();
        ScenarioError::Invalid {
            origin: self.origin.to_string(),
            at: self.spans.and_then(|s| s.value(&key)),
            key,
            value: compact_numbers(&value.to_string()),
            allowed: allowed.into(),
        }
    }

    /// `key` is required: `allowed` says what it takes.
    pub fn missing(&self, key: impl Into<String>, allowed: impl Into<String>) -> ScenarioError {
        self.invalid(key, "missing", allowed)
    }

    /// `v`, if positive and finite.
    pub fn positive(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(key, v, "must be a positive, finite number"))
        }
    }

    /// `v`, if finite and not negative.
    pub fn non_negative(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(key, v, "must be a finite number ≥ 0"))
        }
    }

    /// `v`, if finite.
    pub fn finite(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(key, v, "must be a finite number"))
        }
    }

    /// `v` as a vector, if every component is finite (named `key[i]`).
    pub fn finite3(&self, key: &str, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{key}[{i}]"), *x)?;
        }
        Ok(Vector3::from(v))
    }

    /// `v`, if present: positive and finite.
    pub fn positive_opt(&self, key: &str, v: Option<f64>) -> Result<Option<f64>, ScenarioError> {
        v.map(|v| self.positive(key, v)).transpose()
    }
}

#[cfg(test)]
mod tests {
    //! Each check names the key and says what is allowed.

    use super::*;

    const CX: Context<'static> = Context {
        origin: "s.toml",
        spans: None,
    };

    #[test]
    fn checks_accept_their_range_and_name_the_key_outside_it() {
        assert_eq!(CX.positive("a", 1.0), Ok(1.0));
        assert_eq!(CX.non_negative("a", 0.0), Ok(0.0));
        assert_eq!(CX.finite("a", -3.0), Ok(-3.0));
        for (e, allowed) in [
            (CX.positive("sim.duration", 0.0), "positive, finite"),
            (
                CX.positive("sim.duration", f64::INFINITY),
                "positive, finite",
            ),
            (CX.non_negative("pass.after", -1.0), "≥ 0"),
            (CX.finite("wind.mean[0]", f64::NAN), "finite"),
        ] {
            let e = e.unwrap_err();
            assert!(
                e.to_string().starts_with("s.toml: invalid value for `"),
                "{e}"
            );
            assert!(e.to_string().contains(allowed), "{e}");
        }
        let e = CX
            .finite3("initial.velocity", [0.0, f64::NAN, 0.0])
            .unwrap_err();
        assert_eq!(e.key(), Some("initial.velocity[1]"));
    }

    #[test]
    fn a_file_key_is_located() {
        let spans = Spans::of("name = \"a\"\n[sim]\nduration = -1.0\n");
        let cx = Context {
            origin: "s.toml",
            spans: Some(&spans),
        };
        let e = cx.positive("sim.duration", -1.0).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("s.toml:3:12: invalid value for `sim.duration` = -1"),
            "{e}"
        );
    }
}

/// `text` with every decimal number longer than 20 characters (an `f64`'s
/// `Display` of 1e308 has 309 digits, of 1e-300 302) in scientific notation,
/// `1e308`, the shortest form that reads back to the same value.
fn compact_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        let (before, from) = rest.split_at(start);
        let len = from
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(from.len());
        let (number, after) = from.split_at(len);
        out.push_str(before);
        match number.parse::<f64>() {
            Ok(x) if number.len() > 20 => out.push_str(&format!("{x:e}")),
            _ => out.push_str(number),
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod compact_tests {
    use super::compact_numbers;

    #[test]
    fn long_numbers_become_scientific_and_short_ones_stay() {
        let huge = format!("{}", 1e308_f64);
        assert_eq!(compact_numbers(&huge), "1e308");
        assert_eq!(
            compact_numbers(&format!("-{} Hz", 1e-300_f64)),
            "-1e-300 Hz"
        );
        assert_eq!(compact_numbers("0.05 s, mission[2]"), "0.05 s, mission[2]");
        assert_eq!(
            compact_numbers("12345678901234567890123"),
            "1.2345678901234568e22"
        );
    }
}
