//! Unit tests of sweeps on a short hover scenario.

use std::path::Path;

use super::boundary::Status;
use super::output::{RunSource, SweepSummary, runs_csv};
use super::*;

/// A 1.5 s hover at 1 m with a roll disturbance torque from 0.5 s on, and
/// a tilt criterion.
const HOVER: &str = r#"
name = "sweep-hover"

[sim]
duration = 1.5
plant_dt = 0.001
inner_rate = 1000.0
outer_rate = 200.0
seed = 1

[vehicle]
preset = "paper"

[controller]
preset = "tuned"

[initial]
position = [0.0, 0.0, 1.0]
rotors = "hover"

[[mission]]
type = "hover"
duration = 5.0

[wind]
mean = [0.0, 0.0, 0.0]

[[disturbance]]
start = 0.5
end = 1.5
torque = [0.0, 0.0, 0.0]

[noise]
position = { sigma = [0.01, 0.01, 0.01] }

[pass]
max_tilt = 0.2
"#;

fn sweep(text: &str) -> Result<Sweep, SweepError> {
    sweep_with(text, &Adjustments::default())
}

fn sweep_with(text: &str, adjust: &Adjustments) -> Result<Sweep, SweepError> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("hover.toml"), HOVER).unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(&path, text).unwrap();
    Sweep::load(&path, adjust)
}

const RANDOM: &str = r#"
[sweep]
name = "t"
scenario = "hover.toml"
runs = 6
seed = 42
overrides = { "controller.preset" = "tuned", sim = { duration = 1.0 } }

[[sweep.parameter]]
key = "vehicle.mass"
distribution = "uniform"
low = 0.455
high = 0.845

[[sweep.parameter]]
key = "wind.mean[0]"
distribution = "normal"
mean = 1.0
std = 0.5
"#;

#[test]
fn grid_is_the_cartesian_product() {
    let s = sweep(
        r#"
[sweep]
name = "g"
scenario = "hover.toml"
[[sweep.parameter]]
key = "vehicle.mass"
distribution = "grid"
values = [0.6, 0.7]
[[sweep.parameter]]
key = "wind.mean[1]"
distribution = "grid"
low = 0.0
high = 1.0
count = 3
"#,
    )
    .unwrap();
    assert_eq!(s.runs(), 6);
    let all: Vec<Vec<f64>> = (0..s.runs()).map(|i| s.values(i)).collect();
    assert_eq!(
        all,
        [
            [0.6, 0.0],
            [0.6, 0.5],
            [0.6, 1.0],
            [0.7, 0.0],
            [0.7, 0.5],
            [0.7, 1.0]
        ]
    );
    let (_, _, set) = s.run_overrides(4);
    assert_eq!(&set[..2], ["vehicle.mass=0.7", "wind.mean[1]=0.5"]);
    assert!(set[2].starts_with("sim.seed="));
}

#[test]
fn grid_with_random_gives_runs_samples_per_point() {
    let s = sweep(
        r#"
[sweep]
name = "g"
scenario = "hover.toml"
runs = 3
[[sweep.parameter]]
key = "vehicle.mass"
distribution = "grid"
values = [0.6, 0.7]
[[sweep.parameter]]
key = "wind.mean[0]"
distribution = "log_uniform"
low = 0.1
high = 10.0
"#,
    )
    .unwrap();
    assert_eq!(s.runs(), 6);
    for i in 0..6 {
        let v = s.values(i);
        assert_eq!(v[0], if i < 3 { 0.6 } else { 0.7 });
        assert!((0.1..=10.0).contains(&v[1]), "{v:?}");
    }
}

#[test]
fn uniform_samples_lie_in_their_bounds_and_depend_on_the_seed_only() {
    let s = sweep(&RANDOM.replace("runs = 6", "runs = 500")).unwrap();
    let masses: Vec<f64> = (0..500).map(|i| s.values(i)[0]).collect();
    assert!(masses.iter().all(|m| (0.455..=0.845).contains(m)));
    let mean = masses.iter().sum::<f64>() / 500.0;
    assert!((mean - 0.65).abs() < 0.02, "{mean}");
    assert_eq!(s.values(17), s.values(17));
    let other = sweep(&RANDOM.replace("seed = 42", "seed = 43")).unwrap();
    assert_ne!(s.values(0), other.values(0));
}

