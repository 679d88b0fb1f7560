//! Faults found before anything is simulated, with a message naming what is
//! wrong and exit 2 (issue "Reliability", items 5, 7 and 8).

use crate::common::{HOVER, code, entries, folder_with, run_in, stderr, workspace};

#[test]
fn an_output_folder_that_cannot_be_written_is_refused_before_the_run() {
    // /proc exists and takes no new files, even for root. A 3000 s run would
    // take minutes; the folder's check comes first, with its own message
    // (after a run the message would name the file, run.csv).
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--out",
            "/proc",
            "--set",
            "sim.duration=3000",
            "--set",
            "mission[1].duration=3000",
        ],
    );
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("cannot create or write in the output folder `/proc`")
            && !err.contains("run.csv"),
        "{err}"
    );
    let out = run_in(
        dir.path(),
        &[
            "sweep",
            &crate::common::workspace()
                .join("scenarios/sweeps/robustness.toml")
                .display()
                .to_string(),
            "--out",
            "/proc",
        ],
    );
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(
        stderr(&out).contains("cannot create or write in the output folder `/proc`"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn thousands_of_threads_are_refused_with_the_bound() {
    let sweep = crate::common::workspace().join("scenarios/sweeps/robustness.toml");
    let dir = folder_with(&[]);
    let out = run_in(
        dir.path(),
        &[
            "sweep",
            &sweep.display().to_string(),
            "--threads",
            "5000",
            "--out",
            "x",
        ],
    );
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("--threads 5000: must be 1 to 256"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("x").exists(), "nothing is created");
}

#[test]
fn a_sweep_named_dot_dot_cannot_write_outside_out() {
    let sweep = "[sweep]\nname = \"..\"\nscenario = \"hover.toml\"\nruns = 1\n";
    let dir = folder_with(&[("hover.toml", HOVER), ("up.toml", sweep)]);
    let out = run_in(dir.path(), &["sweep", "up.toml"]);
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("up.toml:2:8: invalid value for `sweep.name` = \"..\""),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("runs.csv").exists() && !dir.path().join("sweep.json").exists());
}

#[test]
fn a_loop_rate_too_small_to_count_is_refused_and_numbers_print_short() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(
        dir.path(),
        &["check", "hover.toml", "--set", "sim.outer_rate=1e-300"],
    );
    assert_eq!(code(&out), 2);
    let err = stderr(&out);
    assert!(
        err.contains("`sim.outer_rate` = 1e-300 Hz: must divide"),
        "{err}"
    );
    let out = run_in(
        dir.path(),
        &["check", "hover.toml", "--set", "sim.duration=1e308"],
    );
    assert_eq!(code(&out), 2);
    let err = stderr(&out);
    assert!(
        err.contains("`sim.duration` = 1e308:") && err.len() < 200,
        "{err}"
    );
}

#[test]
fn boundary_bounds_are_blamed_on_the_right_argument() {
    let sweep = crate::common::workspace().join("scenarios/sweeps/robustness.toml");
    let sweep = sweep.display().to_string();
    let dir = folder_with(&[]);
    let args = |from: &str, to: &str| {
        run_in(
            dir.path(),
            &[
                "sweep",
                &sweep,
                "--boundary",
                "wind.mean[0]",
                "--from",
                from,
                "--to",
                to,
                "--out",
                "x",
            ],
        )
    };
    let out = args("nan", "5");
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("--from nan: must be a finite number"),
        "{}",
        stderr(&out)
    );
    let out = args("-1e308", "1e308");
    assert_eq!(code(&out), 2);
    let err = stderr(&out);
    assert!(
        err.contains("--to 1e308: is too far from `--from` (-1e308)") && !err.contains("tolerance"),
        "{err}"
    );
}

