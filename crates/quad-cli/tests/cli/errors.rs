//! Every class of bad input exits with code 2, says what is wrong and where
//! (snapshots pin the messages), and writes nothing.

use crate::common::{HOVER, code, entries, folder_with, run_in, stderr, stdout};

/// Runs `quad run bad.toml --out out ARGS` in a folder holding `bad.toml`
/// (or nothing when `text` is `None`); asserts exit code 2, an `error:`
/// message and no file written; returns the message.
fn rejected(text: Option<&str>, args: &[&str]) -> String {
    let files: Vec<(&str, &str)> = text.map(|t| ("bad.toml", t)).into_iter().collect();
    let dir = folder_with(&files);
    let before = entries(dir.path());
    let mut all = vec!["run", "bad.toml", "--out", "out"];
    all.extend_from_slice(args);
    let out = run_in(dir.path(), &all);
    let message = stderr(&out);
    assert_eq!(code(&out), 2, "stdout: {}\nstderr: {message}", stdout(&out));
    assert!(message.starts_with("error: "), "{message}");
    assert!(stdout(&out).is_empty(), "{}", stdout(&out));
    assert_eq!(entries(dir.path()), before, "something was written");

    // `quad check` rejects it the same way.
    let mut check = vec!["check", "bad.toml"];
    check.extend_from_slice(args);
    let checked = run_in(dir.path(), &check);
    assert_eq!(code(&checked), 2);
    assert_eq!(stderr(&checked), message);
    message
}

/// `HOVER` with `from` replaced by `to` (which must occur).
fn hover_with(from: &str, to: &str) -> String {
    assert!(HOVER.contains(from), "`{from}` not in the test scenario");
    HOVER.replacen(from, to, 1)
}

#[test]
fn toml_syntax_error_points_at_line_and_column() {
    let message = rejected(Some(&hover_with("duration = 3.0", "duration = 3.0.0")), &[]);
    assert!(message.contains("bad.toml:5:"), "{message}");
    assert!(message.contains('^'), "{message}");
    insta::assert_snapshot!("error_syntax", message);
}

#[test]
fn unknown_key_names_its_path_and_the_nearest_key() {
    let message = rejected(
        Some(&hover_with(
            "preset = \"paper\"",
            "preset = \"paper\"\nmasss = 0.7",
        )),
        &[],
    );
    assert!(
        message.contains("vehicle.masss") && message.contains("did you mean `vehicle.mass`"),
        "{message}"
    );
    insta::assert_snapshot!("error_unknown_key", message);
}

#[test]
fn wrong_type_names_the_key_and_the_allowed_values() {
    let message = rejected(
        Some(&hover_with("preset = \"tuned\"", "preset = \"fast\"")),
        &[],
    );
    assert!(
        message.contains("controller.preset") && message.contains("tuned"),
        "{message}"
    );
    insta::assert_snapshot!("error_wrong_type", message);
}

#[test]
fn negative_mass_is_rejected() {
    let message = rejected(
        Some(&hover_with(
            "preset = \"paper\"",
            "preset = \"paper\"\nmass = -0.65",
        )),
        &[],
    );
    assert!(message.contains("vehicle.mass"), "{message}");
    insta::assert_snapshot!("error_negative_mass", message);
}

#[test]
fn zero_plant_step_is_rejected() {
    let message = rejected(Some(&hover_with("plant_dt = 0.001", "plant_dt = 0")), &[]);
    assert!(message.contains("sim.plant_dt"), "{message}");
    insta::assert_snapshot!("error_plant_dt_zero", message);
}

#[test]
fn inner_rate_that_does_not_divide_the_plant_rate_is_rejected() {
    let message = rejected(
        Some(&hover_with("inner_rate = 1000.0", "inner_rate = 300.0")),
        &[],
    );
    assert!(
        message.contains("sim.inner_rate") && message.contains("must divide"),
        "{message}"
    );
    insta::assert_snapshot!("error_inner_rate", message);
}