#[test]
fn same_seed_gives_identical_rows_with_one_and_two_threads() {
    let s = sweep(RANDOM).unwrap();
    let one = s.run(Some(1), &|| {}).unwrap();
    let two = s.run(Some(2), &|| {}).unwrap();
    assert_eq!(runs_csv(&s, &one), runs_csv(&s, &two));
    assert_eq!(one.len(), 6);
    assert!(
        one.iter().all(|r| r.outcome.end == RunEnd::Completed),
        "{one:?}"
    );
    assert!(one.iter().enumerate().all(|(i, r)| r.index == i));
    let summary = SweepSummary::new(&s, &one);
    assert_eq!(summary.runs, 6);
    assert_eq!(summary.worst.len(), 5);
}

#[test]
fn replay_overrides_reproduce_a_run_exactly() {
    let s = sweep(RANDOM).unwrap();
    let results = s.run(None, &|| {}).unwrap();
    let source = HOVER;
    for r in results.iter().take(3) {
        // The same path as `quad run hover.toml --set ...`.
        let plan = quad_scenario::parse(source, "hover.toml", &r.overrides)
            .unwrap()
            .plan("hover.toml")
            .unwrap();
        let from = plan.output.metrics_from;
        let flight = plan.fly(|_| {}).unwrap();
        let replayed = RunOutcome::of(&flight.evaluation);
        let bits = |m: &RunMetrics| m.values().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&replayed.metrics),
            bits(&r.outcome.metrics),
            "run {}",
            r.index
        );
        assert_eq!(
            (replayed.end, &replayed.message, replayed.passed),
            (r.outcome.end, &r.outcome.message, r.outcome.passed)
        );
        // The row is the log's metrics: computed online by the sweep (no
        // log), they equal those of the kept log replayed.
        let config = quad_sim::metrics::MetricsConfig {
            t_from: Some(from),
            ..Default::default()
        };
        let from_log = quad_sim::metrics::compute(&flight.log, &config).unwrap();
        assert_eq!(bits(&RunMetrics::of(&from_log)), bits(&r.outcome.metrics));
    }
}

fn message(text: &str) -> String {
    sweep(text).unwrap_err().to_string()
}

#[test]
fn bad_sweep_files_are_rejected_with_located_messages() {
    let m = message(&RANDOM.replace("runs = 6", "runs = 6 6"));
    assert!(
        m.contains("s.toml:5:") && m.contains("TOML syntax error"),
        "{m}"
    );

    let m = message(&RANDOM.replace("seed = 42", "sede = 42"));
    assert!(
        m.contains("unknown key `sweep.sede`") && m.contains("did you mean `sweep.seed`"),
        "{m}"
    );

    let m = message(&RANDOM.replace("\"uniform\"", "\"gaussian\""));
    assert!(
        m.contains("sweep.parameter[0].distribution") && m.contains("s.toml:"),
        "{m}"
    );

    let m = message(&RANDOM.replace("key = \"vehicle.mass\"", "key = \"vehicle.mas\""));
    assert!(
        m.contains("sweep.parameter[0].key") && m.contains("did you mean `vehicle.mass`"),
        "{m}"
    );

    let m = message(&RANDOM.replace("mean = 1.0\n", ""));
    assert!(m.contains("sweep.parameter[1].mean"), "{m}");

    let m = message(&RANDOM.replace("runs = 6\n", ""));
    assert!(m.contains("sweep.runs"), "{m}");

    let m = message(&RANDOM.replace("hover.toml", "missing.toml"));
    assert!(m.contains("missing.toml"), "{m}");
}

#[test]
fn a_grid_value_that_is_not_finite_is_named_itself() {
    // Issue 28, item 17: `values = [0.6, nan, 0.7]` was reported as
    // `values = []`.
    let grid = |values: &str| {
        format!(
            "[sweep]\nname = \"g\"\nscenario = \"hover.toml\"\n[[sweep.parameter]]\nkey = \"vehicle.mass\"\ndistribution = \"grid\"\nvalues = {values}\n"
        )
    };
    for (values, said) in [
        ("[0.6, nan, 0.7]", "`sweep.parameter[0].values[1]` = nan"),
        ("[inf]", "`sweep.parameter[0].values[0]` = inf"),
        ("[0.6, 0.7, -inf]", "`sweep.parameter[0].values[2]` = -inf"),
        ("[]", "`sweep.parameter[0].values` = []"),
    ] {
        let m = message(&grid(values));
        assert!(m.contains(said), "{values}: {m}");
        assert!(m.contains("s.toml:7:"), "located: {m}");
    }
}