#[test]
fn a_set_value_followed_by_more_toml_is_refused_not_cut() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(
        dir.path(),
        &[
            "check",
            "hover.toml",
            "--set",
            "vehicle.mass=0.8\n[limits]\nmax_speed = 1",
        ],
    );
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("followed by more TOML (`limits`)"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn an_interrupted_sweep_keeps_its_runs_and_resume_finishes_it_with_identical_rows() {
    // Issue "Reliability", item 3: SIGINT during a sweep used to keep
    // nothing. Now the finished batches are in the journal, the exit code is
    // 130, and --resume gives the rows of an uninterrupted sweep.
    let sweep = crate::common::workspace().join("scenarios/sweeps/robustness.toml");
    let sweep = sweep.display().to_string();
    let dir = folder_with(&[]);
    let args = |out: &str| -> Vec<String> {
        [
            "sweep",
            &sweep,
            "--runs",
            "600",
            "--threads",
            "1",
            "--quiet",
            "--out",
            out,
        ]
        .map(String::from)
        .to_vec()
    };
    let journal = dir.path().join("cut/.sweep-journal.jsonl");
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin!("quad"))
        .args(args("cut"))
        .current_dir(dir.path())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the first batch (256 runs) to reach the journal, then stop.
    let out = interrupt_when(child, "a batch in the journal", || {
        std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) >= 2
    });
    let err = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(0) {
        // The sweep finished before the signal arrived: nothing to resume.
        return;
    }
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted after") && err.contains("--resume"),
        "{err}"
    );
    assert!(
        !dir.path().join("cut/runs.csv").exists(),
        "no partial runs.csv"
    );
    let kept = std::fs::read_to_string(&journal).unwrap().lines().count() - 1;
    assert!((256..600).contains(&kept), "{kept} runs kept");

    // Another sweep's --resume is refused; this one's finishes it.
    let mut other = args("cut");
    other.extend(["--seed".into(), "7".into(), "--resume".into()]);
    let refused = run_in(
        dir.path(),
        &other.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    assert_eq!(code(&refused), 2);
    assert!(
        stderr(&refused).contains("belongs to another sweep"),
        "{}",
        stderr(&refused)
    );
    let mut resume = args("cut");
    resume.push("--resume".into());
    let done = run_in(
        dir.path(),
        &resume.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    assert_eq!(code(&done), 0, "{}", stderr(&done));
    assert!(
        !journal.exists(),
        "the journal goes once the sweep is written"
    );
    let full = run_in(
        dir.path(),
        &args("full").iter().map(String::as_str).collect::<Vec<_>>(),
    );
    assert_eq!(code(&full), 0);
    for f in ["runs.csv", "sweep.json"] {
        let (a, b) = (
            dir.path().join("cut").join(f),
            dir.path().join("full").join(f),
        );
        assert!(
            std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
            "{f} differs"
        );
    }
    // With no journal left, --resume says so.
    let again = run_in(
        dir.path(),
        &resume.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    assert_eq!(code(&again), 2);
    assert!(stderr(&again).contains("no journal"), "{}", stderr(&again));
}

#[test]
fn a_sweeps_two_files_are_one_set() {
    // A folder where sweep.json goes: runs.csv must not appear alone.
    let sweep = crate::common::workspace().join("scenarios/sweeps/robustness.toml");
    let dir = folder_with(&[]);
    std::fs::create_dir_all(dir.path().join("x/sweep.json")).unwrap();
    let out = run_in(
        dir.path(),
        &[
            "sweep",
            &sweep.display().to_string(),
            "--runs",
            "2",
            "--out",
            "x",
            "--quiet",
        ],
    );
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(
        stderr(&out).contains("cannot write `x/sweep.json`"),
        "{}",
        stderr(&out)
    );
    // The journal stays (the runs are done); no runs.csv, no staging.
    assert_eq!(
        entries(&dir.path().join("x")),
        [".sweep-journal.jsonl", "sweep.json"]
    );
}

#[test]
fn an_interrupted_run_removes_its_unfinished_files_and_keeps_the_previous_ones() {
    // Issue "Reliability", item 4: a run stopped while writing left its
    // temporary files (up to 220 MB) behind until the next run. Now SIGINT
    // removes them, the folder keeps the previous run's files, exit 130.
    let scenario = crate::common::workspace().join("scenarios/fig3-inner-loop.toml");
    let scenario = scenario.display().to_string();
    let dir = folder_with(&[]);
    let first = run_in(dir.path(), &["run", &scenario, "--quiet", "--out", "o"]);
    assert_eq!(code(&first), 0, "{}", stderr(&first));
    let out = dir.path().join("o");
    let before = files(&out);
    assert!(before.len() >= 3, "{before:?}");
    // A long run into the same folder, signalled while its files are being
    // written (its staging folder exists).
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin!("quad"))
        .args([
            "run",
            &scenario,
            "--quiet",
            "--out",
            "o",
            "--set",
            "sim.duration=400",
        ])
        .current_dir(dir.path())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let done = interrupt_when(child, "a staging folder", || {
        entries(&out)
            .iter()
            .any(|n| n.starts_with(".quad-staging-"))
    });
    let err = String::from_utf8_lossy(&done.stderr);
    if done.status.code() == Some(0) {
        // The files were moved in before the signal arrived: a whole set.
        assert!(entries(&out).iter().all(|n| !n.starts_with('.')));
        return;
    }
    assert_eq!(done.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let after = files(&out);
    assert!(
        after == before,
        "the folder holds the previous run's files, nothing else: {:?}",
        after.iter().map(|(n, _)| n).collect::<Vec<_>>()
    );
}

/// A processor-in-the-loop run without its board image or QEMU exits 3,
/// naming what is missing and how to get it, and writes nothing; a
/// controller configuration the board cannot fly (valid in f64, out of
/// range once rounded to the board's f32) is bad input (2).
/// Without --pil-image, `--pil` flies the image QUADSIM_PIL_IMAGE names,
/// else the checkout's that built `quad` (from any folder), else the
/// current folder's (issue "first hour, second round", item 4).
#[test]
fn the_board_image_is_found_without_pil_image() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let mut cmd = assert_cmd::Command::cargo_bin("quad").unwrap();
    let out = cmd
        .current_dir(dir.path())
        .env("QUADSIM_PIL_IMAGE", "/nonexistent/board.elf")
        .args(["run", "hover.toml", "--pil", "--out", "o"])
        .output()
        .unwrap();
    assert_eq!(code(&out), 3, "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("no board image at `/nonexistent/board.elf`"),
        "{err}"
    );
    assert!(
        err.contains("QUADSIM_PIL_IMAGE") && err.contains("minutes"),
        "{err}"
    );
    // From a folder outside the checkout: the checkout's image, when it is
    // built, or the relative default, never a path of the current folder
    // that happens to exist.
    let checkout = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let built = checkout.join(quad_pil_host::DEFAULT_IMAGE);
    let mut cmd = assert_cmd::Command::cargo_bin("quad").unwrap();
    let out = cmd
        .current_dir(dir.path())
        .env_remove("QUADSIM_PIL_IMAGE")
        .args([
            "run",
            "hover.toml",
            "--pil",
            "--qemu",
            "/nonexistent/qemu",
            "--out",
            "o",
        ])
        .output()
        .unwrap();
    assert_eq!(code(&out), 3, "{}", stderr(&out));
    let err = stderr(&out);
    if built.is_file() {
        // Found (whatever then stops the run: here the missing QEMU).
        assert!(!err.contains("no board image"), "{err}");
    } else {
        assert!(
            err.contains(&format!(
                "no board image at `{}`",
                quad_pil_host::DEFAULT_IMAGE
            )),
            "{err}"
        );
    }
}

#[test]
fn a_pil_run_without_its_image_or_qemu_exits_3_and_writes_nothing() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--pil",
            "--pil-image",
            "missing.elf",
            "--out",
            "o",
        ],
    );
    assert_eq!(code(&out), 3, "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("no board image at `missing.elf`") && err.contains("cargo build --release"),
        "{err}"
    );
    assert!(!dir.path().join("o").join("run.csv").exists());
    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--pil",
            "--pil-image",
            "hover.toml",
            "--qemu",
            "/nonexistent/qemu",
            "--out",
            "o",
        ],
    );
    assert_eq!(code(&out), 3, "{}", stderr(&out));
    assert!(
        stderr(&out).contains("cannot start `/nonexistent/qemu`"),
        "{}",
        stderr(&out)
    );
    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--pil-host",
            "--set",
            "controller.kind=\"se3\"",
            "--set",
            "controller.min_thrust_ratio=0.99999999999",
            "--out",
            "o",
        ],
    );
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(
        stderr(&out).contains("(kind \"se3\") rounded to f32")
            && stderr(&out).contains("`min_thrust_ratio` must be in [0, 1), got 1"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("o").join("run.csv").exists());
}

