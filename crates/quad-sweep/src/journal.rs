//! Runs kept exactly across processes: one JSON object per run, its floats
//! as their bit patterns (so NaN metrics and −0.0 survive, and a run read
//! back is the run written). `quadsim.SweepResult` pickles its runs this
//! way; `quad sweep` appends each finished batch to a journal in the output
//! folder, so an interrupted sweep keeps its runs and `--resume` finishes
//! it with the rows of an uninterrupted one.
//!
//! A journal file is a header line naming the sweep (its texts, run count,
//! seed and overrides: a resumed sweep must be the same sweep), then one
//! line per run, in index order from 0. Each line is its JSON text, a tab
//! and the CRC-32 of the text (8 hex digits): `--resume` refuses a line
//! whose checksum, index, seed, parameter values or overrides are not the
//! sweep's, naming the line (version 1 journals had no checksum: a flipped
//! bit in a metric gave a wrong row with exit 0). A last line cut by a kill
//! (no `\n`) is dropped and its runs flown again.

use std::fs::{File, OpenOptions};
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::summary::RunSource;
use super::{RunEnd, RunMetrics, RunOutcome, RunResult, Sweep};

/// The journal's file name in the output folder.
pub const FILE: &str = ".sweep-journal.jsonl";

/// The version of the journal's format, in its header.
pub const VERSION: u64 = 2;

/// The checksum of a journal line: CRC-32 (ISO-HDLC, zlib's).
const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// The line of a journal holding `json`: the text, a tab, its CRC-32.
pub(crate) fn frame(json: &str) -> String {
    let crc = CRC.checksum(json.as_bytes());
    format!("{json}\t{crc:08x}\n")
}

/// The JSON text of a journal line (without its `\n`), once its checksum
/// is checked.
fn unframe(line: &str) -> Result<&str, String> {
    let (json, crc) = line
        .rsplit_once('\t')
        .ok_or("no checksum (the line was cut or changed)")?;
    let expected = CRC.checksum(json.as_bytes());
    if crc.len() != 8 || u32::from_str_radix(crc, 16) != Ok(expected) {
        return Err(format!(
            "checksum {crc:?} does not match the line's ({expected:08x}): the line was changed or damaged"
        ));
    }
    Ok(json)
}

/// `run` as one JSON object (floats as bits).
pub fn encode(run: &RunResult) -> Value {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    json!({
        "index": run.index, "seed": run.seed, "values": bits(&run.values),
        "termination": run.outcome.end, "message": run.outcome.message,
        "passed": run.outcome.passed, "metrics": bits(&run.outcome.metrics.values()),
        "overrides": run.overrides,
    })
}

/// The run of [`encode`]'s object.
///
/// # Errors
///
/// A message naming the field that is missing or malformed.
pub fn decode(v: &Value) -> Result<RunResult, String> {
    let floats = |k: &str| -> Result<Vec<f64>, String> {
        let bits: Vec<u64> =
            serde_json::from_value(v[k].clone()).map_err(|e| format!("{k}: {e}"))?;
        Ok(bits.into_iter().map(f64::from_bits).collect())
    };
    let name = v["termination"].as_str().unwrap_or("");
    Ok(RunResult {
        index: v["index"].as_u64().ok_or("index")? as usize,
        seed: v["seed"].as_u64().ok_or("seed")?,
        values: floats("values")?,
        outcome: RunOutcome {
            end: RunEnd::from_name(name).ok_or_else(|| format!("termination {name:?}"))?,
            message: v["message"].as_str().unwrap_or("").to_string(),
            passed: v["passed"].as_bool().ok_or("passed")?,
            metrics: RunMetrics::from_values(&floats("metrics")?)?,
        },
        overrides: serde_json::from_value(v["overrides"].clone())
            .map_err(|e| format!("overrides: {e}"))?,
    })
}

/// What identifies a sweep in its journal: the same texts, run count, seed
/// and overrides give the same runs.
fn header(sweep: &Sweep) -> Value {
    json!({
        "quadsim_sweep_journal": VERSION,
        "sweep": sweep.text(), "scenario": sweep.scenario_source(),
        "runs": sweep.runs(), "seed": sweep.seed, "overrides": sweep.overrides,
    })
}