#[test]
fn only_grid_parameters_need_no_runs_or_the_matching_count() {
    let grid = "[sweep]\nname = \"g\"\nscenario = \"hover.toml\"\n[[sweep.parameter]]\nkey = \"vehicle.mass\"\ndistribution = \"grid\"\nvalues = [0.6, 0.7]\n";
    assert_eq!(sweep(grid).unwrap().runs(), 2);
    let adjust = Adjustments {
        runs: Some(3),
        ..Adjustments::default()
    };
    let m = sweep_with(grid, &adjust).unwrap_err().to_string();
    assert!(m.contains("number of grid points (2)"), "{m}");
}

#[test]
fn boundary_search_brackets_the_failure_within_the_tolerance() {
    let s = sweep(
        r#"
[sweep]
name = "b"
scenario = "hover.toml"
seed = 3
[sweep.boundary]
key = "disturbance[0].torque[0]"
from = 0.0
to = 2.0
tolerance = 0.01
"#,
    )
    .unwrap();
    let b = s.boundary.clone().unwrap();
    let results = s.search(&b);
    assert_eq!(results.len(), 1);
    let r = &results[0];
    assert_eq!(r.status, Status::Found, "{r:?}");
    let (pass, fail) = (r.passing.unwrap(), r.failing.unwrap());
    assert!(fail - pass <= 0.01 && fail > pass, "{r:?}");
    assert!(r.probes.len() <= 2 + 8, "{}", r.probes.len());
    let passes = |v: f64| s.evaluate(&s.probe_overrides(&b.key, None, v)).passed;
    assert!(passes(pass));
    assert!(!passes(fail));
    // Monotone toy: below the bracket passes, above it fails.
    assert!(passes(pass - 0.01));
    assert!(!passes(fail + 0.01));
    assert_eq!(r.failing_overrides, s.probe_overrides(&b.key, None, fail));
}

#[test]
fn boundary_options_search_once_each_and_bad_options_are_rejected() {
    let text = r#"
[sweep]
name = "b"
scenario = "hover.toml"
[sweep.boundary]
key = "disturbance[0].torque[0]"
from = 0.0
to = 2.0
tolerance = 0.05
options = ['controller.switching.attitude={kind="sign"}', 'controller.switching.attitude={kind="sat", boundary_layer=0.1}']
"#;
    let s = sweep(text).unwrap();
    let results = s.search(s.boundary.as_ref().unwrap());
    assert_eq!(results.len(), 2);
    for (r, o) in results.iter().zip(&s.boundary.as_ref().unwrap().options) {
        assert_eq!(r.option.as_deref(), Some(o.as_str()));
        assert_eq!(r.status, Status::Found, "{r:?}");
        assert!(r.failing_overrides.contains(o));
    }
    let m = sweep(&text.replace("kind=\"sign\"", "kind=\"sine\""))
        .unwrap_err()
        .to_string();
    assert!(m.contains("sweep.boundary.options[0]"), "{m}");
}

#[test]
fn literal_round_trips() {
    for x in [0.1, 1.0, 1e-7, 123456789.125, -0.0, 0.6499999999999999] {
        let v: toml::Table = toml::from_str(&format!("v = {}", literal(x))).unwrap();
        assert_eq!(v["v"].as_float().unwrap().to_bits(), x.to_bits());
    }
}

#[test]
fn scenario_path_is_relative_to_the_sweep_file() {
    let s = sweep(RANDOM).unwrap();
    assert!(s.scenario.ends_with(Path::new("hover.toml")));
    assert_eq!(
        s.overrides,
        ["controller.preset=\"tuned\"", "sim.duration=1.0"]
    );
}

