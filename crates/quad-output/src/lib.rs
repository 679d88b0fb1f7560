//! Output files of a run: the CSV log ([`csv`]), the MCAP recording for
//! Foxglove ([`mcap`]) and the JSON summary ([`summary`]), listed once as
//! quad-scenario's [`Format`] and written by [`write()`] / [`write_all`].
//!
//! Every file is written atomically ([`atomic`]): to a temporary file in the
//! same folder, renamed onto the final name only once it is complete and
//! flushed, so a failed or interrupted run never leaves a truncated file and
//! never clobbers a previous result with a partial one.
//!
//! Numbers are printed with `zmij` (the faster successor of `ryu`, by the same
//! author), the shortest decimal that parses back to the same `f64`: reading a
//! CSV or MCAP file back gives bit-identical values. Rows are formatted in
//! blocks on worker threads (`output/blocks.rs`); the bytes do not depend on the
//! number of threads.

pub mod atomic;
mod blocks;
pub mod csv;
mod format;
pub mod mcap;
pub mod staging;
pub mod summary;
mod temporaries;

pub use format::{Format, Formats, Written, check, write, write_all};
pub use temporaries::remove_all as remove_temporaries;

use std::io;
use std::path::{Path, PathBuf};

/// An output file could not be written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// Creating, writing, flushing or renaming the file failed.
    #[error("cannot write `{}`: {source}", path.display())]
    Io {
        /// The final path of the file.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: io::Error,
    },
    /// The MCAP writer failed (it wraps I/O errors too).
    #[error("cannot write MCAP file `{}`: {source}", path.display())]
    Mcap {
        /// The final path of the file.
        path: PathBuf,
        /// The MCAP writer's error.
        #[source]
        source: ::mcap::McapError,
    },
    /// Foxglove's SDK could not write the MCAP file (its I/O errors
    /// included).
    #[error("cannot write MCAP file `{}`: {source}", path.display())]
    Foxglove {
        /// The final path of the file.
        path: PathBuf,
        /// The SDK's error.
        #[source]
        source: foxglove::FoxgloveError,
    },
    /// Serializing the JSON summary failed.
    #[error("cannot write JSON summary `{}`: {source}", path.display())]
    Json {
        /// The final path of the file.
        path: PathBuf,
        /// The serializer's error.
        #[source]
        source: serde_json::Error,
    },
    /// A summary was asked for a run without metrics.
    #[error("cannot write the summary `{}`: no metrics: {reason}", path.display())]
    NoMetrics {
        /// The final path of the file.
        path: PathBuf,
        /// Why there are no metrics.
        #[source]
        reason: quad_sim::metrics::MetricsError,
    },
}

impl OutputError {
    /// The same error, naming `path` (a staged file's final path).
    #[must_use]
    pub fn at(self, path: &Path) -> Self {
        let path = path.to_owned();
        match self {
            Self::Io { source, .. } => Self::Io { path, source },
            Self::Mcap { source, .. } => Self::Mcap { path, source },
            Self::Foxglove { source, .. } => Self::Foxglove { path, source },
            Self::Json { source, .. } => Self::Json { path, source },
            Self::NoMetrics { reason, .. } => Self::NoMetrics { path, reason },
        }
    }

    /// The path of the file that could not be written.
    pub fn path(&self) -> &Path {
        match self {
            Self::Io { path, .. }
            | Self::Mcap { path, .. }
            | Self::Foxglove { path, .. }
            | Self::Json { path, .. }
            | Self::NoMetrics { path, .. } => path,
        }
    }

    /// [`OutputError::Io`] of the file at `path`.
    pub fn io(path: &Path, source: io::Error) -> Self {
        Self::Io {
            path: path.to_owned(),
            source,
        }
    }
}
