//! `run.mcap` in protobuf, written by Foxglove's SDK: an MCAP sink (the
//! SDK's `McapWriter`) on a context of its own, fed through the run's
//! [`Channels`]. The rows, decimation, path updates and scene rate are the
//! JSON file's ([`super::json_file`]); only the encoding differs.
//!
//! Determinism: the SDK's file holds no wall-clock time and no random id.
//! Every message is logged with its sim time as `log_time` (which the SDK
//! also writes as `publish_time`), channels and schemas get their ids in
//! the order of their first message, sequence numbers count per channel
//! from 1, and the header's `library` is the SDK's name and version. The
//! same log gives the same bytes.
//!
//! Errors: the SDK's sink reports a failed write of a message only to its
//! log (the `tracing` crate), so the file goes through `Sticky`, which
//! keeps the first I/O error and fails every write after it; the error is
//! returned once the file is closed, and the atomic writer then discards
//! the file.

use std::io::{self, Seek, SeekFrom, Write};
use std::sync::{Arc, Mutex};

use foxglove::{Context, FoxgloveError, McapCompression, McapWriteOptions};

use super::channels::{Channels, flown_pose, reference_pose};
use super::pose::{FLOWN, PoseColumns, REFERENCE, decimate, path_update_rows};
use super::{Compression, McapOptions, SCENE_RATE, time_ns};
use quad_sim::channels::T;
use quad_sim::log::Log;

/// A writer that keeps its first error: every write and seek after it
/// fails with the same kind and text; [`Sticky::error`] is the slot it is
/// kept in, readable after the SDK has closed (and dropped) the writer.
pub(super) struct Sticky<W> {
    inner: W,
    error: Arc<Mutex<Option<(io::ErrorKind, String)>>>,
}

impl<W> Sticky<W> {
    pub(super) fn new(inner: W) -> Self {
        Self {
            inner,
            error: Arc::default(),
        }
    }

    /// The slot of the first error.
    pub(super) fn error(&self) -> Arc<Mutex<Option<(io::ErrorKind, String)>>> {
        Arc::clone(&self.error)
    }

    fn keep<T>(&mut self, op: impl FnOnce(&mut W) -> io::Result<T>) -> io::Result<T> {
        let mut slot = self.error.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((kind, text)) = &*slot {
            return Err(io::Error::new(*kind, text.clone()));
        }
        op(&mut self.inner).inspect_err(|e| *slot = Some((e.kind(), e.to_string())))
    }
}

impl<W: Write> Write for Sticky<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.keep(|w| w.write(buf))
    }

    fn flush(&mut self) -> io::Result<()> {
        self.keep(Write::flush)
    }
}

impl<W: Seek> Seek for Sticky<W> {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.keep(|w| w.seek(pos))
    }
}

/// The decimated poses of a path, as the JSON file keeps them.
struct PathPoses {
    /// Row index of each kept pose, increasing.
    rows: Vec<usize>,
    poses: Vec<foxglove::messages::Pose>,
}

impl PathPoses {
    fn new(rows: &[&[f64]], columns: PoseColumns, max_poses: usize) -> Self {
        let pose = |row: &[f64]| {
            if columns == FLOWN {
                flown_pose(row)
            } else {
                reference_pose(row)
            }
        };
        let valid: Vec<usize> = (0..rows.len())
            .filter(|&i| pose(rows[i]).is_some())
            .collect();
        let kept = decimate(&valid, max_poses);
        let poses = kept
            .iter()
            .map(|&i| pose(rows[i]).expect("kept rows are valid"))
            .collect();
        Self { rows: kept, poses }
    }

    /// The poses of rows up to `row`.
    fn up_to(&self, row: usize) -> &[foxglove::messages::Pose] {
        &self.poses[..self.rows.partition_point(|&r| r <= row)]
    }

    fn has(&self, row: usize) -> bool {
        self.rows.binary_search(&row).is_ok()
    }
}

/// Writes `log` as a complete protobuf MCAP file to `w` through the SDK
/// and returns `w`.
///
/// # Errors
///
/// The SDK's error, or the first I/O error of `w`.
pub fn write_protobuf_to<W>(w: W, log: &Log, options: &McapOptions) -> Result<W, FoxgloveError>
where
    W: Write + Seek + Send + 'static,
{
    let compression = match options.compression {
        Compression::None => None,
        Compression::Lz4 => Some(McapCompression::Lz4),
        Compression::Zstd => Some(McapCompression::Zstd),
    };
    let context = Context::new();
    let sticky = Sticky::new(w);
    let first_error = sticky.error();
    let file = context
        .mcap_writer_with_options(McapWriteOptions::new().compression(compression))
        .create(sticky)?;
    let layout = *log.layout();
    let mut channels = Channels::new(&context, &layout)?;

    let rows: Vec<&[f64]> = log.rows().collect();
    let flown = PathPoses::new(&rows, FLOWN, options.max_path_poses);
    let reference = PathPoses::new(&rows, REFERENCE, options.max_path_poses);
    let updates = path_update_rows(rows.len(), options.path_updates);
    let mut next_update = updates.iter().copied().peekable();
    if let Some(first) = rows.first() {
        channels.log_reference_path(time_ns(first[T]), reference.poses.clone());
    }
    let decimation = options.decimation.max(1);
    let last = rows.len().saturating_sub(1);
    let mut scene_slot: Option<f64> = None;
    for (i, &row) in rows.iter().enumerate() {
        let ns = time_ns(row[T]);
        let written = i % decimation == 0 || i == last;
        if written {
            channels.log_transform(ns, row);
            channels.log_reference_pose(ns, row);
            channels.log_state(ns, row);
            if let Some(geometry) = &options.vehicle {
                // At most SCENE_RATE a second: the first row of each slot, and the last.
                let slot = (row[T] * SCENE_RATE).floor();
                if scene_slot.is_none_or(|s| slot > s) || i == last {
                    scene_slot = Some(slot);
                    channels.log_scene(ns, row, geometry);
                }
            }
        }
        if next_update.next_if_eq(&i).is_some() {
            let mut poses = flown.up_to(i).to_vec();
            if !flown.has(i)
                && let Some(current) = flown_pose(row)
            {
                poses.push(current);
            }
            channels.log_path(ns, poses);
        }
    }
    drop(channels);
    let closed = file.close();
    // The first I/O error is the one to report (the SDK's later ones
    // follow from it, and those of messages it only logged).
    if let Some((kind, text)) = first_error.lock().unwrap_or_else(|e| e.into_inner()).take() {
        return Err(FoxgloveError::IoError(io::Error::new(kind, text)));
    }
    Ok(closed?.inner)
}