#[test]
fn rotors_too_weak_to_lift_the_vehicle_are_rejected() {
    let message = rejected(
        Some(&hover_with(
            "preset = \"paper\"",
            "preset = \"paper\"\nrotor_speed_max = 150.0",
        )),
        &[],
    );
    assert!(message.contains("rotor_speed_max"), "{message}");
    insta::assert_snapshot!("error_rotors_cannot_lift", message);
}

#[test]
fn segment_key_of_another_type_is_rejected() {
    let message = rejected(
        Some(&hover_with(
            "altitude = 0.5",
            "altitude = 0.5\nduration = 2.0",
        )),
        &[],
    );
    assert!(
        message.contains("mission[0].duration") && message.contains("takeoff"),
        "{message}"
    );
    insta::assert_snapshot!("error_segment_key", message);
}

#[test]
fn set_without_a_value_is_rejected() {
    let message = rejected(Some(HOVER), &["--set", "vehicle.mass"]);
    assert!(message.contains("--set vehicle.mass"), "{message}");
    insta::assert_snapshot!("error_set_no_value", message);
}

#[test]
fn set_of_a_missing_array_entry_is_rejected() {
    let message = rejected(Some(HOVER), &["--set", "mission[5].altitude=2"]);
    assert!(message.contains("mission[5]"), "{message}");
    insta::assert_snapshot!("error_set_index", message);
}

#[test]
fn set_of_an_unknown_key_suggests_the_nearest() {
    let message = rejected(Some(HOVER), &["--set", "vehicle.mas=0.8"]);
    // Issue 32, item 6: the argument holds the typo, not the file.
    assert!(
        message.starts_with("error: --set vehicle.mas=0.8: unknown key `vehicle.mas`")
            && message.contains("vehicle.mass"),
        "{message}"
    );
    insta::assert_snapshot!("error_set_unknown_key", message);
}

#[test]
fn set_of_an_invalid_value_is_rejected() {
    let message = rejected(Some(HOVER), &["--set", "vehicle.mass=-1"]);
    assert!(
        message.starts_with("error: --set vehicle.mass=-1: invalid value for `vehicle.mass`"),
        "{message}"
    );
    // Every kind of error at a key a --set gave names the --set: a mistyped
    // value, a key below it, a cross-key check.
    for (set, says) in [
        ("wind.mean=[1,2]", "bad value for `wind.mean`"),
        ("wind={ mean = [1, 2, 3], gust = 3 }", "`wind.gust`"),
        ("vehicle.mass=650", "cannot lift"),
        ("mission[0].altitude=-3", "`mission[0].altitude` = -3"),
    ] {
        let message = rejected(Some(HOVER), &["--set", set]);
        assert!(
            message.starts_with(&format!("error: --set {set}: ")) && message.contains(says),
            "{set}: {message}"
        );
    }
    // A key the --set did not touch is still the file's, located.
    let message = rejected(
        Some(&hover_with("duration = 3.0", "duration = -3.0")),
        &["--set", "vehicle.mass=0.7"],
    );
    assert!(message.starts_with("error: bad.toml:"), "{message}");
}

#[test]
fn a_scenario_without_a_mission_says_so() {
    let message = rejected(Some("name = \"e\"\n[sim]\nduration = 2.0\n"), &[]);
    assert!(
        message
            .contains("`mission` has no entries: a scenario to fly needs at least one [[mission]]")
            && message.contains("quad init"),
        "{message}"
    );
}

#[test]
fn missing_scenario_file_is_rejected() {
    let message = rejected(None, &[]);
    assert!(message.contains("bad.toml"), "{message}");
    insta::assert_snapshot!("error_missing_file", message);
}

#[test]
fn run_shorter_than_one_logged_step_is_rejected() {
    let message = rejected(Some(HOVER), &["--set", "sim.duration=0.0001"]);
    assert!(message.contains("sim.duration"), "{message}");
}