/// An open journal, appended to batch by batch.
pub struct Journal {
    path: PathBuf,
    file: File,
}

/// Why a journal could not be used.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// Reading or writing the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The journal.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: io::Error,
    },
    /// The file is not a journal of this sweep, or is damaged.
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The journal.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl Journal {
    /// Starts a new journal for `sweep` in `dir` (replacing any).
    ///
    /// # Errors
    ///
    /// [`JournalError::Io`].
    pub fn create(dir: &Path, sweep: &Sweep) -> Result<Self, JournalError> {
        let path = dir.join(FILE);
        let io = |source| JournalError::Io {
            path: path.clone(),
            source,
        };
        let mut file = File::create(&path).map_err(io)?;
        file.write_all(frame(&header(sweep).to_string()).as_bytes())
            .and_then(|()| file.flush())
            .map_err(io)?;
        Ok(Self { path, file })
    }

    /// Opens the journal of `sweep` in `dir` to go on with it: returns it
    /// and how many runs it holds (indices 0..k, in order, each read back
    /// and checked, none kept in memory). A last line cut by the
    /// interruption is dropped.
    ///
    /// # Errors
    ///
    /// [`JournalError::Io`] when it cannot be read (none there: "not
    /// found"), [`JournalError::Invalid`] when it belongs to another sweep
    /// or is damaged.
    pub fn resume(dir: &Path, sweep: &Sweep) -> Result<(Self, usize), JournalError> {
        let path = dir.join(FILE);
        let io = |source| JournalError::Io {
            path: path.clone(),
            source,
        };
        let (runs, good) = read(&path, sweep, &mut |_| {})?;
        let file = OpenOptions::new().write(true).open(&path).map_err(io)?;
        // Drop a cut last line, then append after the good ones.
        file.set_len(good).map_err(io)?;
        let mut journal = Self { path, file };
        io::Seek::seek(&mut journal.file, io::SeekFrom::End(0)).map_err(|source| {
            JournalError::Io {
                path: journal.path.clone(),
                source,
            }
        })?;
        Ok((journal, runs))
    }

    /// The runs written so far, to be read back (after the last
    /// [`append`](Self::append)): the source of a finished sweep's files.
    pub fn runs<'a>(&self, sweep: &'a Sweep) -> JournalRuns<'a> {
        JournalRuns {
            path: self.path.clone(),
            sweep,
        }
    }

    /// Appends `runs` (the next indices) and flushes them to the file.
    ///
    /// # Errors
    ///
    /// [`JournalError::Io`].
    pub fn append(&mut self, runs: &[RunResult]) -> Result<(), JournalError> {
        let mut text = String::new();
        for r in runs {
            text.push_str(&frame(&encode(r).to_string()));
        }
        self.file
            .write_all(text.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|source| JournalError::Io {
                path: self.path.clone(),
                source,
            })
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Removes the journal (the sweep is complete and written).
    ///
    /// # Errors
    ///
    /// [`JournalError::Io`].
    pub fn remove(self) -> Result<(), JournalError> {
        drop(self.file);
        std::fs::remove_file(&self.path).map_err(|source| JournalError::Io {
            path: self.path,
            source,
        })
    }
}