#[test]
fn a_pil_timeout_outside_1_ms_to_1_day_is_refused_with_the_range_not_a_panic() {
    let dir = folder_with(&[("hover.toml", HOVER)]);
    // Too large for a `Duration` (a panic once), too small to wait for
    // (once "no frame within 0ns"), or not a duration at all.
    for value in [
        "1e308",
        "18446744073709551616",
        "1e-300",
        "5e-324",
        "0.0009",
        "0",
        "-1",
        "nan",
        "inf",
        "ten",
    ] {
        let arg = format!("--pil-timeout={value}");
        let out = run_in(
            dir.path(),
            &["run", "hover.toml", "--pil", &arg, "--out", "o"],
        );
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{value}: {err}");
        assert!(
            err.contains(&format!("'{value}' for '--pil-timeout <SECONDS>'"))
                && err.contains("from 0.001 (1 ms) to 86400 (1 day)"),
            "{value}: {err}"
        );
        assert!(!err.contains("panicked"), "{value}: {err}");
        assert!(!dir.path().join("o").exists(), "{value}");
    }
}

/// Sends SIGINT to `child` once `ready()` (polled every 2 ms, at most
/// 300 s, `what` naming it in the failure), then waits for its output.
fn interrupt_when(
    child: std::process::Child,
    what: &str,
    mut ready: impl FnMut() -> bool,
) -> std::process::Output {
    let start = std::time::Instant::now();
    while !ready() {
        assert!(start.elapsed().as_secs() < 300, "no {what}");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let pid = child.id().to_string();
    assert!(
        std::process::Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    child.wait_with_output().unwrap()
}

/// The files of `dir` with their bytes, by name.
fn files(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    entries(dir)
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).unwrap();
            (n, bytes)
        })
        .collect()
}

