//! Wall time of one 10 s step run in virtual time (paused tokio clock) against sim-rig's emulated
//! bench on a virtual bus, recorded inline to MCAP: the cost a campaign pays per run, besides
//! its rests (which cost nothing in virtual time). The run is 17.5 s of virtual time in all
//! (preflight, enable, pre-roll, the 10 s excitation, post-roll, the ramp home, disable).

#[path = "../tests/support/mod.rs"]
mod support;

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use support::run::*;
use support::scratch;

fn one_run(dir: &std::path::Path, i: u64) {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .start_paused(true)
        .build()
        .unwrap();
    runtime.block_on(async {
        let request = request(dir, &format!("step-{i}"), step_spec());
        let run = run_sim(request, Default::default()).await;
        let summary = run.result.expect("the run completes");
        assert_eq!(summary.acquisition.gap_samples, 0);
        // About 8 MB a run: do not fill the disk with a benchmark's iterations.
        if let Some(p) = summary.out_path {
            let _ = std::fs::remove_file(p);
        }
    });
}

fn bench_run(c: &mut Criterion) {
    let dir = scratch("bench-run");
    let mut i = 0;
    let mut group = c.benchmark_group("run");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("step 10 s, virtual time, inline recording", |b| {
        b.iter(|| {
            i += 1;
            one_run(&dir, i);
        })
    });
    group.finish();
}

criterion_group!(benches, bench_run);
criterion_main!(benches);
