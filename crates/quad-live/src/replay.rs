//! A recorded `run.mcap` served live: every message of the file, on a
//! channel of its topic, schema and encoding, paced by its log time.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use foxglove::{Context, PartialMetadata, RawChannel, Schema};

use crate::{LiveError, Pace, Speed, serve};

/// A recording could not be served.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The file could not be read.
    #[error("cannot read `{}`: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a readable MCAP recording.
    #[error("`{}` is not a readable MCAP file: {source}", path.display())]
    Mcap {
        /// The file.
        path: PathBuf,
        /// The reader's error.
        #[source]
        source: mcap::McapError,
    },
    /// The server could not start.
    #[error(transparent)]
    Live(#[from] LiveError),
}

/// Serves the recording at `path` on 127.0.0.1:`port` at `speed`, then
/// its last message of every topic again every second for `linger` (until
/// the process ends when `None`). `ready` is called with the port once the
/// server listens.
///
/// # Errors
///
/// [`ReplayError`]: an unreadable file (checked before the server starts),
/// a port taken.
pub fn replay(
    path: &Path,
    port: u16,
    speed: Speed,
    linger: Option<Duration>,
    ready: impl FnOnce(u16),
) -> Result<(), ReplayError> {
    let bytes = std::fs::read(path).map_err(|source| ReplayError::Read {
        path: path.to_owned(),
        source,
    })?;
    let mcap_error = |source| ReplayError::Mcap {
        path: path.to_owned(),
        source,
    };
    // Read it whole first: a corrupt file is reported before anything is served.
    let messages: Vec<mcap::Message> = mcap::MessageStream::new(&bytes)
        .map_err(mcap_error)?
        .collect::<Result<_, _>>()
        .map_err(mcap_error)?;
    let context = Context::new();
    let name = path.display().to_string();
    let server = serve(&context, &name, port)?;
    ready(server.port());
    let mut channels: HashMap<u16, Arc<RawChannel>> = HashMap::new();
    for m in &messages {
        if channels.contains_key(&m.channel.id) {
            continue;
        }
        let c = &m.channel;
        let schema = c
            .schema
            .as_ref()
            .map(|s| Schema::new(s.name.clone(), s.encoding.clone(), s.data.to_vec()));
        let raw = context
            .channel_builder(c.topic.clone())
            .message_encoding(c.message_encoding.clone())
            .schema(schema)
            .build_raw()
            .map_err(LiveError::Sdk)?;
        channels.insert(c.id, raw);
    }
    let mut pace = Pace::new(speed);
    let mut last: HashMap<u16, usize> = HashMap::new();
    for (i, m) in messages.iter().enumerate() {
        pace.wait_for(m.log_time as f64 * 1e-9);
        channels[&m.channel.id].log_with_meta(&m.data, PartialMetadata::with_log_time(m.log_time));
        last.insert(m.channel.id, i);
    }
    let deadline = linger.map(|d| std::time::Instant::now() + d);
    loop {
        for &i in last.values() {
            let m = &messages[i];
            channels[&m.channel.id]
                .log_with_meta(&m.data, PartialMetadata::with_log_time(m.log_time));
        }
        let now = std::time::Instant::now();
        let wait = match deadline {
            Some(end) if now >= end => break,
            Some(end) => (end - now).min(Duration::from_secs(1)),
            None => Duration::from_secs(1),
        };
        std::thread::sleep(wait);
    }
    server.stop().wait_blocking();
    Ok(())
}