#[test]
fn a_sweep_of_more_runs_than_memory_holds_starts_in_flat_memory_and_stops_on_a_signal() {
    // Issue "Reliability", item 1: `--runs 1000000000` asked for 136 GB
    // up front (abort, exit 134) and `--runs 18446744073709551615`
    // panicked (exit 101). Now they start, keep their runs in the journal
    // only, and stop on SIGINT with exit 130.
    let sweep = crate::common::workspace().join("scenarios/sweeps/robustness.toml");
    let sweep = sweep.display().to_string();
    let dir = folder_with(&[]);
    for runs in ["1000000000", "18446744073709551615"] {
        let out = format!("big-{runs}");
        let journal = dir.path().join(&out).join(".sweep-journal.jsonl");
        let child = std::process::Command::new(assert_cmd::cargo::cargo_bin!("quad"))
            .args([
                "sweep",
                &sweep,
                "--runs",
                runs,
                "--threads",
                "1",
                "--quiet",
                "--out",
                &out,
                // Short runs: the shipped sweep's window starts at 4 s.
                "--set",
                "sim.duration=0.2",
                "--set",
                "output.metrics_from=0.05",
                "--set",
                "pass.after=0.05",
            ])
            .current_dir(dir.path())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let status = format!("/proc/{}/status", child.id());
        let mut peak_kb = 0u64;
        let done = interrupt_when(child, "two batches in the journal", || {
            // The memory high-water mark so far (where /proc tells).
            if let Ok(text) = std::fs::read_to_string(&status)
                && let Some(kb) = text
                    .lines()
                    .find_map(|l| l.strip_prefix("VmHWM:"))
                    .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            {
                peak_kb = kb;
            }
            std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) > 512
        });
        let err = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(130), "{runs}: {err}");
        assert!(err.contains(&format!("of {runs} runs")), "{err}");
        assert!(
            peak_kb < 200_000,
            "{runs}: {peak_kb} kB high-water mark after 512 runs"
        );
    }
}

