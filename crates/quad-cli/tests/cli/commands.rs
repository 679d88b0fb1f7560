//! The commands and options: `check` writes nothing, `init` writes a
//! starter that `check` accepts and never overwrites by accident, `quad
//! FILE` means `quad run FILE`, `--format` picks the files, `--set` changes
//! the run, and the default output folder is `out/<name>/`.

use std::fs;

use crate::common::{HOVER, code, entries, folder_with, run_in, stderr, stdout, summary};

#[test]
fn check_prints_one_line_and_writes_nothing() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(dir.path(), &["check", "hover.toml"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    insta::assert_snapshot!("check_ok", stdout(&out));
    assert_eq!(entries(dir.path()), ["hover.toml"]);
}

#[test]
fn check_applies_overrides() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(
        dir.path(),
        &[
            "check",
            "hover.toml",
            "--set",
            "sim.duration=7",
            "--set",
            "sim.outer_rate=100",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(
        stdout(&out).contains("7 s,") && stdout(&out).contains("outer 100 Hz"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn init_writes_a_starter_that_checks_and_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["init", "first"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(entries(dir.path()), ["first.toml"]);
    let text = fs::read_to_string(dir.path().join("first.toml")).unwrap();
    assert!(text.contains("\nname = \"first\""), "{text}");

    let checked = run_in(dir.path(), &["check", "first.toml"]);
    assert_eq!(code(&checked), 0, "{}", stderr(&checked));
    assert!(
        stdout(&checked).starts_with("OK first: "),
        "{}",
        stdout(&checked)
    );

    let ran = run_in(dir.path(), &["run", "first.toml", "--quiet"]);
    assert_eq!(code(&ran), 0, "{}", stderr(&ran));
    assert_eq!(
        entries(&dir.path().join("out/first")),
        ["run.csv", "run.mcap", "summary.json"]
    );
}

/// Every template of `quad init` flies with exit 0 for every controller
/// (issue "first hour, second round", item 5); the sweep's file sweeps.
#[test]
fn every_init_template_flies_for_every_controller() {
    let dir = tempfile::tempdir().unwrap();
    let list = run_in(dir.path(), &["init", "--list"]);
    assert_eq!(code(&list), 0, "{}", stderr(&list));
    let templates: Vec<String> = stdout(&list)
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect();
    assert_eq!(
        templates,
        ["hover", "waypoints", "trajectory", "step", "sweep"]
    );
    for template in &templates {
        for kind in ["smc", "pid", "se3"] {
            let name = format!("{template}-{kind}");
            let out = run_in(
                dir.path(),
                &["init", &name, "--template", template, "--controller", kind],
            );
            assert_eq!(code(&out), 0, "{name}: {}", stderr(&out));
            let ran = run_in(
                dir.path(),
                &[
                    "run",
                    &format!("{name}.toml"),
                    "--quiet",
                    "--format",
                    "summary",
                ],
            );
            assert_eq!(code(&ran), 0, "{name}: {}{}", stdout(&ran), stderr(&ran));
            if template == "sweep" {
                let swept = run_in(
                    dir.path(),
                    &[
                        "sweep",
                        &format!("{name}-sweep.toml"),
                        "--runs",
                        "2",
                        "--quiet",
                    ],
                );
                assert_eq!(
                    code(&swept),
                    0,
                    "{name}: {}{}",
                    stdout(&swept),
                    stderr(&swept)
                );
            }
        }
    }
    let unknown = run_in(dir.path(), &["init", "x", "--template", "orbit"]);
    assert_eq!(code(&unknown), 2);
    assert!(
        stderr(&unknown).contains("waypoints"),
        "{}",
        stderr(&unknown)
    );
}

#[test]
fn init_defaults_to_scenario_toml() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["init"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(entries(dir.path()), ["scenario.toml"]);
    assert!(
        fs::read_to_string(dir.path().join("scenario.toml"))
            .unwrap()
            .contains("\nname = \"scenario\"")
    );
}

#[test]
fn init_refuses_to_overwrite_unless_forced() {
    let dir = folder_with(&[("mine.toml", "# my own work\n")]);
    let out = run_in(dir.path(), &["init", "mine"]);
    assert_eq!(code(&out), 2);
    insta::assert_snapshot!("error_init_exists", stderr(&out));
    assert_eq!(
        fs::read_to_string(dir.path().join("mine.toml")).unwrap(),
        "# my own work\n"
    );

    let forced = run_in(dir.path(), &["init", "mine", "--force"]);
    assert_eq!(code(&forced), 0, "{}", stderr(&forced));
    assert!(
        fs::read_to_string(dir.path().join("mine.toml"))
            .unwrap()
            .contains("name = \"mine\"")
    );
}

#[test]
fn scenario_as_first_argument_is_the_same_as_run() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let short = run_in(dir.path(), &["hover.toml", "--out", "a"]);
    let long = run_in(dir.path(), &["run", "hover.toml", "--out", "b"]);
    assert_eq!(code(&short), 0, "{}", stderr(&short));
    assert_eq!(code(&long), 0);
    assert_eq!(stdout(&short).replace("a/", "b/"), stdout(&long));
    for file in ["run.csv", "run.mcap"] {
        assert!(
            fs::read(dir.path().join("a").join(file)).unwrap()
                == fs::read(dir.path().join("b").join(file)).unwrap()
        );
    }
}

#[test]
fn default_output_folder_is_out_slash_name() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(dir.path(), &["run", "hover.toml", "-q"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(
        stdout(&out).is_empty(),
        "--quiet prints nothing on success: {}",
        stdout(&out)
    );
    assert_eq!(
        entries(&dir.path().join("out/hover-test")),
        ["run.csv", "run.mcap", "summary.json"]
    );
}

#[test]
fn format_chooses_the_files() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(
        dir.path(),
        &["run", "hover.toml", "--out", "csv-only", "--format", "csv"],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(entries(&dir.path().join("csv-only")), ["run.csv"]);

    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--out",
            "two",
            "--format",
            "summary,mcap",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(
        entries(&dir.path().join("two")),
        ["run.mcap", "summary.json"]
    );
}

#[test]
fn format_overrides_the_scenario_output_flags() {
    let text = format!("{HOVER}\n[output]\ncsv = false\nmcap = false\n");
    let dir = folder_with(&[("hover.toml", &text)]);
    let out = run_in(
        dir.path(),
        &["run", "hover.toml", "--out", "scenario-flags"],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(
        entries(&dir.path().join("scenario-flags")),
        ["summary.json"]
    );
    let out = run_in(
        dir.path(),
        &["run", "hover.toml", "--out", "forced", "--format", "csv"],
    );
    assert_eq!(code(&out), 0);
    assert_eq!(entries(&dir.path().join("forced")), ["run.csv"]);
}

#[test]
fn set_changes_the_result() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let plain = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--out",
            "plain",
            "--format",
            "summary,csv",
        ],
    );
    let heavy = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--out",
            "heavy",
            "--format",
            "summary,csv",
            "--set",
            "controller.model.mass=0.8",
        ],
    );
    assert_eq!(code(&plain), 0, "{}", stderr(&plain));
    assert_eq!(code(&heavy), 0, "{}", stderr(&heavy));
    let plain_z = summary(&dir.path().join("plain"))["metrics"]["axes"]["z"].clone();
    let heavy_z = summary(&dir.path().join("heavy"))["metrics"]["axes"]["z"].clone();
    assert_ne!(
        plain_z, heavy_z,
        "--set controller.model.mass=0.8 did not change the z metrics"
    );
    assert!(
        fs::read(dir.path().join("plain/run.csv")).unwrap()
            != fs::read(dir.path().join("heavy/run.csv")).unwrap()
    );
}

#[test]
fn set_of_an_indexed_mission_key_changes_the_flight() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let z_ref_peak = |out: &str, extra: &[&str]| {
        let mut args = vec!["run", "hover.toml", "--out", out, "--format", "csv"];
        args.extend_from_slice(extra);
        let ran = run_in(dir.path(), &args);
        assert_eq!(code(&ran), 0, "{}", stderr(&ran));
        let (header, rows) = crate::common::csv(&dir.path().join(out));
        let z_ref = header.iter().position(|h| h == "z_ref").unwrap();
        rows.iter().map(|r| r[z_ref]).fold(f64::MIN, f64::max)
    };
    assert!((z_ref_peak("low", &[]) - 0.5).abs() < 1e-9);
    assert!((z_ref_peak("high", &["--set", "mission[0].altitude=1.0"]) - 1.0).abs() < 1e-9);
}
