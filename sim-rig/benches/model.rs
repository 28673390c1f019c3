//! Benchmarks of the model: one 10 s ISO 8608 class D run at 1 kHz output with the road synthesis
//! included (what `sim-rig simulate --excitation road` costs, and the figure the real-time factor
//! is computed from), its two parts on their own, and one 1 ms step as the emulated bench nodes
//! call it. The class D run is also timed in on-CPU time of the benchmark thread: on the team's two
//! shared cores the wall clock also counts the time other processes held the core.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use rig_core::excitation::{BuildContext, ExcitationSpec, Signal};
use sim_rig::model::{ActuatorInput, Form, QuarterCar, RunSettings, SuspensionParams, simulate};

fn params() -> SuspensionParams {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../rig-configs/suspensions/original.toml");
    SuspensionParams::load(&path).unwrap()
}

fn road_spec() -> ExcitationSpec {
    toml::from_str("kind = \"road\"\nclass = \"D\"\nspeed_mps = 3.0\nduration_s = 10.0\nseed = 1\n")
        .unwrap()
}

fn context() -> BuildContext {
    BuildContext {
        seed: 1,
        rate_hz: 1000.0,
        base_dir: PathBuf::from("."),
    }
}

fn settings(form: Form) -> RunSettings {
    RunSettings::at_daq_rate(form, 10.0)
}

/// On-CPU time of the calling thread (Linux `/proc/thread-self/schedstat`, first field, ns).
fn thread_cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// Runs `f` `iters` times and returns the thread's CPU time for them (wall time where the kernel
/// does not report it).
fn cpu_time_of(iters: u64, mut f: impl FnMut()) -> Duration {
    let (cpu0, wall0) = (thread_cpu_time(), Instant::now());
    for _ in 0..iters {
        f();
    }
    match (cpu0, thread_cpu_time()) {
        (Some(a), Some(b)) => b - a,
        _ => wall0.elapsed(),
    }
}

fn bench(c: &mut Criterion) {
    let p = params();
    let spec = road_spec();
    let ctx = context();
    for (name, form) in [("paper", Form::Paper), ("physical", Form::Physical)] {
        c.bench_function(
            &format!("class D 10 s run at 1 kHz, {name} form, road synthesis included"),
            |b| {
                b.iter(|| {
                    let road = spec.build(&ctx).unwrap();
                    black_box(simulate(&p, &road, &settings(form)).unwrap().metrics)
                })
            },
        );
    }
    // CPU time of the same runs, and with the file's thermal model on (the oil's viscosity law
    // and the gas law evaluated at every derivative).
    let mut hot = p.clone();
    hot.thermal.as_mut().unwrap().enabled = true;
    for (name, params, form) in [
        ("paper form", &p, Form::Paper),
        ("physical form", &p, Form::Physical),
        ("physical form, thermal model on", &hot, Form::Physical),
    ] {
        c.bench_function(
            &format!("class D 10 s run at 1 kHz, {name}, road synthesis included, CPU time"),
            |b| {
                b.iter_custom(|iters| {
                    cpu_time_of(iters, || {
                        let road = spec.build(&ctx).unwrap();
                        black_box(simulate(params, &road, &settings(form)).unwrap().metrics);
                    })
                })
            },
        );
    }
    c.bench_function("class D 10 s road synthesis only", |b| {
        b.iter(|| black_box(spec.build(&ctx).unwrap()))
    });
    let road = spec.build(&ctx).unwrap();
    c.bench_function(
        "class D 10 s run at 1 kHz, paper form, integration only",
        |b| b.iter(|| black_box(simulate(&p, &road, &settings(Form::Paper)).unwrap().metrics)),
    );
    c.bench_function("QuarterCar::step, 1 ms, paper form, with sensors()", |b| {
        // The emulated servo's loop: one actuator sample in, one sensor reading out, over and
        // over the same 10 s road.
        let mut car = QuarterCar::new(&p, Form::Paper, 1e-3).unwrap();
        let sample = |t: f64| ActuatorInput {
            w_m: road.displacement_m(t),
            w_dot_mps: road.velocity_mps(t),
        };
        let mut k = 0u64;
        b.iter(|| {
            if k.is_multiple_of(10_000) {
                car.reset_at_rest(0.0, sample(0.0)).unwrap();
            }
            k += 1;
            let u = sample((k % 10_000) as f64 * 1e-3);
            car.step(1e-3, u.w_m, u.w_dot_mps).unwrap();
            black_box(car.sensors())
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
