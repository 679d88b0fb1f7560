//! Sweep journals, mutated (cut short, bits flipped, digits changed, bytes
//! or whole lines dropped, lines duplicated or swapped): resuming from one
//! (`quad sweep --resume`) either refuses it or keeps runs identical to the
//! uninterrupted sweep's, never a wrong row (issue 28, item 6).
//!
//! Deterministic: case `i` is mutated by a splitmix64 stream seeded with
//! `i`. The number of cases is `QUADSIM_FUZZ_JOURNAL_CASES` (default 400).

use quad_sweep::journal::{FILE, Journal};
use quad_sweep::summary::RunSource;
use quad_sweep::{Adjustments, Sweep};

/// The next 64 bits of `state`'s splitmix64 stream.
fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A number below `n` (> 0).
fn below(state: &mut u64, n: usize) -> usize {
    (next(state) % n as u64) as usize
}

/// `good`, mutated once.
fn mutate(good: &[u8], state: &mut u64) -> Vec<u8> {
    let mut bytes = good.to_vec();
    let mut lines: Vec<Vec<u8>> = good
        .split_inclusive(|&b| b == b'\n')
        .map(<[u8]>::to_vec)
        .collect();
    let n = lines.len();
    match below(state, 7) {
        // Cut short, as a kill in the middle of a write does.
        0 => bytes.truncate(below(state, bytes.len())),
        1 => {
            let at = below(state, bytes.len());
            bytes[at] ^= 1 << below(state, 8);
        }
        2 => {
            let digits: Vec<usize> = (0..bytes.len())
                .filter(|&i| bytes[i].is_ascii_digit())
                .collect();
            let at = digits[below(state, digits.len())];
            bytes[at] = b'0' + ((bytes[at] - b'0' + 1 + below(state, 9) as u8) % 10);
        }
        // A field or a piece of one dropped.
        3 => {
            let at = below(state, bytes.len());
            let len = 1 + below(state, 40);
            bytes.drain(at..(at + len).min(bytes.len()));
        }
        4 => {
            let line = lines[below(state, n)].clone();
            lines.insert(below(state, n + 1), line);
            bytes = lines.concat();
        }
        5 => {
            let (a, b) = (below(state, n), below(state, n));
            lines.swap(a, b);
            bytes = lines.concat();
        }
        _ => {
            lines.remove(below(state, n));
            bytes = lines.concat();
        }
    }
    bytes
}

#[test]
fn mutated_journals_are_refused_or_resume_with_the_uninterrupted_rows() {
    let adjust = Adjustments {
        runs: Some(6),
        overrides: vec![
            format!("sim.duration={}", super::SHORT_RUN),
            "output.metrics_from=0.1".into(),
            "pass.after=0.1".into(),
        ],
        ..Adjustments::default()
    };
    let sweep = Sweep::load(
        &super::workspace().join("scenarios/sweeps/robustness.toml"),
        &adjust,
    )
    .unwrap();
    let runs = sweep.run(Some(1), &|| {}).unwrap();
    let whole: Vec<String> = runs.iter().map(|r| format!("{r:?}")).collect();
    let dir = tempfile::tempdir().unwrap();
    let mut journal = Journal::create(dir.path(), &sweep).unwrap();
    journal.append(&runs).unwrap();
    drop(journal);
    let path = dir.path().join(FILE);
    let good = std::fs::read(&path).unwrap();
    let cases = super::env("QUADSIM_FUZZ_JOURNAL_CASES", 400);
    let (mut refused, mut resumed) = (0, 0);
    for case in 0..cases {
        let mut state = case as u64;
        let bytes = mutate(&good, &mut state);
        std::fs::write(&path, &bytes).unwrap();
        match Journal::resume(dir.path(), &sweep) {
            Err(_) => refused += 1,
            Ok((journal, kept)) => {
                resumed += 1;
                let mut read = Vec::new();
                journal
                    .runs(&sweep)
                    .for_each(&mut |r| read.push(format!("{r:?}")))
                    .unwrap();
                assert_eq!(read.len(), kept, "case {case}");
                assert_eq!(read[..], whole[..kept], "case {case}: a run differs");
            }
        }
    }
    assert!(
        refused > 0 && resumed > 0,
        "{refused} refused, {resumed} resumed"
    );
}
