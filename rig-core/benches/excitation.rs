//! Excitation costs: synthesising the paper's 10 s class D road (3 m/s) and sampling it at the
//! 1 kHz control rate, against point-by-point harmonic superposition; evaluating a built
//! excitation per call (the road, a step, and that road as a 10 s drive file at 1 kHz, whose
//! interpolant is searched for the interval at every call); the feasibility check.
//!
//! `cargo bench -p rig-core --bench excitation`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rig_core::excitation::*;
use std::hint::black_box;
use std::path::PathBuf;

const RATE_HZ: f64 = 1000.0;
const SAMPLES: u64 = 10_001; // 10 s at 1 kHz, both ends

fn class_d() -> RoadSpec {
    RoadSpec::new(RoadClass::D, 3.0, 10.0)
}

/// The naive way, for scale: 1000 harmonics over the ISO band summed at every 1 kHz sample.
fn superposition(seed: u64) -> Vec<f64> {
    let (n1, n2, harmonics) = (0.011, 2.83, 1000);
    let dn = (n2 - n1) / harmonics as f64;
    let mut state = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let parts: Vec<(f64, f64, f64)> = (0..harmonics)
        .map(|i| {
            let n = n1 + (i as f64 + 0.5) * dn;
            let amplitude = (2.0 * iso8608::gd_m3(RoadClass::D.gd_n0_m3(), n) * dn).sqrt();
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            let phase = (state >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::TAU;
            (amplitude, std::f64::consts::TAU * n * 3.0, phase)
        })
        .collect();
    (0..SAMPLES)
        .map(|k| {
            let t = k as f64 / RATE_HZ;
            parts.iter().map(|(a, w, p)| a * (w * t + p).cos()).sum()
        })
        .collect()
}

fn road(c: &mut Criterion) {
    let mut g = c.benchmark_group("road class D 10 s at 1 kHz");
    g.throughput(Throughput::Elements(SAMPLES));
    g.bench_function("synthesise (3 inverse FFTs)", |b| {
        let mut seed = 0;
        b.iter(|| {
            seed += 1;
            black_box(class_d().build(seed).unwrap())
        })
    });
    g.bench_function("synthesise + sample x, v, a at 1 kHz", |b| {
        let mut seed = 0;
        b.iter(|| {
            seed += 1;
            black_box(sample(&class_d().build(seed).unwrap(), RATE_HZ))
        })
    });
    g.sample_size(10);
    g.bench_function("point-by-point superposition, 1000 harmonics", |b| {
        b.iter(|| black_box(superposition(black_box(1))))
    });
    g.finish();
}

fn evaluate(c: &mut Criterion) {
    let ctx = BuildContext {
        seed: 1,
        rate_hz: RATE_HZ,
        base_dir: PathBuf::from("."),
    };
    let mut road = class_d();
    road.fade_in_s = 0.5;
    road.fade_out_s = 0.5;
    let road = ExcitationSpec::Road(road).build(&ctx).unwrap();
    let step = ExcitationSpec::Step(StepSpec::new(0.05))
        .build(&ctx)
        .unwrap();
    let samples = sample(&road, RATE_HZ);
    let drive = DriveSamples {
        t_s: samples.t_s.clone(),
        displacement_m: samples.displacement_m.clone(),
        line: (1..=samples.len()).collect(),
    };
    let replay = Replay::resample(&drive, RATE_HZ, PathBuf::from("road.csv")).unwrap();
    let mut g = c.benchmark_group("evaluate one excitation call");
    g.throughput(Throughput::Elements(1));
    // Times stepping through the signal without a division or fmod in the loop.
    let mut t = 0.0;
    let mut next = move || {
        t += 0.000_731;
        if t > 10.0 {
            t -= 10.0;
        }
        t
    };
    g.bench_function("road displacement_m", |b| {
        b.iter(|| black_box(road.displacement_m(black_box(next()))))
    });
    g.bench_function("road kinematics (x, v, a)", |b| {
        b.iter(|| black_box(road.kinematics(black_box(next()))))
    });
    g.bench_function("step displacement_m", |b| {
        b.iter(|| black_box(step.displacement_m(black_box(next()))))
    });
    g.bench_function("replay (10001 samples) displacement_m", |b| {
        b.iter(|| black_box(replay.displacement_m(black_box(next()))))
    });
    g.bench_function("replay (10001 samples) kinematics (x, v, a)", |b| {
        b.iter(|| black_box(replay.kinematics(black_box(next()))))
    });
    g.finish();

    let limits = ActuatorLimits {
        stroke_mm: 600.0,
        home_mm: 300.0,
        max_velocity_mps: 1.0,
        max_acceleration_mps2: 100.0,
    };
    c.bench_function(
        "feasibility check, 10 s road at 1 kHz (x4 oversampled)",
        |b| b.iter(|| black_box(check_feasibility(&road, &limits, RATE_HZ).unwrap())),
    );
    c.bench_function(
        "feasibility check, the road as a drive file (x4 oversampled)",
        |b| b.iter(|| black_box(check_feasibility(&replay, &limits, RATE_HZ).unwrap())),
    );
}

criterion_group!(benches, road, evaluate);
criterion_main!(benches);