/// Reads the journal at `path` of `sweep`, calling `f` with each complete
/// run in order; returns how many and the length of the complete lines.
/// Every line is checked (its checksum, and a run against the sweep: see
/// [`check`]); an error names the line.
fn read(
    path: &Path,
    sweep: &Sweep,
    f: &mut dyn FnMut(&RunResult),
) -> Result<(usize, u64), JournalError> {
    let io = |source| JournalError::Io {
        path: path.to_owned(),
        source,
    };
    let invalid = |message: String| JournalError::Invalid {
        path: path.to_owned(),
        message,
    };
    let again = "start the sweep again with --force instead of --resume";
    let mut reader = BufReader::new(File::open(path).map_err(io)?);
    let mut bytes = Vec::new();
    let mut good = 0u64;
    let mut runs = 0usize;
    let mut number = 0usize;
    loop {
        bytes.clear();
        let read = reader.read_until(b'\n', &mut bytes).map_err(io)?;
        // Only lines with their `\n` are complete: a batch cut by a kill
        // leaves a last line without one, which is dropped.
        if read == 0 || bytes.last() != Some(&b'\n') {
            break;
        }
        number += 1;
        let at = |what: String| invalid(format!("line {number}: {what}; {again}"));
        let line = std::str::from_utf8(&bytes[..read - 1])
            .map_err(|e| at(format!("not UTF-8 text ({e})")))?;
        let json = match unframe(line) {
            Ok(json) => json,
            Err(e) if number == 1 => {
                return Err(match serde_json::from_str::<Value>(line) {
                    Ok(old) if old.get("quadsim_sweep_journal").is_some() => invalid(format!(
                        "line 1: a journal of version {} (this quad reads version {VERSION}, \
                         whose lines carry checksums); {again}",
                        old["quadsim_sweep_journal"]
                    )),
                    _ => at(format!("header: {e}")),
                });
            }
            Err(e) => return Err(at(format!("run {runs}: {e}"))),
        };
        let value: Value = serde_json::from_str(json).map_err(|e| {
            at(if number == 1 {
                format!("header: {e}")
            } else {
                format!("run {runs}: {e}")
            })
        })?;
        if number == 1 {
            if value != header(sweep) {
                return Err(invalid(
                    "belongs to another sweep (its file, base scenario, runs, seed or overrides differ): \
                     give the same sweep, --runs, --seed and --set to finish it, or start this one \
                     with --force instead of --resume"
                        .into(),
                ));
            }
        } else {
            let run = decode(&value).map_err(|e| at(format!("run {runs}: {e}")))?;
            check(sweep, &run, runs).map_err(at)?;
            f(&run);
            runs += 1;
        }
        good += read as u64;
    }
    if good == 0 {
        return Err(invalid("empty".into()));
    }
    Ok((runs, good))
}

/// Checks that `run`, read as the run `expected` of `sweep`, is that run:
/// its index, its seed and parameter values (a pure function of the
/// sweep's seed and the index), its replay overrides.
fn check(sweep: &Sweep, run: &RunResult, expected: usize) -> Result<(), String> {
    if run.index != expected {
        return Err(format!(
            "run {} where run {expected} was expected",
            run.index
        ));
    }
    let n = sweep.runs();
    if expected >= n {
        return Err(format!("run {expected}, but the sweep has {n} runs"));
    }
    let (seed, values, overrides) = sweep.run_overrides(expected);
    if run.values.len() != values.len() {
        return Err(format!(
            "run {expected}: {} parameter values, but the sweep has {} parameters",
            run.values.len(),
            values.len()
        ));
    }
    if run.seed != seed {
        return Err(format!(
            "run {expected}: seed {}, but the sweep derives {seed} for it",
            run.seed
        ));
    }
    if let Some(i) = (0..values.len()).find(|&i| run.values[i].to_bits() != values[i].to_bits()) {
        return Err(format!(
            "run {expected}: `{}` = {}, but the sweep draws {} for it",
            sweep.parameters[i].key,
            super::literal(run.values[i]),
            super::literal(values[i])
        ));
    }
    if run.overrides != overrides {
        return Err(format!(
            "run {expected}: its replay overrides are not the sweep's"
        ));
    }
    Ok(())
}

/// The runs of a journal on disk, read again at each visit: a sweep's
/// files are written from it in memory that does not grow with its runs.
pub struct JournalRuns<'a> {
    path: PathBuf,
    sweep: &'a Sweep,
}

impl RunSource for JournalRuns<'_> {
    fn for_each(&self, f: &mut dyn FnMut(&RunResult)) -> Result<(), JournalError> {
        read(&self.path, self.sweep, f).map(|_| ())
    }
}