#[test]
fn a_folder_in_use_by_a_sweep_is_refused_at_once_and_a_kill_leaves_no_stale_lock() {
    // Issue 28, item 5: two sweeps into one folder flew every run and lost
    // both (journals mixed, no runs.csv). Now the first holds the folder's
    // lock for its life; a second sweep or run into it is refused at once.
    let sweep = crate::common::workspace().join("scenarios/sweeps/robustness.toml");
    let sweep = sweep.display().to_string();
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let journal = dir.path().join("cc/.sweep-journal.jsonl");
    /// Kills the sweep when dropped, so that a failed assertion does not
    /// leave it flying 100,000 runs.
    struct Killed(std::process::Child);
    impl Drop for Killed {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let mut child = Killed(
        std::process::Command::new(assert_cmd::cargo::cargo_bin!("quad"))
            .args([
                "sweep",
                &sweep,
                "--runs",
                "100000",
                "--threads",
                "1",
                "--quiet",
                "--out",
                "cc",
            ])
            .current_dir(dir.path())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap(),
    );
    let start = std::time::Instant::now();
    while !journal.exists() {
        assert!(start.elapsed().as_secs() < 300, "no journal");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let header = std::fs::read_to_string(&journal).unwrap();
    for args in [
        &[
            "sweep", &sweep, "--runs", "3000", "--seed", "7", "--out", "cc",
        ][..],
        &["sweep", &sweep, "--runs", "3000", "--out", "cc", "--resume"],
        &["run", "hover.toml", "--out", "cc"],
    ] {
        let t = std::time::Instant::now();
        let out = run_in(dir.path(), args);
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{args:?}: {err}");
        assert!(
            err.contains("the output folder `cc` is in use by another quad run or sweep")
                && err.contains("--out DIR"),
            "{args:?}: {err}"
        );
        assert!(t.elapsed().as_secs() < 20, "{args:?} not refused at once");
    }
    // The first sweep's journal was not touched by the refused ones.
    assert!(
        std::fs::read_to_string(&journal)
            .unwrap()
            .starts_with(&header)
    );
    assert!(!dir.path().join("cc/run.csv").exists());
    // kill -9: the operating system releases the lock.
    child.0.kill().unwrap();
    child.0.wait().unwrap();
    let out = run_in(dir.path(), &["run", "hover.toml", "--out", "cc", "--quiet"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
}

#[test]
fn a_file_larger_than_ulimit_f_is_exit_2_with_a_message_not_a_kill() {
    // Issue 28, item 14: SIGXFSZ killed quad (exit 153, no message, its
    // staging files left). Now it is ignored and EFBIG is a write error.
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -f 64 && exec \"$0\" run hover.toml --out o --quiet")
        .arg(assert_cmd::cargo::cargo_bin!("quad"))
        .current_dir(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cannot write") && err.contains("File too large"),
        "{err}"
    );
    assert!(entries(&dir.path().join("o")).is_empty(), "files left");
}

#[test]
fn a_sweep_over_an_interrupted_ones_journal_is_refused_unless_resumed_or_forced() {
    // Issue 28, item 15: a sweep without --resume silently threw away the
    // runs an interrupted one had kept.
    use crate::common::HOVER_SWEEP;
    let dir = folder_with(&[("hover.toml", HOVER), ("sweep.toml", HOVER_SWEEP)]);
    std::fs::create_dir(dir.path().join("o")).unwrap();
    let journal = dir.path().join("o/.sweep-journal.jsonl");
    std::fs::write(&journal, "kept runs\n").unwrap();
    let out = run_in(
        dir.path(),
        &["sweep", "sweep.toml", "--out", "o", "--quiet"],
    );
    let err = stderr(&out);
    assert_eq!(code(&out), 2, "{err}");
    assert!(
        err.contains("o/.sweep-journal.jsonl` holds the runs of a sweep that did not finish")
            && err.contains("--resume")
            && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&journal).unwrap(), "kept runs\n");
    let both = run_in(
        dir.path(),
        &["sweep", "sweep.toml", "--out", "o", "--force", "--resume"],
    );
    assert_eq!(code(&both), 2, "{}", stderr(&both));
    let forced = run_in(
        dir.path(),
        &["sweep", "sweep.toml", "--out", "o", "--quiet", "--force"],
    );
    assert_eq!(code(&forced), 0, "{}", stderr(&forced));
    assert_eq!(entries(&dir.path().join("o")), ["runs.csv", "sweep.json"]);
}

#[test]
fn an_output_in_the_way_or_a_negative_tolerance_gets_a_message_that_says_what_is_wrong() {
    // Issue 28, item 17: an output folder that is a file said "File exists
    // (os error 17)"; a run.csv that is a folder was found after the
    // flight; `--tolerance -1` was read as a flag.
    use crate::common::HOVER_SWEEP;
    let dir = folder_with(&[
        ("hover.toml", HOVER),
        ("sweep.toml", HOVER_SWEEP),
        ("file", "x"),
    ]);
    let out = run_in(dir.path(), &["run", "hover.toml", "--out", "file"]);
    let err = stderr(&out);
    assert_eq!(code(&out), 2, "{err}");
    assert!(err.contains("`file`: it is a file, not a folder"), "{err}");
    std::fs::create_dir_all(dir.path().join("o/run.csv")).unwrap();
    let t = std::time::Instant::now();
    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--out",
            "o",
            "--set",
            "sim.duration=300",
        ],
    );
    let err = stderr(&out);
    assert_eq!(code(&out), 2, "{err}");
    assert!(
        err.contains("cannot write `o/run.csv`: it is a folder, where the run writes a file"),
        "{err}"
    );
    assert!(t.elapsed().as_secs() < 20, "found after the flight");
    let out = run_in(
        dir.path(),
        &[
            "sweep",
            "sweep.toml",
            "--boundary",
            "vehicle.mass",
            "--from",
            "0.5",
            "--to",
            "0.9",
            "--tolerance",
            "-1",
        ],
    );
    let err = stderr(&out);
    assert_eq!(code(&out), 2, "{err}");
    // The argument is blamed, not the sweep file's `[sweep.boundary]`.
    assert!(
        err.contains("--tolerance -1: must be a positive")
            && !err.contains("sweep.toml")
            && !err.contains("unexpected argument"),
        "{err}"
    );
}

