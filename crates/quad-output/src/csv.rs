//! The log as CSV: a header of channel names, then one line per logged row.
//! By default every channel of the log's [`Layout`](quad_sim::channels::Layout)
//! in file order ([`Layout::file_order`](quad_sim::channels::Layout::file_order));
//! `output.channels` selects some.
//!
//! Numbers are printed with `zmij` (like `ryu`), the shortest decimal that
//! parses back to the same `f64` (`1.0`, `0.1`, `1e-7`, `1e+21`, `-0.0`); non-finite values are
//! `NaN`, `inf` and `-inf`, which Rust's `f64::from_str`, Python's `float`,
//! numpy and pandas all read. The codes `status`, `phase` and `segment` are
//! integers and are printed as such (`3`, not `3.0`). Lines end with `\n`. Units are in
//! the channels' descriptions ([`quad_sim::channels`]), not in the file.

use std::io::{self, Write};
use std::path::Path;

use super::atomic::write_atomically;
use super::{OutputError, blocks};
use quad_sim::channels as ch;
use quad_sim::log::Log;

/// Writes every channel of `log` as CSV, in file order, to the file at
/// `path`, atomically (see [`atomic`](super::atomic)).
///
/// # Errors
///
/// [`OutputError::Io`] naming `path`.
pub fn write(path: &Path, log: &Log) -> Result<(), OutputError> {
    let columns: Vec<usize> = log.layout().file_order().collect();
    write_columns(path, log, &columns)
}

/// Writes only the channels `columns` (row indices of the log's layout, in
/// that order) of `log` as CSV to the file at `path`, atomically.
///
/// # Errors
///
/// [`OutputError::Io`] naming `path`.
pub fn write_columns(path: &Path, log: &Log, columns: &[usize]) -> Result<(), OutputError> {
    write_atomically(path, |w| {
        write_columns_to(w, log, columns).map_err(|e| OutputError::io(path, e))
    })
}

/// Every channel of `log`, in file order, as CSV to `w`, then flushes `w`.
///
/// # Errors
///
/// The first error of `w`.
pub fn write_to(w: impl Write, log: &Log) -> io::Result<()> {
    let columns: Vec<usize> = log.layout().file_order().collect();
    write_columns_to(w, log, &columns)
}

/// [`write_columns`] to any writer, then flushes it. Rows are formatted in
/// blocks of 512 rows on worker threads (see `output/blocks.rs`), and each
/// block is handed to `w` in one `write_all`, so `w` need not be buffered.
/// Indices out of range are an `InvalidInput` error.
///
/// # Errors
///
/// The first error of `w`.
pub fn write_columns_to(w: impl Write, log: &Log, columns: &[usize]) -> io::Result<()> {
    write_with_workers(w, log, columns, blocks::workers())
}

fn write_with_workers(
    mut w: impl Write,
    log: &Log,
    columns: &[usize],
    workers: usize,
) -> io::Result<()> {
    let layout = log.layout();
    if columns.iter().any(|&c| c >= layout.width()) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "CSV column index out of range",
        ));
    }
    w.write_all(header(log, columns).as_bytes())?;
    let integer: Vec<bool> = columns
        .iter()
        .map(|&c| matches!(c, ch::STATUS | ch::PHASE | ch::SEGMENT))
        .collect();
    blocks::for_each_block(
        log.len(),
        workers,
        || Vec::with_capacity(blocks::BLOCK_ROWS * columns.len().max(1) * 24),
        |range, out: &mut Vec<u8>| {
            out.clear();
            let mut num = zmij::Buffer::new();
            for row in log.rows_in(range) {
                for (i, &c) in columns.iter().enumerate() {
                    if i > 0 {
                        out.push(b',');
                    }
                    let v = row[c];
                    // NOTE: a code is a small whole number (|v| < 2^53):
                    // exact as i64; −0.0 keeps its sign through zmij.
                    if integer[i]
                        && v.fract() == 0.0
                        && v.abs() < 9.0e15
                        && !(v == 0.0 && v.is_sign_negative())
                    {
                        let _ = write!(out, "{}", v as i64);
                    } else {
                        out.extend_from_slice(num.format(v).as_bytes());
                    }
                }
                out.push(b'\n');
            }
        },
        |_, out| w.write_all(out),
    )?;
    w.flush()
}

/// The header line, with its `\n`: the names of `columns` (row indices of
/// the log's layout), comma separated.
pub fn header(log: &Log, columns: &[usize]) -> String {
    let layout = log.layout();
    let mut line = columns
        .iter()
        .map(|&c| layout.channel(c).name)
        .collect::<Vec<_>>()
        .join(",");
    line.push('\n');
    line
}