#[test]
fn batches_put_end_to_end_give_the_rows_of_the_whole_sweep() {
    let s = sweep(&RANDOM.replace("runs = 6", "runs = 7")).unwrap();
    let whole = s.run(Some(2), &|| {}).unwrap();
    for cuts in [
        vec![0, 7],
        vec![0, 1, 7],
        vec![0, 3, 4, 7],
        vec![0, 2, 4, 6, 7],
    ] {
        let mut joined = Vec::new();
        for w in cuts.windows(2) {
            let part = s.run_range(w[0]..w[1], Some(1), &|| {}).unwrap();
            assert_eq!(part.len(), w[1] - w[0]);
            assert_eq!(part.first().map(|r| r.index), Some(w[0]));
            joined.extend(part);
        }
        assert_eq!(runs_csv(&s, &joined), runs_csv(&s, &whole), "{cuts:?}");
        // Debug prints every f64 exactly (NaN too, unlike `==`).
        assert_eq!(format!("{joined:?}"), format!("{whole:?}"), "{cuts:?}");
    }
    assert!(s.run_range(3..3, None, &|| {}).unwrap().is_empty());
    let m = s.run_range(5..8, None, &|| {}).unwrap_err().to_string();
    assert!(m.contains("5..8") && m.contains("it has 7"), "{m}");
    #[allow(clippy::reversed_empty_ranges)]
    let backwards = s.run_range(4..2, None, &|| {});
    assert!(matches!(backwards, Err(SweepError::Range { .. })));
}

#[test]
fn from_texts_rebuilds_the_sweep_without_reading_files() {
    let adjust = Adjustments {
        runs: Some(3),
        seed: Some(9),
        overrides: vec!["sim.duration=0.8".into()],
        boundary: None,
    };
    let loaded = sweep_with(RANDOM, &adjust).unwrap();
    // The temporary folder is gone: nothing can be read from it.
    assert!(!loaded.dir().exists(), "{}", loaded.dir().display());
    assert_eq!(loaded.text(), RANDOM);
    assert_eq!(loaded.scenario_source(), HOVER);
    let rebuilt = Sweep::from_texts(
        loaded.text(),
        &loaded.origin,
        loaded.dir(),
        loaded.scenario_source(),
        &adjust,
    )
    .unwrap();
    assert_eq!(rebuilt.scenario, loaded.scenario);
    assert_eq!(rebuilt.overrides, loaded.overrides);
    assert_eq!(rebuilt.parameters, loaded.parameters);
    assert_eq!((rebuilt.seed, rebuilt.runs()), (9, 3));
    let (a, b) = (
        loaded.run(None, &|| {}).unwrap(),
        rebuilt.run(None, &|| {}).unwrap(),
    );
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    assert_eq!(
        format!("{:?}", SweepSummary::new(&loaded, &a)),
        format!("{:?}", SweepSummary::new(&rebuilt, &b))
    );

    // Text errors name the origin, as from a file.
    let m = Sweep::from_texts(
        &RANDOM.replace("seed = 42", "sede = 42"),
        "<string>",
        Path::new("."),
        HOVER,
        &Adjustments::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        m.starts_with("<string>:") && m.contains("sweep.sede"),
        "{m}"
    );
    let m = Sweep::from_texts(
        RANDOM,
        "<string>",
        Path::new("."),
        &HOVER.replace("plant_dt = 0.001", "plant_dt = -0.001"),
        &Adjustments::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        m.contains("hover.toml") && m.contains("sim.plant_dt"),
        "{m}"
    );
}

#[test]
fn termination_names_round_trip() {
    for t in RunEnd::ALL {
        assert_eq!(RunEnd::from_name(t.name()), Some(t));
        assert_eq!(serde_json::to_string(&t).unwrap(), format!("\"{t}\""));
    }
    assert_eq!(RunEnd::from_name("crashed"), None);
    let s = sweep(&RANDOM.replace("low = 0.455", "low = -0.1")).unwrap();
    let index = (0..100)
        .find(|&i| s.values(i)[0] < 0.0)
        .expect("a negative mass among 100 draws");
    let invalid = s.run_one(index);
    assert_eq!(invalid.outcome.end, RunEnd::Invalid);
    assert!(!invalid.outcome.passed && invalid.outcome.metrics.x_rmse.is_nan());
}

