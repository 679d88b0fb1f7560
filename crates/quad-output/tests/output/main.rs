//! The output files of a run, written side by side into one folder through
//! the public API, read back as written; a failed rewrite keeps them.
//!
//! The MCAP file is also left at `$CARGO_TARGET_TMPDIR/quadsim-output.mcap`
//! for `scripts/check_mcap.py` (the Python schema check).

mod reference;

use std::fs;
use std::path::Path;

use quad_output::summary::{self, Summary, TerminationRecord};
use quad_output::{OutputError, csv, mcap};
use quad_sim::channels::{CORE_COUNT, Layout, STATUS, T, U1, X, X_REF, YAW, YAW_REF, Z, Z_REF};
use quad_sim::metrics::{self, MetricsConfig};
use quad_sim::{Log, Termination};

/// 3 s at 1 kHz: a climb to 1 m (first-order, τ = 0.2 s), a yaw turn through
/// ±π, and a step of x at 1.5 s.
fn flight() -> Log {
    let mut log = Log::with_capacity(Layout::new(&quad_smc::TELEMETRY), 3001);
    for k in 0..=3000 {
        let t = k as f64 * 1e-3;
        let mut row = [0.0; CORE_COUNT + 6];
        row[T] = t;
        row[Z_REF] = 1.0;
        // From 1 mm up, hovering: airborne throughout.
        row[Z] = 1.0 - 0.999 * (-t / 0.2).exp();
        row[quad_sim::channels::PHASE] = 2.0;
        row[X_REF] = if t >= 1.5 { 0.5 } else { 0.0 };
        row[X] = if t >= 1.5 {
            0.5 * (1.0 - (-(t - 1.5) / 0.1).exp())
        } else {
            0.0
        };
        row[YAW_REF] = std::f64::consts::PI;
        row[YAW] = metrics::wrap_angle(2.0 + t);
        row[U1] = 6.4 + 0.1 * (50.0 * t).sin();
        row[STATUS] = if k % 10 == 0 { 1.0 } else { 0.0 };
        log.push(&row);
    }
    log
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn run_outputs_are_written_side_by_side_and_read_back() {
    let log = flight();
    let dir = tempfile::tempdir().unwrap();
    let (csv_path, mcap_path, json_path) = (
        dir.path().join("run.csv"),
        dir.path().join("run.mcap"),
        dir.path().join("summary.json"),
    );

    let metrics = metrics::compute(
        &log,
        &MetricsConfig {
            saturated_mask: 1,
            ..MetricsConfig::default()
        },
    )
    .unwrap();
    let z = metrics.axes.z.step.as_ref().unwrap();
    assert!((z.rise_time.unwrap() - 0.2 * 9f64.ln()).abs() < 1e-4);
    let x = metrics.axes.x.step.as_ref().unwrap();
    assert_eq!(x.t_step, 1.5);
    assert!((metrics.saturated_fraction.unwrap() - 0.1).abs() < 1e-3);

    csv::write(&csv_path, &log).unwrap();
    mcap::write(&mcap_path, &log).unwrap();
    let s = Summary::new(
        "climb",
        7,
        TerminationRecord::new(&Termination::Completed, 3.0),
        metrics,
    );
    summary::write(&json_path, &s).unwrap();
    assert_eq!(names(dir.path()), ["run.csv", "run.mcap", "summary.json"]);

    let text = fs::read_to_string(&csv_path).unwrap();
    assert_eq!(text.lines().count(), 1 + log.len());
    assert!(text.starts_with("t,x,y,z,"));

    let bytes = fs::read(&mcap_path).unwrap();
    let mut states = 0;
    for message in ::mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        if message.channel.topic == mcap::topics::STATE {
            // The default encoding: protobuf, `z` a double field of the schema.
            use prost::Message;
            let schema = message.channel.schema.as_ref().unwrap();
            let set = prost_types::FileDescriptorSet::decode(&schema.data[..]).unwrap();
            let field = set.file[0].message_type[0]
                .field
                .iter()
                .find(|f| f.name() == "z")
                .unwrap()
                .number() as u64;
            let mut data = &message.data[..];
            let mut z = 0.0;
            while !data.is_empty() {
                let tag = prost::encoding::decode_varint(&mut data).unwrap();
                let (v, rest) = data.split_at(8);
                if tag >> 3 == field {
                    z = f64::from_le_bytes(v.try_into().unwrap());
                }
                data = rest;
            }
            assert_eq!(z, log.row(states).unwrap()[Z]);
            states += 1;
        }
    }
    assert_eq!(states, log.len());

    let mut back = summary::read_from(fs::File::open(&json_path).unwrap()).unwrap();
    // The sweep's position_max_error is not in the file.
    assert!(back.metrics.position_max_error.is_nan());
    back.metrics.position_max_error = s.metrics.position_max_error;
    assert_eq!(back, s);

    fs::copy(
        &mcap_path,
        Path::new(env!("CARGO_TARGET_TMPDIR")).join("quadsim-output.mcap"),
    )
    .unwrap();
}

#[test]
fn a_failed_rewrite_keeps_the_previous_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    csv::write(&path, &flight()).unwrap();
    let before = fs::read(&path).unwrap();
    let err = quad_output::atomic::write_atomically(&path, |w| {
        csv::write_to(&mut *w, &flight()).map_err(|e| OutputError::Io {
            path: path.clone(),
            source: e,
        })?;
        Err::<(), _>(OutputError::Io {
            path: path.clone(),
            source: std::io::Error::other("disk full"),
        })
    })
    .unwrap_err();
    assert!(
        err.to_string().contains("run.csv") && err.to_string().contains("disk full"),
        "{err}"
    );
    assert_eq!(fs::read(&path).unwrap(), before);
    assert_eq!(names(dir.path()), ["run.csv"]);
}

#[test]
fn yaw_tracking_error_wraps() {
    let m = metrics::compute(&flight(), &MetricsConfig::default()).unwrap();
    // yaw runs 2 → 5 rad (wrapped), the reference is π: |error| ≤ 2 rad, not 2π - 2.
    let max = m.axes.yaw.max_abs_error.unwrap();
    assert!(max <= std::f64::consts::PI - 1.0 + 1e-9, "{max}");
}
