//! `rigd report` over a campaign folder of 80 synthetic 13 s runs at 1 kHz, each with the raw bus
//! (four frames per millisecond), commands and status as a real recording has: about 91 000 JSON
//! messages per file. Measured: the whole report, on one and on two threads, and its parts (read
//! and decode one recording, the metrics of one run, the documents and plots of the campaign), to
//! show what dominates.

#[path = "../tests/support/mod.rs"]
mod support;

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use rigd::record::Recording;
use rigd::report::folder::scan;
use rigd::report::load::load_all;
use rigd::report::{ReportOptions, analysis, content, generate_with, html, markdown};
use rigd::series::run_metrics_of;
use support::report::*;

const REPEATS: u32 = 20;

/// The folder, written once and kept between benchmark runs (it takes a while).
fn campaign() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report_bench_campaign");
    let runs = synthetic_runs(REPEATS);
    let done = dir.join("complete");
    if !done.exists() {
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("plan.toml"),
            PLAN.replace("repeats = 3", "repeats = 20"),
        )
        .unwrap();
        for run in &runs {
            write_recording(
                &dir.join(run.rel_path()),
                run,
                WriteOptions {
                    bus_traffic: true,
                    gap: None,
                },
            );
        }
        std::fs::write(&done, "").unwrap();
    }
    dir
}

fn first_run(dir: &Path) -> PathBuf {
    dir.join(synthetic_runs(1)[0].rel_path())
}

fn bench_report(c: &mut Criterion) {
    let dir = campaign();
    let mut group = c.benchmark_group("report");
    group.sample_size(10);

    for threads in [1, 2] {
        group.bench_function(format!("generate, 80 runs, {threads} thread(s)"), |b| {
            b.iter(|| generate_with(&dir, &ReportOptions { threads }).unwrap())
        });
    }

    let one = first_run(&dir);
    group.bench_function("read and decode one recording (all topics)", |b| {
        b.iter(|| Recording::open(black_box(&one)).unwrap())
    });
    // The same run without the raw bus, commands and status: what a reader that decoded only
    // /sensors would cost.
    let sensors_only = dir.join("sensors-only.mcap");
    if !sensors_only.exists() {
        let options = WriteOptions::SENSORS_ONLY;
        write_recording(&sensors_only, &synthetic_runs(1)[0], options);
    }
    group.bench_function("read and decode one recording (sensors only)", |b| {
        b.iter(|| Recording::open(black_box(&sensors_only)).unwrap())
    });
    let bytes = std::fs::read(&one).unwrap();
    group.bench_function("sha256 of one recording", |b| {
        b.iter(|| rigd::report::load::sha256_hex(black_box(&bytes)))
    });
    let recording = Recording::open(&one).unwrap();
    group.bench_function("metrics of one run (series + run_metrics)", |b| {
        b.iter(|| run_metrics_of(&recording.sensors, &recording.metadata).unwrap())
    });

    let listing = scan(&dir).unwrap();
    let loaded = load_all(&listing.files, 2);
    let inputs = analysis::Inputs {
        folder_name: "bench".into(),
        plan: listing.plan.as_deref().map(rigd::report::plan::parse),
        journal: None,
        loaded,
        notes: Vec::new(),
        plan_sha256: listing.plan_sha256.clone(),
        inputs: listing.inputs.clone(),
    };
    group.bench_function("analysis, documents and plots of 80 runs", |b| {
        b.iter(|| {
            let report = analysis::analyse(inputs.clone());
            let doc = content::build(&report);
            (markdown::render(&doc), html::render("bench", &doc))
        })
    });
    group.finish();
}

criterion_group!(benches, bench_report);
criterion_main!(benches);