#[test]
fn a_journal_keeps_runs_exactly_drops_a_cut_line_and_knows_its_sweep() {
    use super::journal::{FILE, Journal, JournalError};
    let s = sweep(&RANDOM.replace("runs = 6", "runs = 7")).unwrap();
    let whole = s.run(Some(1), &|| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut j = Journal::create(dir.path(), &s).unwrap();
    j.append(&whole[..3]).unwrap();
    drop(j);
    // A kill in the middle of the next batch: half a line, no `\n`.
    let line = super::journal::encode(&whole[3]).to_string();
    let path = dir.path().join(FILE);
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str(&line[..line.len() / 2]);
    std::fs::write(&path, &text).unwrap();
    let (mut j, kept) = Journal::resume(dir.path(), &s).unwrap();
    assert_eq!(kept, 3);
    let read_back = |j: &Journal| {
        let mut runs = Vec::new();
        j.runs(&s).for_each(&mut |r| runs.push(r.clone())).unwrap();
        runs
    };
    assert_eq!(
        format!("{:?}", read_back(&j)),
        format!("{:?}", &whole[..3]),
        "bit for bit"
    );
    j.append(&whole[3..]).unwrap();
    drop(j);
    let (j, all) = Journal::resume(dir.path(), &s).unwrap();
    assert_eq!(all, 7);
    assert_eq!(format!("{:?}", read_back(&j)), format!("{whole:?}"));
    // The files written from the journal are those written from memory.
    let (runs_csv_path, json_path) = (dir.path().join("runs.csv"), dir.path().join("sweep.json"));
    let from_disk = SweepSummary::from_source(&s, &j.runs(&s)).unwrap();
    assert_eq!(from_disk, SweepSummary::new(&s, &whole));
    super::output::write_set(&runs_csv_path, &json_path, &s, &j.runs(&s), &from_disk).unwrap();
    assert_eq!(
        std::fs::read_to_string(&runs_csv_path).unwrap(),
        runs_csv(&s, &whole)
    );
    // Another seed is another sweep.
    let other = sweep(
        &RANDOM
            .replace("runs = 6", "runs = 7")
            .replace("seed = 42", "seed = 43"),
    )
    .unwrap();
    let err = Journal::resume(dir.path(), &other).err().unwrap();
    assert!(matches!(err, JournalError::Invalid { .. }), "{err}");
    assert!(
        err.to_string().contains("belongs to another sweep"),
        "{err}"
    );
}

#[test]
fn a_journal_line_changed_cut_or_not_the_sweeps_is_refused_naming_its_line() {
    // Issue 28, item 6: a run line with 2 values where the sweep has more,
    // a flipped bit, a NaN bit pattern or another seed gave wrong rows
    // with exit 0.
    use super::journal::{FILE, Journal, encode, frame};
    let s = sweep(&RANDOM.replace("runs = 6", "runs = 4")).unwrap();
    let whole = s.run(Some(1), &|| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut j = Journal::create(dir.path(), &s).unwrap();
    j.append(&whole).unwrap();
    drop(j);
    let path = dir.path().join(FILE);
    let good = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    assert_eq!(lines.len(), 5);
    // Each mutation replaces line 3 (run 1), or appends a line; the
    // message must name the line and say why.
    let reframed = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v = encode(&whole[1]);
        edit(&mut v);
        frame(&v.to_string()).trim_end().to_string()
    };
    let flipped = {
        // One bit of one metric flipped, the checksum left as it was.
        let mut line = lines[2].to_string();
        let at = line.find("\"metrics\":[").unwrap() + 11;
        let digit = line[at..].find(|c: char| c.is_ascii_digit()).unwrap() + at;
        let d = line.as_bytes()[digit];
        line.replace_range(
            digit..=digit,
            &char::from(if d == b'9' { b'8' } else { d + 1 }).to_string(),
        );
        line
    };
    let cases: Vec<(String, usize, &str)> = vec![
        (flipped, 3, "checksum"),
        (lines[2].replace('\t', " "), 3, "no checksum"),
        (
            reframed(&|v| v["values"] = serde_json::json!([v["values"][0]])),
            3,
            "1 parameter values, but the sweep has 2 parameters",
        ),
        (
            reframed(&|v| v["values"][1] = serde_json::json!(f64::NAN.to_bits())),
            3,
            "`wind.mean[0]` = nan, but the sweep draws",
        ),
        (
            reframed(&|v| v["seed"] = serde_json::json!(7)),
            3,
            "seed 7, but the sweep derives",
        ),
        (
            reframed(&|v| v["index"] = serde_json::json!(2)),
            3,
            "run 2 where run 1 was expected",
        ),
        (
            reframed(&|v| v["overrides"][0] = serde_json::json!("vehicle.mass=9")),
            3,
            "replay overrides",
        ),
        (
            reframed(&|v| v["metrics"] = serde_json::json!([1])),
            3,
            "run 1",
        ),
    ];
    for (line, number, why) in cases {
        let mut text: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        text[number - 1] = line;
        std::fs::write(&path, text.join("\n") + "\n").unwrap();
        let err = Journal::resume(dir.path(), &s)
            .err()
            .expect(why)
            .to_string();
        assert!(err.contains(&format!("line {number}: ")), "{why}: {err}");
        assert!(err.contains(why), "{why}: {err}");
        assert!(
            err.contains("with --force instead of --resume"),
            "{why}: {err}"
        );
    }
    // A run beyond the sweep's, with a good checksum.
    let mut extra = encode(&whole[3]);
    extra["index"] = serde_json::json!(4);
    std::fs::write(&path, good.clone() + &frame(&extra.to_string())).unwrap();
    let err = Journal::resume(dir.path(), &s).err().unwrap().to_string();
    assert!(
        err.contains("line 6: run 4, but the sweep has 4 runs"),
        "{err}"
    );
    // A journal of version 1 (no checksums) is refused as such.
    let old: String = lines
        .iter()
        .map(|l| {
            l.rsplit_once('\t')
                .unwrap()
                .0
                .replace("\"quadsim_sweep_journal\":2", "\"quadsim_sweep_journal\":1")
                + "\n"
        })
        .collect();
    std::fs::write(&path, old).unwrap();
    let err = Journal::resume(dir.path(), &s).err().unwrap().to_string();
    assert!(err.contains("line 1: a journal of version 1"), "{err}");
    // A last line cut by a kill (no `\n`) is dropped, whatever it holds.
    std::fs::write(&path, good.clone() + "{\"index\":4,\"seed").unwrap();
    let (_, kept) = Journal::resume(dir.path(), &s).unwrap();
    assert_eq!(kept, 4);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), good);
}

