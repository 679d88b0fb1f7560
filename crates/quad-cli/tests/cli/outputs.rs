//! The files: the CSV header is the channel names, the MCAP file reads back
//! with the `mcap` crate, a run is reproducible byte for byte, and an output
//! folder that cannot be written fails cleanly (exit 2, a clear message, no
//! panic, no stray file).

use std::collections::BTreeMap;
use std::fs;

use crate::common::{HOVER, code, entries, folder_with, run_in, stderr, stdout, workspace};

#[test]
fn csv_header_is_the_channel_names() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(
        dir.path(),
        &["run", "hover.toml", "--out", "out", "--format", "csv"],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = fs::read_to_string(dir.path().join("out/run.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(header.split(',').count(), 49);
    insta::assert_snapshot!("csv_header", header.replace(',', "\n"));
}

#[test]
fn mcap_reads_back_with_messages_on_every_topic() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(
        dir.path(),
        &["run", "hover.toml", "--out", "out", "--format", "mcap"],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let bytes = fs::read(dir.path().join("out/run.mcap")).unwrap();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        *counts.entry(message.channel.topic.clone()).or_default() += 1;
    }
    for topic in [
        "/tf",
        "/reference/pose",
        "/reference/path",
        "/path",
        "/quadsim/state",
    ] {
        assert!(
            counts.get(topic).is_some_and(|&n| n > 0),
            "no message on {topic}: {counts:?}"
        );
    }
    // 3 s logged at 1 kHz, written at output.mcap_rate = 100 Hz: every
    // tenth row, and the last.
    assert_eq!(counts["/quadsim/state"], 301, "{counts:?}");
}

#[test]
fn same_scenario_and_seed_give_identical_files() {
    // The full mission has Dryden turbulence and sensor noise: both seeded.
    let scenario = workspace().join("scenarios/full-mission.toml");
    let dir = tempfile::tempdir().unwrap();
    for name in ["first", "second"] {
        let out = run_in(
            dir.path(),
            &[
                "run",
                scenario.to_str().unwrap(),
                "--out",
                name,
                "--format",
                "csv,summary",
            ],
        );
        assert_eq!(code(&out), 0, "{}", stderr(&out));
    }
    for file in ["run.csv", "summary.json"] {
        let a = fs::read(dir.path().join("first").join(file)).unwrap();
        let b = fs::read(dir.path().join("second").join(file)).unwrap();
        assert!(
            a == b,
            "{file} differs between two runs of the same scenario and seed"
        );
    }
    let other = run_in(
        dir.path(),
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            "other",
            "--format",
            "csv",
            "--set",
            "sim.seed=8",
        ],
    );
    assert_eq!(code(&other), 0, "{}", stderr(&other));
    assert!(
        fs::read(dir.path().join("first/run.csv")).unwrap()
            != fs::read(dir.path().join("other/run.csv")).unwrap()
    );
}

#[test]
fn missing_parent_folders_of_out_are_created() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(
        dir.path(),
        &["run", "hover.toml", "--out", "a/b/c", "--format", "summary"],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(
        stdout(&out).contains("files:\n  a/b/c/summary.json\n"),
        "{}",
        stdout(&out)
    );
    assert_eq!(entries(&dir.path().join("a/b/c")), ["summary.json"]);
}

#[test]
fn out_path_that_is_a_file_fails_before_running() {
    let dir = folder_with(&[("hover.toml", HOVER), ("taken", "a file")]);
    for out_dir in ["taken", "taken/sub"] {
        let out = run_in(dir.path(), &["run", "hover.toml", "--out", out_dir]);
        assert_eq!(code(&out), 2, "{out_dir}: {}", stderr(&out));
        let message = stderr(&out);
        assert!(
            message.starts_with(&format!(
                "error: cannot create or write in the output folder `{out_dir}`"
            )),
            "{message}"
        );
        assert!(!message.contains("panicked"), "{message}");
        assert!(stdout(&out).is_empty());
    }
    assert_eq!(entries(dir.path()), ["hover.toml", "taken"]);
}

#[test]
fn unwritable_output_file_fails_cleanly_without_a_stray_file() {
    // A folder where run.csv should go: the rename onto it fails, even for root.
    let dir = folder_with(&[("hover.toml", HOVER)]);
    fs::create_dir_all(dir.path().join("out/run.csv")).unwrap();
    let out = run_in(
        dir.path(),
        &["run", "hover.toml", "--out", "out", "--format", "csv"],
    );
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    let message = stderr(&out);
    assert!(
        message.starts_with("error: cannot write `out/run.csv`"),
        "{message}"
    );
    assert!(!message.contains("panicked"), "{message}");
    assert_eq!(
        entries(&dir.path().join("out")),
        ["run.csv"],
        "a temporary file was left behind"
    );
}

