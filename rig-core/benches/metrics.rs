//! Cost of the metrics of one run: 10 s at 1 kHz after a 1 s pre-roll, all four channels, the
//! Wk weighting included; plus a step run, the PSD of a channel and a 20-repeat summary.

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rig_core::metrics::{
    BestRunCriterion, RunParams, RunSeries, StaticReference, StepSpec, TimeWindow, run_metrics,
    summarize_variant, welch_psd,
};

const FS_HZ: f64 = 1000.0;

/// A road-like run: a few incommensurate sines per channel on static offsets, zero before 1 s.
fn road_series() -> RunSeries {
    let n = 11_000;
    let signal = |i: usize, parts: &[(f64, f64)]| {
        let t = i as f64 / FS_HZ;
        if t < 1.0 {
            return 0.0;
        }
        parts
            .iter()
            .map(|&(a, f)| a * (2.0 * PI * f * t + f).sin())
            .sum::<f64>()
    };
    RunSeries {
        sample_rate_hz: FS_HZ,
        t0_s: 0.0,
        sprung_displacement_m: (0..n)
            .map(|i| 0.3 + signal(i, &[(0.01, 1.3), (0.004, 2.9)]))
            .collect(),
        body_acceleration_mps2: (0..n)
            .map(|i| 0.1 + signal(i, &[(0.8, 1.3), (0.5, 4.7), (0.2, 11.0)]))
            .collect(),
        suspension_deflection_m: (0..n)
            .map(|i| 0.2 + signal(i, &[(0.015, 1.3), (0.01, 4.7)]))
            .collect(),
        tire_deflection_m: (0..n)
            .map(|i| 0.031 + signal(i, &[(0.004, 4.7), (0.003, 11.0)]))
            .collect(),
    }
}

fn params(step: Option<StepSpec>) -> RunParams {
    RunParams {
        window: TimeWindow {
            start_s: 1.0,
            end_s: 11.0,
        },
        reference: StaticReference::PreRoll { duration_s: 1.0 },
        tire_stiffness_n_per_m: 650e3,
        static_tire_load_n: 20e3,
        step,
    }
}

fn bench(c: &mut Criterion) {
    let road = road_series();
    c.bench_function("run_metrics road 10 s at 1 kHz", |b| {
        b.iter(|| run_metrics(black_box(&road), black_box(&params(None))).unwrap())
    });

    let mut step = road_series();
    for (i, x) in step.sprung_displacement_m.iter_mut().enumerate() {
        let t = i as f64 / FS_HZ - 1.0;
        if t >= 0.0 {
            *x += 0.05 * (1.0 - (-3.0 * t).exp() * (9.0 * t).cos());
        }
    }
    c.bench_function("run_metrics step 10 s at 1 kHz", |b| {
        b.iter(|| {
            run_metrics(
                black_box(&step),
                black_box(&params(Some(StepSpec::at(1.0)))),
            )
            .unwrap()
        })
    });

    c.bench_function("welch_psd 10 s at 1 kHz, 1024-sample segments", |b| {
        b.iter(|| welch_psd(black_box(&road.body_acceleration_mps2[1000..]), FS_HZ, 1024).unwrap())
    });

    let runs: Vec<_> = (0..20)
        .map(|_| run_metrics(&step, &params(Some(StepSpec::at(1.0)))).unwrap())
        .collect();
    c.bench_function("summarize_variant over 20 runs", |b| {
        b.iter(|| summarize_variant(black_box(&runs), BestRunCriterion::DEFAULT).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
