//! The output files of a run, listed once: [`Format`] (each file's name,
//! its `[output]` flag and `--format` name) and [`Formats`], a set of them.
//! A scenario's `[output]` table chooses the set; quad-output writes each
//! format (its `write` matches on every variant).

use std::fmt;
use std::str::FromStr;

/// One output file of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// `run.csv`: the logged rows, the channels of `output.channels`.
    Csv,
    /// `run.mcap`: the log for Foxglove, per-row topics at
    /// `output.mcap_rate`.
    Mcap,
    /// `summary.json`: scenario, seed, termination, metrics, verdict.
    Summary,
}

impl Format {
    /// Every format, in the order files are listed.
    pub const ALL: [Format; 3] = [Format::Csv, Format::Mcap, Format::Summary];

    /// The name of `--format` and of the scenario's `[output]` flag: `csv`,
    /// `mcap`, `summary`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Mcap => "mcap",
            Format::Summary => "summary",
        }
    }

    /// The file's name in the output folder.
    pub fn file_name(self) -> &'static str {
        match self {
            Format::Csv => "run.csv",
            Format::Mcap => "run.mcap",
            Format::Summary => "summary.json",
        }
    }

    /// What the file holds, in a few words (for help texts).
    pub fn description(self) -> &'static str {
        match self {
            Format::Csv => "every logged channel, one row per logged step, header = channel names",
            Format::Mcap => {
                "the same log for Foxglove: vehicle and reference poses, paths, /quadsim/state"
            }
            Format::Summary => {
                "scenario, seed, termination (reason, time, message), metrics and pass/fail"
            }
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Format {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Format::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Format::ALL.iter().map(|f| f.name()).collect();
                format!("unknown format `{s}`; the formats are {}", names.join(", "))
            })
    }
}

/// How `run.mcap` encodes its messages (`output.mcap_encoding`).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum McapEncoding {
    /// Protobuf, written by Foxglove's SDK (the `foxglove` crate): its own
    /// `foxglove.*` message types and a `quadsim.State` message with one
    /// `double` field per channel. The default: the compact one.
    #[default]
    Protobuf,
    /// JSON under JSON schemas (the published `foxglove.*` ones and
    /// `quadsim.State`'s), readable without a protobuf decoder; about three
    /// times the size (docs/live-view.md).
    Json,
}

impl McapEncoding {
    /// The name of `output.mcap_encoding`: `protobuf`, `json`.
    pub fn name(self) -> &'static str {
        match self {
            McapEncoding::Protobuf => "protobuf",
            McapEncoding::Json => "json",
        }
    }
}

/// A set of formats.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Formats(u8);

impl Formats {
    /// Every format.
    pub const ALL: Formats = Formats((1 << Format::ALL.len()) - 1);

    /// No format.
    pub const NONE: Formats = Formats(0);

    fn bit(format: Format) -> u8 {
        1 << Format::ALL
            .iter()
            .position(|f| *f == format)
            .expect("every format is in Format::ALL")
    }

    /// Whether `format` is in the set.
    pub fn contains(self, format: Format) -> bool {
        self.0 & Self::bit(format) != 0
    }

    /// The set with `format` added (`on`) or removed.
    #[must_use]
    pub fn with(self, format: Format, on: bool) -> Self {
        if on {
            Self(self.0 | Self::bit(format))
        } else {
            Self(self.0 & !Self::bit(format))
        }
    }

    /// True when no format is in the set.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The formats in the set, in the order of [`Format::ALL`].
    pub fn iter(self) -> impl Iterator<Item = Format> {
        Format::ALL.into_iter().filter(move |f| self.contains(*f))
    }
}

impl FromIterator<Format> for Formats {
    fn from_iter<I: IntoIterator<Item = Format>>(iter: I) -> Self {
        iter.into_iter()
            .fold(Formats::NONE, |set, f| set.with(f, true))
    }
}