#[test]
fn runs_0_is_blamed_on_the_argument_not_the_files_runs_line() {
    // Issue 28, item 17: `--runs 0` pointed at the sweep file's `runs = 2`.
    use crate::common::HOVER_SWEEP;
    let dir = folder_with(&[("hover.toml", HOVER), ("sweep.toml", HOVER_SWEEP)]);
    let out = run_in(
        dir.path(),
        &["sweep", "sweep.toml", "--runs", "0", "--out", "o"],
    );
    let err = stderr(&out);
    assert_eq!(code(&out), 2, "{err}");
    assert!(
        err.starts_with("error: --runs 0: must be at least 1"),
        "{err}"
    );
    assert!(!err.contains("sweep.toml:"), "{err}");
    assert!(!dir.path().join("o").exists());
}

#[test]
fn a_long_run_under_ulimit_v_keeps_no_log_without_csv_or_mcap_and_never_aborts() {
    // Issue 28, item 10: the whole log was reserved up front (about 500 B
    // per 1 kHz row), even with `--format summary`, and under `ulimit -v`
    // the reservation aborted (exit 134). Now a run that writes no CSV or
    // MCAP keeps no log, and one that does grows it a chunk at a time: a
    // chunk that cannot be had is exit 2 saying what to change.
    let long = HOVER.replace("duration = 3.0", "duration = 1500.0");
    let long = long.replace("duration = 5.0", "duration = 1e6");
    let dir = folder_with(&[("long.toml", &long)]);
    let run = |format: &str| {
        std::process::Command::new("sh")
            .arg("-c")
            .arg("ulimit -v 300000 && exec \"$0\" run long.toml --out \"$1\" --quiet --format \"$1\"")
            .arg(assert_cmd::cargo::cargo_bin!("quad"))
            .arg(format)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    // 1.5 million rows: about 700 MB of log, more than the limit.
    let out = run("csv");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("out of memory: the log kept ")
            && err.contains("raise output.decimation")
            && err.contains("--format summary"),
        "{err}"
    );
    assert!(!err.contains("memory allocation of"), "an abort: {err}");
    assert!(entries(&dir.path().join("csv")).is_empty(), "files left");
    // The same run without a log flies within the limit.
    let out = run("summary");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(matches!(out.status.code(), Some(0 | 1)), "{err}");
    assert_eq!(entries(&dir.path().join("summary")), ["summary.json"]);
}

