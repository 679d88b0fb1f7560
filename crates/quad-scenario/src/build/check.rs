//! The checks every section's validation uses: a value positive, finite, a
//! vector of finite numbers; each failure an [`ScenarioError::Invalid`]
//! naming the key, the value and what is allowed, at the key's place in
//! the file when the scenario came from one.

use nalgebra::Vector3;

use quad_sim::text::short_numbers;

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
            value: short_numbers(&value.to_string()),
            allowed: short_numbers(&allowed.into()),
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

    /// `v`, if finite and within `±limit`; `allowed` says what the range
    /// is for (with its unit): a value beyond it overflows the state within
    /// a step.
    pub fn within(
        &self,
        key: &str,
        v: f64,
        limit: f64,
        allowed: &str,
    ) -> Result<f64, ScenarioError> {
        if v.is_finite() && v.abs() <= limit {
            Ok(v)
        } else {
            Err(self.invalid(key, v, allowed))
        }
    }

    /// `v` as a vector, every component finite and within `±limit`
    /// ([`Context::within`], named `key[i]`).
    pub fn within3(
        &self,
        key: &str,
        v: [f64; 3],
        limit: f64,
        allowed: &str,
    ) -> Result<Vector3<f64>, ScenarioError> {
        for (i, x) in v.iter().enumerate() {
            self.within(&format!("{key}[{i}]"), *x, limit, allowed)?;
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
