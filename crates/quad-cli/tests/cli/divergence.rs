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
    // run.csv ended with NaN rows. Now the run stops as diverged before
    // the non-finite row (or the value is refused up front, exit 2).
    let force =
        format!("{HOVER}\n[[disturbance]]\nstart = 0.5\nend = 1.0\nforce = [1e308, 0.0, 0.0]\n");
    let cases: [(&str, &[&str]); 5] = [
        (HOVER, &["--set", "wind.mean=[1e308, 1e308, 1e308]"]),
        (HOVER, &["--set", "initial.velocity=[1e308, 1e308, 1e308]"]),
        (HOVER, &["--set", "vehicle.air_density=1e308"]),
        (HOVER, &["--set", "vehicle.motor_time_constant=1e-308"]),
        (&force, &[]),
    ];
    for (text, set) in cases {
        let dir = folder_with(&[("s.toml", text)]);
        let mut args = vec!["run", "s.toml", "--out", "out", "--format", "csv,summary"];
        args.extend_from_slice(set);
        let out = run_in(dir.path(), &args);
        let err = stderr(&out);
        assert!(matches!(code(&out), 0..=2), "{set:?}: {err}");
        assert!(!err.contains("panicked"), "{set:?}: {err}");
        let out_dir = dir.path().join("out");
        if code(&out) == 2 {
            assert!(!out_dir.join("run.csv").exists(), "{set:?}");
            // Not "lengthen sim.duration": the run diverged at once.
            assert!(
                err.contains("the run diverged at t = ")
                    && err.contains("the state became non-finite"),
                "{set:?}: {err}"
            );
            continue;
        }
        // A run that overflowed stopped as diverged; one that did not
        // (a motor lag of 1e-308 s is a lag of none) completed.
        let reason = summary(&out_dir)["termination"]["reason"].clone();
        assert_eq!(reason == "diverged", code(&out) == 1, "{set:?}: {reason}");
        let (_, rows) = csv(&out_dir);
        assert!(
            rows.iter().flatten().all(|v| v.is_finite()),
            "{set:?}: run.csv has a non-finite value"
        );
    }
}
