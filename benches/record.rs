//! Recording throughput: raw CAN frame messages and sensor samples per second into MCAP with zstd
//! (1 s chunks, fsync per chunk, as a run writes them), the same through the writer thread's
//! queue, and reading a 10 s run back.

#[path = "../tests/support/mod.rs"]
mod support;

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rig_core::sample::PerSensor;
use rigd::record::*;
use support::record::{T0_NS, meta};

/// The i-th frame of a bus carrying 4000 frames/s: four ids, 8 changing bytes.
fn frame(i: u64) -> (u64, CanFrameMsg) {
    let t_ns = i * 250_000;
    let b = i.to_le_bytes();
    (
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

fn sample(n: u64) -> (u64, SensorSample) {
    let t_s = n as f64 * 1e-3;
    let x = (2.0 * std::f64::consts::PI * 1.5 * t_s).sin();
    (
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

fn bench_write(c: &mut Criterion) {
    let dir = support::scratch("record-bench");
    let mut group = c.benchmark_group("record");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));

    const FRAMES: u64 = 40_000; // 10 s of a bus at 4000 frames/s
    group.throughput(Throughput::Elements(FRAMES));
    group.bench_function("can_frames_zstd", |b| {
        b.iter(|| {
            let path = dir.join("frames.mcap");
            let _ = std::fs::remove_file(&path);
            let mut rec = RunRecorder::create(&path, &meta()).unwrap();
            for i in 0..FRAMES {
                let (t, f) = frame(i);
                rec.write_frame(t, &f).unwrap();
            }
            black_box(rec.finish().unwrap());
        })
    });

    // The same without the fsync per chunk: the CPU cost alone.
    group.bench_function("can_frames_zstd_no_fsync", |b| {
        let options = RecorderOptions {
            fsync_chunks: false,
            ..RecorderOptions::default()
        };
        b.iter(|| {
            let path = dir.join("frames-nofsync.mcap");
            let _ = std::fs::remove_file(&path);
            let mut rec = RunRecorder::create_with(&path, &meta(), &options).unwrap();
            for i in 0..FRAMES {
                let (t, f) = frame(i);
                rec.write_frame(t, &f).unwrap();
            }
            black_box(rec.finish().unwrap());
        })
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
                let (t, f) = frame(i);
                // A full queue here means the writer cannot keep up: the figure would lie.
                assert!(handle.record(RecordItem::Frame(t, f)), "dropped at {i}");
            }
            black_box(rt.block_on(handle.finish()).unwrap());
        })
    });

    const SAMPLES: u64 = 10_000; // 10 s at 1 kHz
    group.throughput(Throughput::Elements(SAMPLES));
    group.bench_function("sensor_samples_zstd", |b| {
        b.iter(|| {
            let path = dir.join("sensors.mcap");
            let _ = std::fs::remove_file(&path);
            let mut rec = RunRecorder::create(&path, &meta()).unwrap();
            for n in 0..SAMPLES {
                let (t, s) = sample(n);
                rec.write_sensor(t, &s).unwrap();
            }
            black_box(rec.finish().unwrap());
        })
    });
    group.finish();

    // A 10 s run as the run engine writes it, read back as the report will.
    let path = dir.join("run.mcap");
    let _ = std::fs::remove_file(&path);
    let mut rec = RunRecorder::create(&path, &meta()).unwrap();
    for n in 0..SAMPLES {
        for k in 0..4 {
            let (t, f) = frame(4 * n + k);
            rec.write_frame(t, &f).unwrap();
        }
        let (t, s) = sample(n);
        rec.write_sensor(t, &s).unwrap();
    }
    rec.finish().unwrap();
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
