//! The fuzz harness: shipped scenarios and sweeps, mutated (bytes flipped,
//! lines deleted, duplicated or swapped, numbers made extreme, files cut
//! short, tables pasted in), through what `quad check` and a short
//! `quad run` or sweep run do: parse, validate, plan, fly, write. Every case
//! must end in `Ok` or a located error; a panic, an abort or a case that
//! hangs fails the test, naming the case and saving its input under
//! `target/fuzz-failures/` to be added to `regressions/` (each file there
//! is a case that once failed and is run first, every time).
//!
//! Deterministic: case `i` is mutated by a ChaCha stream seeded with `i`,
//! so a failure reproduces with `QUADSIM_FUZZ_FROM=i QUADSIM_FUZZ_CASES=1`.
//! The number of cases is `QUADSIM_FUZZ_CASES` (default 3000).
//!
//! `journal.rs` mutates sweep journals the same way and resumes from them:
//! each is refused or gives the uninterrupted sweep's runs.

mod journal;
mod mutate;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use quad_output::Formats;
use quad_scenario::{Document, KeyPath};
use quad_sweep::{Adjustments, Sweep};

/// Longest a case may take before it counts as a hang, s (a case is at
/// most a short planned run: milliseconds in a debug build).
const HANG: u64 = 60;

/// The simulated time of a case's run, s (mutations may ask for hours).
const SHORT_RUN: f64 = 0.25;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shipped(dir: &str) -> Vec<(String, String)> {
    let mut files: Vec<(String, String)> = std::fs::read_dir(workspace().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    files.sort();
    files
}

fn env(key: &str, default: usize) -> usize {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// How far the cases got: refused, planned, flown and written (scenarios),
/// loaded and run (sweeps). The harness checks that mutations leave many
/// cases valid, or it would only test the parser's first refusal.
static PLANNED: AtomicUsize = AtomicUsize::new(0);
static FLOWN: AtomicUsize = AtomicUsize::new(0);
static SWEEPS_RUN: AtomicUsize = AtomicUsize::new(0);

/// A scenario text through check, then a short run and its files.
fn scenario_case(text: &str, out: &Path) {
    let Ok(mut doc) = Document::parse(text, "fuzz.toml") else {
        return;
    };
    if doc.plan().is_err() {
        return;
    }
    PLANNED.fetch_add(1, Ordering::Relaxed);
    let duration = KeyPath::parse("sim.duration").unwrap();
    let asked = doc
        .get(&duration)
        .and_then(toml::Value::as_float)
        .unwrap_or(SHORT_RUN);
    if doc
        .set_value(&duration, toml::Value::Float(asked.min(SHORT_RUN)))
        .is_err()
    {
        return;
    }
    let Ok(plan) = doc.plan() else {
        return;
    };
    let Ok(flight) = plan.fly(|_| {}) else {
        return;
    };
    FLOWN.fetch_add(1, Ordering::Relaxed);
    // Every format; a failed write is an error, never a panic.
    let _ = quad_output::write_all(out, Formats::ALL, &plan, &flight);
}

/// A sweep text (on the shipped base) through load and two short runs.
fn sweep_case(text: &str, base: &str) {
    let adjust = Adjustments {
        runs: None,
        // Short runs: the shipped sweep's window and criteria start at 4 s.
        overrides: vec![
            format!("sim.duration={SHORT_RUN}"),
            "output.metrics_from=0.1".into(),
            "pass.after=0.1".into(),
        ],
        ..Adjustments::default()
    };
    let Ok(sweep) = Sweep::from_texts(
        text,
        "fuzz-sweep.toml",
        &workspace().join("scenarios/sweeps"),
        base,
        &adjust,
    ) else {
        return;
    };
    SWEEPS_RUN.fetch_add(1, Ordering::Relaxed);
    for i in [0, sweep.runs().saturating_sub(1)]
        .into_iter()
        .take(sweep.runs().min(2))
    {
        let _ = sweep.run_one(i);
    }
}

/// Runs `case` on a thread of its own: its panic message, or a hang.
fn guarded(case: impl FnOnce() + Send + 'static) -> Result<(), String> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let outcome = catch_unwind(AssertUnwindSafe(case)).map_err(|e| {
            e.downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_string()))
                .unwrap_or_else(|| "a panic".into())
        });
        let _ = tx.send(outcome);
    });
    match rx.recv_timeout(Duration::from_secs(HANG)) {
        Ok(outcome) => outcome,
        Err(_) => Err(format!("no answer in {HANG} s (a hang)")),
    }
}

fn save_failure(name: &str, text: &str) -> PathBuf {
    let dir = workspace().join("target/fuzz-failures");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn mutated_scenarios_and_sweeps_never_panic_or_hang() {
    // Panics are caught and reported here, not printed as they happen.
    std::panic::set_hook(Box::new(|_| {}));
    let scenarios = shipped("scenarios");
    let sweeps = shipped("scenarios/sweeps");
    let base =
        std::fs::read_to_string(workspace().join("scenarios/fig6-outer-loop-disturbed.toml"))
            .unwrap();
    let out = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    let mut check = |label: String, text: String, sweep: bool| {
        let dir = out.path().join(failures.len().to_string());
        std::fs::create_dir_all(&dir).unwrap();
        let (t, b) = (text.clone(), base.clone());
        let result = guarded(move || {
            if sweep {
                sweep_case(&t, &b);
            } else {
                scenario_case(&t, &dir);
            }
        });
        if let Err(why) = result {
            let saved = save_failure(&label.replace('/', "_"), &text);
            failures.push(format!("{label}: {why} (input: {})", saved.display()));
        }
    };
    // The regressions first: each once failed.
    let regressions = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz/regressions");
    let mut kept: Vec<PathBuf> = std::fs::read_dir(&regressions)
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    kept.sort();
    for path in kept
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
    {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let sweep = name.starts_with("sweep-");
        check(
            format!("regression {name}"),
            std::fs::read_to_string(path).unwrap(),
            sweep,
        );
    }
    let from = env("QUADSIM_FUZZ_FROM", 0);
    let cases = env("QUADSIM_FUZZ_CASES", 3000);
    for i in from..from + cases {
        // One case in eight is a sweep file.
        let (pool, sweep) = if i % 8 == 7 {
            (&sweeps, true)
        } else {
            (&scenarios, false)
        };
        let (name, original) = &pool[i % pool.len()];
        let text = mutate::mutate(original, i as u64);
        check(format!("case {i} ({name})"), text, sweep);
    }
    std::panic::set_hook(Box::new(|info| eprintln!("{info}")));
    let (planned, flown, swept) = (
        PLANNED.load(Ordering::Relaxed),
        FLOWN.load(Ordering::Relaxed),
        SWEEPS_RUN.load(Ordering::Relaxed),
    );
    eprintln!(
        "fuzz: {cases} cases: {planned} scenarios planned, {flown} flown and written, {swept} sweeps run"
    );
    assert!(
        failures.is_empty(),
        "{} of {cases} cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    // Many mutations leave a valid file (a changed number within its
    // bounds, a duplicated comment): about one case in six reaches the
    // run, not only the parser (518 of the 3000 on 2026-12-25; 90 more
    // lost every [[mission]] to a mutation and are refused as having no
    // mission since the reader says so).
    if cases >= 200 {
        assert!(planned * 7 > cases, "{planned} of {cases} planned");
        assert!(flown * 7 > cases, "{flown} of {cases} flown");
        assert!(swept * 64 > cases, "{swept} of {cases} sweeps run");
    }
}
