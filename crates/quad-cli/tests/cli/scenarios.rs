//! Every shipped scenario (`scenarios/*.toml`, found at test time) passes
//! `quad check`, runs with exit code 0 and writes its three files.

use crate::common::{code, entries, quad, shipped_scenarios, stderr, stdout, summary};

#[test]
fn every_shipped_scenario_runs_and_passes() {
    let scenarios = shipped_scenarios();
    assert!(
        scenarios.len() >= 3,
        "expected the shipped scenarios, found {scenarios:?}"
    );
    for scenario in scenarios {
        let out_dir = tempfile::tempdir().unwrap();
        let path = scenario.to_str().unwrap();
        let checked = quad().args(["check", path]).output().unwrap();
        assert_eq!(code(&checked), 0, "{path}: {}", stderr(&checked));
        assert!(
            stdout(&checked).starts_with("OK "),
            "{path}: {}",
            stdout(&checked)
        );

        let out = quad()
            .args([
                "run",
                path,
                "--out",
                out_dir.path().to_str().unwrap(),
                "--format",
                "csv,mcap,summary",
            ])
            .output()
            .unwrap();
        assert_eq!(
            code(&out),
            0,
            "{path} failed:\n{}\n{}",
            stdout(&out),
            stderr(&out)
        );
        assert!(
            stdout(&out).contains("result: PASS"),
            "{path}:\n{}",
            stdout(&out)
        );
        assert_eq!(
            entries(out_dir.path()),
            ["run.csv", "run.mcap", "summary.json"],
            "{path}"
        );
        let reason = summary(out_dir.path())["termination"]["reason"]
            .as_str()
            .unwrap()
            .to_string();
        assert!(
            reason == "completed" || reason == "landed",
            "{path}: {reason}"
        );
    }
}

#[test]
fn missions_that_land_end_landed() {
    for name in ["full-mission", "mass-uncertainty", "starter"] {
        let path = crate::common::workspace()
            .join("scenarios")
            .join(format!("{name}.toml"));
        let out_dir = tempfile::tempdir().unwrap();
        let out = quad()
            .args([
                "run",
                path.to_str().unwrap(),
                "--out",
                out_dir.path().to_str().unwrap(),
                "--format",
                "summary",
            ])
            .output()
            .unwrap();
        assert_eq!(code(&out), 0, "{name}: {}", stdout(&out));
        assert_eq!(
            summary(out_dir.path())["termination"]["reason"],
            "landed",
            "{name}"
        );
    }
}