#[test]
fn a_parameter_key_listed_twice_is_refused_naming_both() {
    // Issue 28, item 16: runs.csv had two columns of one name and the
    // replay line set the key twice.
    let twice = format!(
        "{RANDOM}\n[[sweep.parameter]]\nkey = \"vehicle.mass\"\ndistribution = \"grid\"\nvalues = [0.6, 0.7]\n"
    );
    let Err(err) = sweep(&twice.replace("runs = 6", "runs = 4")) else {
        panic!("a key swept twice accepted");
    };
    let message = err.to_string();
    assert!(
        message.contains("sweep.parameter[2].key")
            && message.contains("\"vehicle.mass\"")
            && message.contains("is already swept by sweep.parameter[0]"),
        "{message}"
    );
}

#[test]
fn sixty_four_grid_parameters_of_two_values_are_refused_not_wrapped_to_no_runs() {
    // Issue "Reliability", item 1: 2^64 grid points wrapped the run count
    // to 0, and the sweep wrote nothing with exit 0.
    let keys = [
        "vehicle.mass",
        "wind.mean[0]",
        "wind.mean[1]",
        "wind.mean[2]",
    ];
    let mut text = String::from("[sweep]\nname = \"g\"\nscenario = \"hover.toml\"\n");
    for i in 0..64 {
        text.push_str(&format!(
            "[[sweep.parameter]]\nkey = \"{}\"\ndistribution = \"grid\"\nvalues = [0.6, 0.7]\n",
            keys[i % keys.len()]
        ));
    }
    let Err(err) = sweep(&text) else {
        panic!("2^64 grid points accepted");
    };
    let message = err.to_string();
    assert!(
        message.contains("more grid points than a count can hold"),
        "{message}"
    );
}
