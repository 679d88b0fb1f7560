//! Write times of the output files for a 10 s run logged at 1 kHz (10,000
//! rows of 49 channels): CSV and MCAP to memory, and to a file through the
//! atomic writer (which syncs the file to disk).

use std::hint::black_box;
use std::io::Cursor;

use criterion::{Criterion, criterion_group, criterion_main};
use quad_output::mcap::{Compression, McapOptions};
use quad_output::{csv, mcap};
use quad_sim::Log;
use quad_sim::channels::{CORE_COUNT, Layout, T};

/// 10,000 rows of the sliding-mode controller's layout whose values have
/// full-length decimal forms, like a real run.
fn log() -> Log {
    let mut log = Log::with_capacity(Layout::new(&quad_smc::TELEMETRY), 10_000);
    for k in 0..10_000 {
        let t = k as f64 * 1e-3;
        let mut row = [0.0; CORE_COUNT + 6];
        for (i, v) in row.iter_mut().enumerate() {
            *v = (0.37 * i as f64 + t * (1.0 + 0.1 * i as f64)).sin() * (1.0 + i as f64);
        }
        row[T] = t;
        log.push(&row);
    }
    log
}

fn bench(c: &mut Criterion) {
    let log = log();
    let mut group = c.benchmark_group("10k_rows");
    group.sample_size(20);
    group.bench_function("csv_to_memory", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(8 << 20);
            csv::write_to(&mut out, black_box(&log)).unwrap();
            out
        })
    });
    for (name, compression) in [
        ("none", Compression::None),
        ("lz4", Compression::Lz4),
        ("zstd", Compression::Zstd),
    ] {
        let options = McapOptions {
            compression,
            ..McapOptions::default()
        };
        group.bench_function(format!("mcap_{name}_to_memory"), |b| {
            b.iter(|| {
                let mut out = Cursor::new(Vec::with_capacity(32 << 20));
                mcap::write_json_to(&mut out, black_box(&log), &options).unwrap();
                out
            })
        });
    }
    let dir = tempfile::tempdir().unwrap();
    group.bench_function("csv_to_file_atomic", |b| {
        b.iter(|| csv::write(&dir.path().join("run.csv"), black_box(&log)).unwrap())
    });
    group.bench_function("mcap_to_file_atomic", |b| {
        b.iter(|| mcap::write(&dir.path().join("run.mcap"), black_box(&log)).unwrap())
    });
    group.finish();

    for (name, compression) in [
        ("none", Compression::None),
        ("lz4", Compression::Lz4),
        ("zstd", Compression::Zstd),
    ] {
        let mut out = Cursor::new(Vec::new());
        mcap::write_json_to(
            &mut out,
            &log,
            &McapOptions {
                compression,
                ..McapOptions::default()
            },
        )
        .unwrap();
        eprintln!("mcap {name}: {} bytes", out.get_ref().len());
    }
    let mut out = Vec::new();
    csv::write_to(&mut out, &log).unwrap();
    eprintln!("csv: {} bytes", out.len());
}

criterion_group!(benches, bench);
criterion_main!(benches);