#[test]
fn read_only_output_folder_fails_cleanly() {
    use std::os::unix::fs::PermissionsExt;
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let locked = dir.path().join("locked");
    fs::create_dir(&locked).unwrap();
    fs::set_permissions(&locked, fs::Permissions::from_mode(0o555)).unwrap();
    if fs::write(locked.join("probe"), "x").is_ok() {
        // Running as root: permissions do not stop writes; the test above
        // covers the failure path.
        fs::remove_file(locked.join("probe")).unwrap();
        eprintln!("skipped: running as root");
        return;
    }
    let out = run_in(dir.path(), &["run", "hover.toml", "--out", "locked"]);
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(
        stderr(&out).contains("cannot write `locked/"),
        "{}",
        stderr(&out)
    );
    assert!(entries(&locked).is_empty());
}

#[test]
fn a_failed_write_keeps_the_previous_runs_files_and_no_leftovers() {
    // Issue "Reliability", item 4: a set that cannot be completed (here a
    // folder where run.mcap goes; a full disk used to leave a new run.csv
    // beside the previous summary.json) leaves the previous files as they
    // were and nothing else.
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let first = run_in(
        dir.path(),
        &["run", "hover.toml", "--out", "out", "--quiet"],
    );
    assert_eq!(code(&first), 0, "{}", stderr(&first));
    let out_dir = dir.path().join("out");
    let before = |name: &str| fs::read(out_dir.join(name)).unwrap();
    let (csv, summary) = (before("run.csv"), before("summary.json"));
    fs::remove_file(out_dir.join("run.mcap")).unwrap();
    fs::create_dir(out_dir.join("run.mcap")).unwrap();
    let second = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--out",
            "out",
            "--quiet",
            "--set",
            "sim.seed=99",
        ],
    );
    assert_eq!(code(&second), 2, "{}", stderr(&second));
    assert!(
        stderr(&second).contains("cannot write `out/run.mcap`"),
        "{}",
        stderr(&second)
    );
    assert_eq!(before("run.csv"), csv, "run.csv was replaced");
    assert_eq!(before("summary.json"), summary, "summary.json was replaced");
    assert_eq!(entries(&out_dir), ["run.csv", "run.mcap", "summary.json"]);
}

#[test]
fn a_run_with_fewer_formats_removes_the_previous_runs_other_files_and_stale_temporaries() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out_dir = dir.path().join("out");
    assert_eq!(
        code(&run_in(
            dir.path(),
            &["run", "hover.toml", "--out", "out", "--quiet"]
        )),
        0
    );
    // Leftovers of a killed process (no such pid) go on the next write.
    let dead = u32::MAX - 1;
    fs::create_dir(out_dir.join(format!(".quad-staging-{dead}-0"))).unwrap();
    fs::write(out_dir.join(format!(".run.csv.tmp-{dead}-1")), "partial").unwrap();
    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--out",
            "out",
            "--quiet",
            "--format",
            "csv",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(entries(&out_dir), ["run.csv"], "one run's files only");
}

#[test]
fn an_output_file_that_is_a_link_to_a_device_is_written_through_not_replaced() {
    // Issue 28, item 4: the staged files were renamed over whatever stood
    // at their paths, a device node or a FIFO included.
    use std::os::unix::fs::FileTypeExt;
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out_dir = dir.path().join("o");
    std::fs::create_dir(&out_dir).unwrap();
    std::os::unix::fs::symlink("/dev/null", out_dir.join("summary.json")).unwrap();
    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--out",
            "o",
            "--format",
            "csv,summary",
            "--quiet",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(
        std::fs::symlink_metadata(out_dir.join("summary.json"))
            .unwrap()
            .is_symlink()
    );
    assert!(out_dir.join("run.csv").is_file());
    // A full device: ENOSPC, exit 2, and the previous files kept.
    std::os::unix::fs::symlink("/dev/full", out_dir.join("run.mcap")).unwrap();
    let previous = std::fs::read(out_dir.join("run.csv")).unwrap();
    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--out",
            "o",
            "--set",
            "sim.duration=2.0",
            "--quiet",
        ],
    );
    let err = stderr(&out);
    assert_eq!(code(&out), 2, "{err}");
    assert!(
        err.contains("run.mcap") && err.contains("No space left on device"),
        "{err}"
    );
    assert!(
        std::fs::symlink_metadata(out_dir.join("run.mcap"))
            .unwrap()
            .is_symlink()
    );
    assert!(
        std::fs::metadata("/dev/full")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    assert_eq!(std::fs::read(out_dir.join("run.csv")).unwrap(), previous);
}
