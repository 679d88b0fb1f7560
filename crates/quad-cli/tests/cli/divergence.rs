//! A run that diverges stops, keeps its log up to the divergence, writes its
//! files with the reason in summary.json, and exits with code 1; so does a
//! run that fails its pass criteria.

use crate::common::{HOVER, code, csv, entries, folder_with, run_in, stderr, stdout, summary};

#[test]
fn diverging_run_writes_its_log_and_exits_1() {
    // A 5 N·m roll torque from t = 2 s: far beyond what the rotors can hold.
    let text =
        format!("{HOVER}\n[[disturbance]]\nstart = 2.0\nend = 3.0\ntorque = [5.0, 0.0, 0.0]\n");
    let dir = folder_with(&[("diverge.toml", &text)]);
    let out = run_in(dir.path(), &["run", "diverge.toml", "--out", "out"]);
    assert_eq!(code(&out), 1, "{}\n{}", stdout(&out), stderr(&out));
    let report = stdout(&out);
    assert!(
        report.contains("termination: diverged at t = 2."),
        "{report}"
    );
    assert!(
        report.contains("result: FAIL: the run diverged"),
        "{report}"
    );

    let out_dir = dir.path().join("out");
    assert_eq!(entries(&out_dir), ["run.csv", "run.mcap", "summary.json"]);
    let s = summary(&out_dir);
    assert_eq!(s["termination"]["reason"], "diverged");
    let time = s["termination"]["time"].as_f64().unwrap();
    assert!((2.0..3.0).contains(&time), "diverged at {time}");
    assert!(
        s["termination"]["message"]
            .as_str()
            .unwrap()
            .contains("diverged"),
        "{s}"
    );

    let (header, rows) = csv(&out_dir);
    let t = header.iter().position(|h| h == "t").unwrap();
    let last = rows.last().unwrap()[t];
    assert!(
        (last - time).abs() < 1e-9,
        "the CSV ends at {last}, the divergence is at {time}"
    );
    assert!(
        rows.len() > 2000,
        "{} rows: the log up to the divergence is kept",
        rows.len()
    );
    assert!(
        rows.iter().flatten().all(|v| v.is_finite()),
        "the CSV has a non-finite value"
    );
}

#[test]
fn failing_pass_criterion_exits_1_and_names_it() {
    let text = format!("{HOVER}\n[pass]\nmax_altitude_error = 0.001\n");
    let dir = folder_with(&[("strict.toml", &text)]);
    let out = run_in(dir.path(), &["run", "strict.toml", "--out", "out"]);
    assert_eq!(code(&out), 1, "{}", stderr(&out));
    let report = stdout(&out);
    assert!(
        report.contains("result: FAIL: 1 of 1 pass criterion failed"),
        "{report}"
    );
    assert!(report.contains("  - pass.max_altitude_error: "), "{report}");
    assert_eq!(
        entries(&dir.path().join("out")),
        ["run.csv", "run.mcap", "summary.json"]
    );
}

#[test]
fn quiet_failure_still_says_why_on_stderr() {
    let text = format!("{HOVER}\n[pass]\nmax_altitude_error = 0.001\n");
    let dir = folder_with(&[("strict.toml", &text)]);
    let out = run_in(
        dir.path(),
        &["run", "strict.toml", "--out", "out", "--quiet"],
    );
    assert_eq!(code(&out), 1);
    assert!(stdout(&out).is_empty(), "{}", stdout(&out));
    assert!(
        stderr(&out).contains("pass.max_altitude_error"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_state_that_overflows_in_one_step_never_writes_a_non_finite_row() {
    // Issue 28, item 9: each of these overflowed the state in one step and
    // run.csv ended with NaN rows. They are refused up front (exit 2,
    // before anything is written), by TOML key, with their range; `check`
    // says the same.
    let force =
        format!("{HOVER}\n[[disturbance]]\nstart = 0.5\nend = 1.0\nforce = [1e308, 0.0, 0.0]\n");
    let gust =
        format!("{HOVER}\n[[wind.gust]]\nstart = 0.5\nduration = 1.0\npeak = [1e308, 0.0, 0.0]\n");
    let dryden = format!(
        "{HOVER}\n[wind.dryden]\nsigma = [1e308, 1.0, 1.0]\nlength_scale = [200.0, 200.0, 50.0]\n"
    );
    let cases: [(&str, &[&str], &str, &str); 8] = [
        (
            HOVER,
            &["--set", "wind.mean=[1e308, 1e308, 1e308]"],
            "wind.mean[0]",
            "±100 m/s",
        ),
        (
            HOVER,
            &["--set", "initial.velocity=[1e308, 1e308, 1e308]"],
            "initial.velocity[0]",
            "±100 m/s",
        ),
        (
            HOVER,
            &["--set", "vehicle.air_density=1e308"],
            "vehicle.air_density",
            "from 0 to 100 kg/m³",
        ),
        (
            HOVER,
            &["--set", "vehicle.motor_time_constant=1e-308"],
            "vehicle.motor_time_constant",
            "from 1e-4 s to 100 s",
        ),
        (&force, &[], "disturbance[0].force[0]", "±1e4 N"),
        (&gust, &[], "wind.gust[0].peak[0]", "±100 m/s"),
        (&dryden, &[], "wind.dryden.sigma[0]", "from 0 to 50 m/s"),
        (
            HOVER,
            &["--set", "noise.velocity.sigma=[1e308, 0.0, 0.0]"],
            "noise.velocity.sigma[0]",
            "±100 m/s",
        ),
    ];
    for (text, set, key, range) in cases {
        let dir = folder_with(&[("s.toml", text)]);
        for command in ["check", "run"] {
            let mut args = vec![command, "s.toml"];
            if command == "run" {
                args.extend_from_slice(&["--out", "out", "--format", "csv,summary"]);
            }
            args.extend_from_slice(set);
            let out = run_in(dir.path(), &args);
            let err = stderr(&out);
            assert_eq!(code(&out), 2, "{command} {set:?}: {err}");
            assert!(
                err.contains(&format!("invalid value for `{key}`")) && err.contains(range),
                "{command} {set:?}: {err}"
            );
            assert!(
                !err.contains("00000000000000000000"),
                "short numbers: {err}"
            );
            assert!(!dir.path().join("out").exists(), "{set:?}");
        }
    }
}