/// The defects of a file that the `--set` path used to see differently.
fn hover_defects() -> Vec<String> {
    vec![
        // One element too many (the file path dropped it silently).
        hover_with(
            "preset = \"paper\"",
            "preset = \"paper\"\ndrag_coefficient = [1.0, 1.0, 1.0, \"junk\"]",
        ),
        // The case.
        format!("{HOVER}\n[wind]\nmean = [3.0, 0.0, 0.0, \"junk\"]\n"),
        // Beyond TOML's integers (the file path took it).
        hover_with("seed = 1", "seed = 18446744073709551615"),
        hover_with("type = \"hover\"", "type = \"hoverr\""),
        hover_with("altitude = 0.5", "altitude = \"high\""),
        hover_with("preset = \"tuned\"", "kind = \"lqr\""),
        hover_with("duration = 3.0", "duration = -3.0"),
    ]
}

#[test]
fn a_file_and_the_file_with_a_no_op_set_are_refused_alike() {
    for bad in hover_defects() {
        let alone = rejected(Some(&bad), &[]);
        // `sim.outer_rate` is 200 in the file: setting it again changes nothing.
        let with_set = rejected(Some(&bad), &["--set", "sim.outer_rate=200.0"]);
        assert_eq!(alone, with_set);
        assert!(alone.starts_with("error: bad.toml:"), "located: {alone}");
    }
    // A good file is accepted both ways.
    for args in [
        &["check", "hover.toml"][..],
        &["check", "hover.toml", "--set", "sim.outer_rate=200.0"],
    ] {
        let dir = folder_with(&[("hover.toml", HOVER)]);
        assert_eq!(code(&run_in(dir.path(), args)), 0);
    }
}

#[test]
fn a_sweep_over_a_defective_base_is_refused_before_it_runs() {
    let sweep = "[sweep]\nname = \"s\"\nscenario = \"bad.toml\"\nruns = 2\n\
                 [[sweep.parameter]]\nkey = \"vehicle.mass\"\ndistribution = \"uniform\"\nlow = 0.6\nhigh = 0.7\n";
    for bad in hover_defects() {
        let dir = folder_with(&[("bad.toml", &bad), ("sweep.toml", sweep)]);
        let out = run_in(dir.path(), &["sweep", "sweep.toml", "--out", "out"]);
        assert_eq!(code(&out), 2, "{}", stderr(&out));
        assert!(stderr(&out).contains("bad.toml:"), "{}", stderr(&out));
        assert!(!dir.path().join("out").exists());
    }
}

#[test]
fn numbers_print_short_in_every_message_whoever_wrote_it() {
    // Issue 28, item 17: 1e308 printed as 309 digits in the note of a
    // metrics window past the run, in quad-model's and serde's texts and
    // in a divergence's distance. Every message on stderr prints it short.
    use crate::common::HOVER_SWEEP;
    let dir = folder_with(&[("hover.toml", HOVER), ("sweep.toml", HOVER_SWEEP)]);
    let cases: [&[&str]; 6] = [
        &[
            "run",
            "hover.toml",
            "--out",
            "o",
            "--quiet",
            "--set",
            "output.metrics_from=1e308",
        ],
        &["check", "hover.toml", "--set", "vehicle.air_density=1e308"],
        &["check", "hover.toml", "--set", "vehicle.mass=-1e308"],
        &["check", "hover.toml", "--set", "wind.gust=[1e308]"],
        &["check", "hover.toml", "--set", "sim.outer_rate=1e-300"],
        &[
            "sweep",
            "sweep.toml",
            "--out",
            "s",
            "--quiet",
            "--set",
            "sim.duration=1e-300",
        ],
    ];
    for args in cases {
        let out = run_in(dir.path(), args);
        let err = stderr(&out);
        assert!(!err.is_empty(), "{args:?}: no message");
        let longest = err
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(
            longest <= 20,
            "{args:?}: a {longest}-digit number in: {err}"
        );
        assert!(
            err.contains("e308") || err.contains("e-300"),
            "{args:?}: the number is still there: {err}"
        );
    }
}