#[cfg(test)]
mod tests {
    //! The CSV reads back bit for bit, under the header of the layout.

    use super::*;
    use quad_sim::channels::{CORE_COUNT, Channel, Layout};

    const TELEMETRY: [Channel; 3] = [
        Channel::new("a", "1", "a"),
        Channel::new("b", "1", "b"),
        Channel::new("c", "1", "c"),
    ];
    const COUNT: usize = CORE_COUNT + 3;

    /// Rows with awkward values: shortest forms, subnormals, extremes, signed
    /// zero, non-finite values, and many digits.
    fn awkward_log() -> Log {
        let specials = [
            0.0,
            -0.0,
            1.0,
            0.1,
            1.0 / 3.0,
            -2.5e-7,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            std::f64::consts::PI,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            123456789.0,
        ];
        let mut log = Log::with_capacity(Layout::new(&TELEMETRY), 200);
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for k in 0..200 {
            let mut row = [0.0; COUNT];
            for (i, v) in row.iter_mut().enumerate() {
                *v = if (k + i) % 3 == 0 {
                    specials[(k * 7 + i) % specials.len()]
                } else {
                    // xorshift64: arbitrary bit patterns, kept finite.
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    let x = f64::from_bits(state);
                    if x.is_finite() { x } else { k as f64 }
                };
            }
            row[0] = k as f64 * 1e-3;
            log.push(&row);
        }
        log
    }

    fn parse(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_owned)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
            .collect();
        (header, rows)
    }

    #[test]
    fn header_is_the_channel_names_in_file_order() {
        let layout = Layout::new(&TELEMETRY);
        let mut out = Vec::new();
        write_to(&mut out, &Log::with_capacity(layout, 0)).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(text, format!("{}\n", layout.names().join(",")));
        assert!(text.contains(",wind_z,a,b,c,x_meas,"), "{text}");
    }

    #[test]
    fn codes_are_printed_as_integers() {
        let layout = Layout::new(&TELEMETRY);
        let mut log = Log::with_capacity(layout, 1);
        let mut row = vec![0.5; layout.width()];
        (row[ch::STATUS], row[ch::PHASE], row[ch::SEGMENT]) = (3.0, 1.0, -1.0);
        log.push(&row);
        let mut out = Vec::new();
        write_to(&mut out, &log).unwrap();
        let text = String::from_utf8(out).unwrap();
        let (header, line) = text.split_once('\n').unwrap();
        let field = |name: &str| {
            let i = header.split(',').position(|h| h == name).unwrap();
            line.trim_end().split(',').nth(i).unwrap().to_string()
        };
        assert_eq!(
            (field("status"), field("phase"), field("segment")),
            ("3".into(), "1".into(), "-1".into())
        );
        assert_eq!(field("x"), "0.5");
    }

    #[test]
    fn round_trip_is_bit_identical() {
        let log = awkward_log();
        let mut out = Vec::new();
        write_to(&mut out, &log).unwrap();
        let (header, rows) = parse(std::str::from_utf8(&out).unwrap());
        assert_eq!(header.len(), COUNT);
        assert_eq!(rows.len(), log.len());
        let order: Vec<usize> = log.layout().file_order().collect();
        for (parsed, row) in rows.iter().zip(log.rows()) {
            assert_eq!(parsed.len(), COUNT);
            for (a, b) in parsed.iter().zip(order.iter().map(|&c| &row[c])) {
                // NaN payloads aside, every value keeps its bits.
                if b.is_nan() {
                    assert!(a.is_nan());
                } else {
                    assert_eq!(a.to_bits(), b.to_bits(), "{a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn output_does_not_depend_on_the_thread_count() {
        let mut log = Log::with_capacity(Layout::new(&TELEMETRY), 5000);
        for _ in 0..25 {
            awkward_log().rows().for_each(|r| log.push(r));
        }
        let columns: Vec<usize> = log.layout().file_order().collect();
        let mut serial = Vec::new();
        write_with_workers(&mut serial, &log, &columns, 1).unwrap();
        let mut parallel = Vec::new();
        write_with_workers(&mut parallel, &log, &columns, 3).unwrap();
        assert!(serial == parallel);
    }

    #[test]
    fn write_to_path_creates_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.csv");
        let log = awkward_log();
        write(&path, &log).unwrap();
        let (_, rows) = parse(&std::fs::read_to_string(&path).unwrap());
        assert_eq!(rows.len(), log.len());
    }
}
