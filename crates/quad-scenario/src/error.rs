//! What can be wrong with a scenario, said so that the user can fix it: the
//! file, the line and column or the TOML key, what was wrong, what is allowed.

use std::fmt;
use std::ops::Range;

/// A scenario could not be read, parsed or validated.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    Io {
        /// The path.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not valid TOML.
    Syntax {
        /// Where the text came from (a path, or `<string>`).
        origin: String,
        /// Position of the error.
        at: Option<Box<Location>>,
        /// The parser's message.
        message: String,
    },
    /// A key that the schema does not have.
    UnknownKey {
        /// Where the text came from.
        origin: String,
        /// Position of the key.
        at: Option<Box<Location>>,
        /// Dotted path of the key, e.g. `vehicle.masss`.
        key: String,
        /// The valid key nearest to it, as a dotted path.
        suggestion: Option<String>,
        /// Every valid key at that place.
        allowed: Vec<String>,
        /// What the place is, when its keys depend on a tag, and where else
        /// the key belongs.
        tagged: Option<Box<Tagged>>,
    },
    /// A value of the wrong type or form (e.g. a string where a number is
    /// expected, an unknown preset name).
    Type {
        /// Where the text came from.
        origin: String,
        /// Position of the value.
        at: Option<Box<Location>>,
        /// Dotted path of the key.
        key: String,
        /// What was wrong and what is allowed.
        message: String,
    },
    /// A well-formed value that is physically or logically invalid.
    Invalid {
        /// Where the scenario came from.
        origin: String,
        /// Position of the value in the file (absent for a key that is not
        /// in the file: a default, an override, a dict).
        at: Option<Box<Location>>,
        /// Dotted path of the key, e.g. `vehicle.mass`.
        key: String,
        /// The value, as written.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A `--set KEY=VALUE` override that cannot be applied.
    Override {
        /// The override as given.
        arg: String,
        /// Why.
        message: String,
    },
}

/// The table of an unknown key, when its keys depend on its tag (a
/// mission segment's `type`, the controller's `kind`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Tagged {
    /// What the table is: `` a `takeoff` segment ``.
    pub of: String,
    /// Where else the key belongs, if anywhere.
    pub note: Option<String>,
}

/// A place in a text file, 1-based, with the line's text for a caret.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// Line number, from 1.
    pub line: usize,
    /// Column number (characters), from 1.
    pub column: usize,
    /// Text of the line.
    pub text: String,
    /// Width of the marked span on that line, characters (≥ 1).
    pub width: usize,
}

impl Location {
    /// The location of byte range `span` in `source`, boxed (it travels in
    /// errors, which stay small).
    pub fn boxed(source: &str, span: Range<usize>) -> Box<Self> {
        Box::new(Self::of(source, span))
    }

    /// The location of byte range `span` in `source`.
    pub fn of(source: &str, span: Range<usize>) -> Self {
        let start = span.start.min(source.len());
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..]
            .find('\n')
            .map_or(source.len(), |i| start + i);
        let text = source[line_start..line_end]
            .trim_end_matches('\r')
            .to_string();
        let line = source[..start].matches('\n').count() + 1;
        let column = source[line_start..start].chars().count() + 1;
        let end = span.end.clamp(start, line_end);
        let width = source[start..end].chars().count().max(1);
        Self {
            line,
            column,
            text,
            width,
        }
    }
}

impl ScenarioError {
    /// Where in the file the error is, if it is located.
    pub fn location(&self) -> Option<&Location> {
        match self {
            ScenarioError::Syntax { at, .. }
            | ScenarioError::UnknownKey { at, .. }
            | ScenarioError::Type { at, .. }
            | ScenarioError::Invalid { at, .. } => at.as_deref(),
            _ => None,
        }
    }

    /// The dotted key the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::UnknownKey { key, .. }
            | ScenarioError::Type { key, .. }
            | ScenarioError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }

    /// The error with its origin replaced by `origin`: a key an override
    /// set is the override's, not the file's.
    #[must_use]
    pub(crate) fn with_origin(mut self, new: &str) -> Self {
        match &mut self {
            ScenarioError::Syntax { origin, .. }
            | ScenarioError::UnknownKey { origin, .. }
            | ScenarioError::Type { origin, .. }
            | ScenarioError::Invalid { origin, .. } => *origin = new.to_string(),
            ScenarioError::Io { .. } | ScenarioError::Override { .. } => {}
        }
        self
    }
}

fn write_place(
    f: &mut fmt::Formatter<'_>,
    origin: &str,
    at: &Option<Box<Location>>,
) -> fmt::Result {
    match at {
        Some(l) => write!(f, "{origin}:{}:{}", l.line, l.column),
        None => write!(f, "{origin}"),
    }
}

fn write_snippet(f: &mut fmt::Formatter<'_>, at: &Option<Box<Location>>) -> fmt::Result {
    if let Some(l) = at {
        let n = l.line.to_string();
        let pad = " ".repeat(n.len());
        let lead: String = l
            .text
            .chars()
            .take(l.column - 1)
            .map(|c| if c == '\t' { '\t' } else { ' ' })
            .collect();
        write!(
            f,
            "\n{pad} |\n{n} | {}\n{pad} | {lead}{}",
            l.text,
            "^".repeat(l.width)
        )?;
    }
    Ok(())
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScenarioError::Io { path, message } => {
                write!(f, "{path}: cannot read the scenario: {message}")
            }
            ScenarioError::Syntax {
                origin,
                at,
                message,
            } => {
                write_place(f, origin, at)?;
                write!(f, ": TOML syntax error: {message}")?;
                write_snippet(f, at)
            }
            ScenarioError::UnknownKey {
                origin,
                at,
                key,
                suggestion,
                allowed,
                tagged,
            } => {
                write_place(f, origin, at)?;
                write!(f, ": unknown key `{key}`")?;
                write_snippet(f, at)?;
                if let Some(s) = suggestion {
                    write!(f, "\nhelp: did you mean `{s}`?")?;
                }
                if !allowed.is_empty() {
                    match tagged {
                        Some(t) => write!(f, "\nthe keys of {}: {}", t.of, allowed.join(", "))?,
                        None => write!(f, "\nallowed keys here: {}", allowed.join(", "))?,
                    }
                }
                if let Some(note) = tagged.as_ref().and_then(|t| t.note.as_ref()) {
                    write!(f, "\nnote: {note}")?;
                }
                Ok(())
            }
            ScenarioError::Type {
                origin,
                at,
                key,
                message,
            } => {
                write_place(f, origin, at)?;
                write!(f, ": bad value for `{key}`: {message}")?;
                write_snippet(f, at)
            }
            ScenarioError::Invalid {
                origin,
                at,
                key,
                value,
                allowed,
            } => {
                write_place(f, origin, at)?;
                if value.is_empty() {
                    write!(f, ": `{key}` {allowed}")?;
                } else if value == "missing" {
                    write!(f, ": missing key `{key}`: it {allowed}")?;
                } else {
                    write!(f, ": invalid value for `{key}` = {value}: {allowed}")?;
                }
                write_snippet(f, at)
            }
            ScenarioError::Override { arg, message } => write!(f, "--set {arg}: {message}"),
        }
    }
}

impl std::error::Error for ScenarioError {}
