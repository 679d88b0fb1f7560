//! Standard output that goes away or fills up: every command ends without a
//! panic (exit 101). A closed pipe (`quad sweep ... | head`) ends it quietly
//! with its own exit code; a full device is an error, exit 2 with a message.

use std::fs::File;
use std::process::{Command, Stdio};

use crate::common::{HOVER, HOVER_SWEEP, folder_with};

/// Every command that prints to stdout, with its arguments (run in a folder
/// holding `hover.toml` and a two-run `sweep.toml` of it).
const COMMANDS: [&[&str]; 4] = [
    &["check", "hover.toml"],
    &["run", "hover.toml", "--out", "out/run"],
    &["sweep", "sweep.toml", "--out", "out/sweep"],
    &["init", "new", "--force"],
];

fn quad_in(dir: &std::path::Path, args: &[&str]) -> Command {
    let mut cmd = Command::new(assert_cmd::cargo::cargo_bin!("quad"));
    cmd.current_dir(dir)
        .args(args)
        .env_remove("CI")
        .stdin(Stdio::null());
    cmd
}

#[test]
fn a_closed_pipe_ends_every_command_quietly_with_its_exit_code() {
    let dir = folder_with(&[("hover.toml", HOVER), ("sweep.toml", HOVER_SWEEP)]);
    for args in COMMANDS {
        // A pipe whose reader is gone before the command starts: every
        // write to stdout fails with EPIPE.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = quad_in(dir.path(), args).stdout(writer).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "quad {args:?}: {stderr}");
        assert!(
            !stderr.contains("panicked") && !stderr.contains("error"),
            "quad {args:?}: {stderr}"
        );
    }
}

#[test]
fn a_full_stdout_is_an_error_with_exit_code_2_and_a_message() {
    let dir = folder_with(&[("hover.toml", HOVER), ("sweep.toml", HOVER_SWEEP)]);
    for args in COMMANDS {
        let out = quad_in(dir.path(), args)
            .stdout(File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "quad {args:?}: {stderr}");
        assert!(
            stderr.contains("error: cannot write to standard output: No space left on device"),
            "quad {args:?}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "quad {args:?}: {stderr}");
    }
}

#[test]
fn quad_init_to_a_full_stdout_leaves_no_file_and_never_a_half_written_one() {
    // Issue 28, item 17: `quad init NAME >/dev/full` exited 2 after
    // writing NAME.toml. A failed command leaves nothing; a --force over
    // an existing file replaces it whole or not at all.
    let dir = folder_with(&[]);
    let full = || File::create("/dev/full").unwrap();
    let out = quad_in(dir.path(), &["init", "fresh"])
        .stdout(full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.path().join("fresh.toml").exists(), "NAME.toml left");
    let names = |d: &std::path::Path| -> Vec<String> {
        std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    };
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
    std::fs::write(dir.path().join("old.toml"), "name = \"old\"\n").unwrap();
    let out = quad_in(dir.path(), &["init", "old", "--force"])
        .stdout(full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let text = std::fs::read_to_string(dir.path().join("old.toml")).unwrap();
    assert!(text.starts_with("# A starter scenario"), "whole: {text}");
    assert_eq!(names(dir.path()), ["old.toml"], "no temporary left");
}

/// Commands that write to stderr, each with the exit code it must keep
/// when stderr cannot be written (run in the folder of [`COMMANDS`]).
const STDERR_COMMANDS: [(&[&str], i32); 9] = [
    (&["run", "nonexist.toml"], 2),
    (&["check", "nonexist.toml"], 2),
    (&["sweep", "nonexist.toml"], 2),
    (&["init", "hover"], 2),
    (&["run", "hover.toml", "--no-such-flag"], 2),
    (&["run"], 2),
    (
        &[
            "run",
            "hover.toml",
            "--out",
            "out/fail",
            "--quiet",
            "--set",
            "pass.max_position_error=1e-9",
        ],
        1,
    ),
    (
        &[
            "run",
            "hover.toml",
            "--out",
            "out/timed",
            "--timings",
            "--quiet",
        ],
        0,
    ),
    (
        &["sweep", "sweep.toml", "--out", "out/sweep-err", "--quiet"],
        0,
    ),
];

#[test]
fn a_full_or_closed_stderr_keeps_every_commands_exit_code_without_a_panic() {
    let dir = folder_with(&[("hover.toml", HOVER), ("sweep.toml", HOVER_SWEEP)]);
    for (args, code) in STDERR_COMMANDS {
        let full = quad_in(dir.path(), args)
            .stderr(File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        assert_eq!(full.status.code(), Some(code), "quad {args:?} 2>/dev/full");
        // A pipe whose reader is gone: every write to stderr is EPIPE (a
        // panic's message would be lost too, but not its exit code 101).
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let closed = quad_in(dir.path(), args).stderr(writer).output().unwrap();
        assert_eq!(
            closed.status.code(),
            Some(code),
            "quad {args:?} 2>&1 | true"
        );
    }
}

#[test]
fn help_and_version_fail_on_a_full_stdout_and_end_quietly_on_a_closed_pipe() {
    let dir = folder_with(&[]);
    for args in [
        &["--help"][..],
        &["--version"],
        &["-V"],
        &["run", "--help"],
        &["help", "sweep"],
    ] {
        let full = quad_in(dir.path(), args)
            .stdout(File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&full.stderr);
        assert_eq!(full.status.code(), Some(2), "quad {args:?}: {stderr}");
        assert!(
            stderr.contains("error: cannot write to standard output: No space left on device"),
            "quad {args:?}: {stderr}"
        );
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let closed = quad_in(dir.path(), args).stdout(writer).output().unwrap();
        let stderr = String::from_utf8_lossy(&closed.stderr);
        assert_eq!(closed.status.code(), Some(0), "quad {args:?}: {stderr}");
        assert!(stderr.is_empty(), "quad {args:?}: {stderr}");
    }
}
