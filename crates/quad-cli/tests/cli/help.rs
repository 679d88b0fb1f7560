//! The help texts are complete (examples, exit codes) and pinned by
//! snapshots; usage errors exit with code 2.

use crate::common::{code, quad, stderr, stdout};

fn help(args: &[&str]) -> String {
    let out = quad().args(args).output().unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    stdout(&out)
}

#[test]
fn main_help_lists_commands_examples_and_exit_codes() {
    let text = help(&["--help"]);
    for needle in [
        "run",
        "check",
        "init",
        "Examples:",
        "Exit codes:",
        "quad SCENARIO.toml",
    ] {
        assert!(text.contains(needle), "`{needle}` missing from:\n{text}");
    }
    insta::assert_snapshot!("help_main", text);
}

#[test]
fn run_help_is_pinned() {
    insta::assert_snapshot!("help_run", help(&["run", "--help"]));
}

#[test]
fn check_help_is_pinned() {
    insta::assert_snapshot!("help_check", help(&["check", "--help"]));
}

#[test]
fn init_help_is_pinned() {
    insta::assert_snapshot!("help_init", help(&["init", "--help"]));
}

#[test]
fn no_arguments_prints_help_and_exits_2() {
    let out = quad().output().unwrap();
    assert_eq!(code(&out), 2);
    assert!(stderr(&out).contains("Usage: quad"), "{}", stderr(&out));
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &["run"][..],
        &["run", "a.toml", "--format", "xml"],
        &["frobnicate"],
        &["check", "a.toml", "--bogus"],
    ] {
        let out = quad().args(args).output().unwrap();
        assert_eq!(code(&out), 2, "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).starts_with("error:"),
            "{args:?}: {}",
            stderr(&out)
        );
    }
}

#[test]
fn version_is_printed() {
    assert_eq!(
        help(&["--version"]),
        format!("quad {}\n", env!("CARGO_PKG_VERSION"))
    );
}
