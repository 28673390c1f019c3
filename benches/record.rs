//! Recording throughput: raw CAN frame messages and sensor samples per second into MCAP with zstd
//! (1 s chunks, fsync per chunk, as a run writes them), the same through the writer thread's
//! queue, and reading a 10 s run back.

#[path = "../tests/support/mod.rs"]
mod support;

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rig_core::sample::PerSensor;
use rigd::record::*;
use support::record::{T0_NS, meta};

/// The i-th frame of a bus carrying 4000 frames/s: four ids, 8 changing bytes.
fn frame(i: u64) -> RecordItem {
    let t_ns = i * 250_000;
    let b = i.to_le_bytes();
    RecordItem::Frame(
        T0_NS + t_ns,
        CanFrameMsg {
            t_s: t_ns as f64 * 1e-9,
            id: 0x100 + (i % 4) as u32,
            extended: false,
            error: false,
            dlc: 8,
            data: CanData::from_slice(&[b[0], b[1], b[2], 0x5A, b[0] ^ 0xFF, 0, 0x10, b[1]])
                .unwrap(),
            direction: Direction::Rx,
        },
    )
}

/// The n-th sample of a 1 kHz run.
fn sample(n: u64) -> RecordItem {
    let t_s = n as f64 * 1e-3;
    let x = (2.0 * std::f64::consts::PI * 1.5 * t_s).sin();
    RecordItem::Sensor(
        T0_NS + n * 1_000_000,
        SensorSample {
            counter: n,
            t_s,
            values: PerSensor([
                Some(0.02 * x),
                Some(-1.77 * x),
                Some(0.005 * x),
                Some(0.001 * x),
            ]),
        },
    )
}

/// Records `items` into a fresh file at `path` with `options` and finishes it.
fn record(
    path: &Path,
    options: &RecorderOptions,
    items: impl Iterator<Item = RecordItem>,
) -> PathBuf {
    let _ = std::fs::remove_file(path);
    let mut rec = RunRecorder::create_with(path, &meta(), options).unwrap();
    for item in items {
        item.write_to(&mut rec).unwrap();
    }
    rec.finish().unwrap()
}

fn bench_write(c: &mut Criterion) {
    let dir = support::scratch("record-bench");
    let mut group = c.benchmark_group("record");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));

    const FRAMES: u64 = 40_000; // 10 s of a bus at 4000 frames/s
    group.throughput(Throughput::Elements(FRAMES));
    let fsync = RecorderOptions::default();
    group.bench_function("can_frames_zstd", |b| {
        let path = dir.join("frames.mcap");
        b.iter(|| black_box(record(&path, &fsync, (0..FRAMES).map(frame))))
    });

    // The same without the fsync per chunk: the CPU cost alone.
    group.bench_function("can_frames_zstd_no_fsync", |b| {
        let no_fsync = RecorderOptions {
            fsync_chunks: false,
            ..RecorderOptions::default()
        };
        let path = dir.join("frames-nofsync.mcap");
        b.iter(|| black_box(record(&path, &no_fsync, (0..FRAMES).map(frame))))
    });

    group.bench_function("can_frames_zstd_via_writer_thread", |b| {
        let rt = tokio::runtime::Builder::new_current_thread()
            .build()
            .unwrap();
        b.iter(|| {
            let path = dir.join("frames-thread.mcap");
            let _ = std::fs::remove_file(&path);
            let rec = RunRecorder::create(&path, &meta()).unwrap();
            let handle = RecorderHandle::spawn(rec, 65_536).unwrap();
            for i in 0..FRAMES {
                // A full queue here means the writer cannot keep up: the figure would lie.
                assert!(handle.record(frame(i)), "dropped at {i}");
            }
            black_box(rt.block_on(handle.finish()).unwrap());
        })
    });

    const SAMPLES: u64 = 10_000; // 10 s at 1 kHz
    group.throughput(Throughput::Elements(SAMPLES));
    group.bench_function("sensor_samples_zstd", |b| {
        let path = dir.join("sensors.mcap");
        b.iter(|| black_box(record(&path, &fsync, (0..SAMPLES).map(sample))))
    });
    group.finish();

    // A 10 s run as the run engine writes it (four frames, then the sample, each millisecond),
    // read back as the report will.
    let run_items = (0..SAMPLES).flat_map(|n| (4 * n..4 * n + 4).map(frame).chain([sample(n)]));
    let path = record(&dir.join("run.mcap"), &fsync, run_items);
    let mut group = c.benchmark_group("read");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    group.throughput(Throughput::Elements(5 * SAMPLES));
    group.bench_function("run_10s", |b| {
        b.iter(|| black_box(Recording::open(&path).unwrap()))
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench_write);
criterion_main!(benches);