/// The pids of the processes whose parent is `pid`, and which are not
/// zombies (from /proc).
fn live_children(pid: u32) -> Vec<u32> {
    let mut children = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(stat) = std::fs::read_to_string(entry.path().join("stat")) else {
            continue;
        };
        // `pid (comm) state ppid ...`; comm may hold spaces.
        let Some(after) = stat.rsplit_once(") ").map(|(_, a)| a) else {
            continue;
        };
        let mut fields = after.split_whitespace();
        let (state, ppid) = (fields.next(), fields.next());
        if ppid == Some(&pid.to_string()) && state != Some("Z") {
            children.extend(
                entry
                    .file_name()
                    .to_str()
                    .and_then(|s| s.parse::<u32>().ok()),
            );
        }
    }
    children
}

fn alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| {
        s.rsplit_once(") ")
            .is_some_and(|(_, a)| !a.starts_with('Z'))
    })
}

#[test]
fn a_kill_9_of_a_pil_run_ends_its_emulator() {
    // Issue 28, item 7: QEMU kept running (parent 1, a third of a core)
    // after `kill -9` of `quad run --pil`. It has the parent-death signal.
    // Needs qemu-system-arm and the board image (scripts/firmware-test
    // builds it and runs this test with QUADSIM_REQUIRE_PIL=1).
    let Some(image) = pil_image() else {
        return;
    };
    let long = HOVER.replace("duration = 3.0", "duration = 600.0");
    let dir = folder_with(&[("hover.toml", &long)]);
    let mut quad = std::process::Command::new(assert_cmd::cargo::cargo_bin!("quad"))
        .args([
            "run",
            "hover.toml",
            "--pil",
            "--quiet",
            "--out",
            "o",
            "--pil-image",
        ])
        .arg(&image)
        .current_dir(dir.path())
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let emulator = loop {
        if let Some(&pid) = live_children(quad.id()).first() {
            break pid;
        }
        assert!(
            started.elapsed() < std::time::Duration::from_secs(30),
            "QEMU did not start"
        );
        assert!(quad.try_wait().unwrap().is_none(), "quad ended first");
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    // Let the link come up and the run start.
    std::thread::sleep(std::time::Duration::from_millis(500));
    quad.kill().unwrap(); // SIGKILL: no handler runs
    quad.wait().unwrap();
    let killed = std::time::Instant::now();
    while alive(emulator) {
        if killed.elapsed() > std::time::Duration::from_secs(2) {
            let _ = std::process::Command::new("kill")
                .args(["-9", &emulator.to_string()])
                .status();
            panic!("QEMU (pid {emulator}) still running 2 s after quad was killed");
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// The board image, for a test that flies it under QEMU: only when
/// QUADSIM_REQUIRE_PIL is set, as scripts/firmware-test sets it right after
/// building the image (under a plain `cargo test` the checkout's image may
/// be older than the code: the test skips); then QEMU and the image must
/// be there.
fn pil_image() -> Option<std::path::PathBuf> {
    if std::env::var_os("QUADSIM_REQUIRE_PIL").is_none() {
        eprintln!(
            "skipped: run by scripts/firmware-test after it builds the board image (QUADSIM_REQUIRE_PIL=1)"
        );
        return None;
    }
    let image = workspace().join(quad_pil_host::DEFAULT_IMAGE);
    let qemu = std::process::Command::new("qemu-system-arm")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        qemu && image.is_file(),
        "QUADSIM_REQUIRE_PIL is set, but qemu-system-arm or {} is missing",
        image.display()
    );
    Some(image)
}

/// The file range of the first loadable segment with the permission bits
/// `flags` (1 execute, 2 write) and file bytes, of a 32-bit little-endian
/// ELF file: the board's code, or its data's initial values.
fn segment(elf: &[u8], flags: usize) -> std::ops::Range<usize> {
    let u16_at = |at: usize| usize::from(u16::from_le_bytes([elf[at], elf[at + 1]]));
    let u32_at = |at: usize| u32::from_le_bytes(elf[at..at + 4].try_into().unwrap()) as usize;
    let (phoff, phentsize, phnum) = (u32_at(0x1c), u16_at(0x2a), u16_at(0x2c));
    (0..phnum)
        .map(|i| phoff + i * phentsize)
        .find(|&ph| u32_at(ph) == 1 && u32_at(ph + 24) & flags == flags && u32_at(ph + 16) > 0)
        .map(|ph| u32_at(ph + 4)..u32_at(ph + 4) + u32_at(ph + 16))
        .expect("the image has such a PT_LOAD segment")
}

#[test]
fn a_pil_image_with_flipped_bytes_is_refused_with_exit_3_naming_both_build_ids() {
    // Issue 28, item 12: 200 bytes flipped in the board image flew and
    // exited 0 with other results. The board reports the linker's build id
    // of its image; the host hashes the file it launches and compares.
    let Some(image) = pil_image() else { return };
    let intact = quad_pil_host::image_ids(&image).unwrap();
    assert_eq!(
        intact.carried,
        Some(intact.computed),
        "the image as the linker wrote it hashes to its own build id (rust-lld's hash changed?)"
    );
    let dir = folder_with(&[("hover.toml", HOVER)]);
    let original = std::fs::read(&image).unwrap();
    // 200 bytes in the middle of the code; 8 in the data's initial values.
    let flipped = |range: std::ops::Range<usize>, n: usize| {
        let mut bytes = original.clone();
        let middle = range.start + range.len() / 2;
        for byte in &mut bytes[middle..middle + n] {
            *byte ^= 0x5a;
        }
        bytes
    };
    let copies = [
        ("code.elf", flipped(segment(&original, 1), 200)),
        ("data.elf", flipped(segment(&original, 2), 8)),
    ];
    for (name, bytes) in copies {
        let copy = dir.path().join(name);
        std::fs::write(&copy, bytes).unwrap();
        let ids = quad_pil_host::image_ids(&copy).unwrap();
        assert_eq!(ids.carried, intact.carried);
        assert_ne!(ids.computed, intact.computed);
        let started = std::time::Instant::now();
        let out = run_in(
            dir.path(),
            &[
                "run",
                "hover.toml",
                "--pil",
                "--pil-image",
                name,
                "--out",
                "o",
            ],
        );
        let err = stderr(&out);
        assert_eq!(code(&out), 3, "{name}: {err}");
        assert!(
            err.contains(&intact.computed.to_string()) && err.contains(&ids.computed.to_string()),
            "{name}: the message names the image's build id and the hash of the file: {err}"
        );
        assert!(err.contains("changed after linking"), "{name}: {err}");
        assert!(
            !dir.path().join("o").join("run.csv").exists(),
            "{name}: nothing flown"
        );
        assert!(
            started.elapsed() < std::time::Duration::from_secs(10),
            "{name}: refused at once"
        );
    }
    // The intact image passes the same check and flies.
    let out = run_in(
        dir.path(),
        &[
            "run",
            "hover.toml",
            "--pil",
            "--quiet",
            "--set",
            "sim.duration=0.2",
            "--set",
            "pass.landed=false",
            "--out",
            "o",
            "--pil-image",
            image.to_str().unwrap(),
        ],
    );
    assert_ne!(code(&out), 3, "{}", stderr(&out));
    assert!(dir.path().join("o").join("run.csv").is_file());
}
