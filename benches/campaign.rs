//! Wall time of the paper's full protocol (2 variants x 2 excitations x 20 repeats, 10 s runs,
//! 60 s rests: 80 runs, about 1.6 h of bench time) on the simulated bench in virtual time, and
//! where it goes: inside the runs (the run engine with sim-rig's bench, recording included)
//! versus the campaign's own work (journal fsyncs, checksums, moving files, plan and folder).
//!
//! `cargo bench --bench campaign` (each sample is a whole campaign: expect minutes).

#[path = "../tests/support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use rigd::campaign::bench::{BenchChoice, BenchExecutor};
use rigd::campaign::hooks::CrashHooks;
use rigd::campaign::{
    CampaignRunner, ClockKind, ConfirmMode, ConfirmedBy, Outcome, RunAttempt, RunExecutor,
    RunFailed, RunState, RunSuccess, StopRequest, start,
};
use tokio::sync::watch;

/// Wraps an executor and adds up the wall time spent inside its runs.
struct Timed<E> {
    inner: E,
    in_runs: Mutex<Duration>,
}

impl<E: RunExecutor> RunExecutor for Timed<E> {
    async fn execute(
        &self,
        job: &RunAttempt,
        stop: watch::Receiver<StopRequest>,
        state: watch::Sender<RunState>,
    ) -> Result<RunSuccess, RunFailed> {
        let t0 = Instant::now();
        let result = self.inner.execute(job, stop, state).await;
        *self.in_runs.lock().unwrap() += t0.elapsed();
        result
    }
}

fn plan() -> PathBuf {
    support::rig_configs().join("campaigns/paper-protocol.toml")
}

/// One whole campaign in virtual time; returns (total, inside the runs, recordings' bytes).
fn campaign(out: &Path) -> (Duration, Duration, u64) {
    let _ = std::fs::remove_dir_all(out);
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .start_paused(true)
        .build()
        .unwrap();
    let t0 = Instant::now();
    let (in_runs, dir) = runtime.block_on(async {
        let session = start(
            &plan(),
            out,
            ClockKind::Virtual,
            Some("simulated"),
            CrashHooks::default(),
        )
        .unwrap();
        let bench = BenchChoice::Simulated { virtual_time: true };
        let executor = Timed {
            inner: BenchExecutor::new(session.plan.clone(), &bench),
            in_runs: Mutex::new(Duration::ZERO),
        };
        let dir = session.dir.clone();
        let (_control, link) = session.control();
        let (runner, resumption) = CampaignRunner::from_session(
            session,
            ConfirmMode::Skip(ConfirmedBy::YesFlag),
            &executor,
            link,
        );
        let outcome = runner.run(resumption).await.unwrap();
        assert_eq!(
            outcome,
            Outcome::Completed {
                completed: 80,
                skipped: 0
            }
        );
        (*executor.in_runs.lock().unwrap(), dir)
    });
    let total = t0.elapsed();
    (total, in_runs, dir_bytes(&dir.join("runs")))
}

fn dir_bytes(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .map(|e| {
                    let path = e.unwrap().path();
                    if path.is_dir() {
                        dir_bytes(&path)
                    } else {
                        path.metadata().map_or(0, |m| m.len())
                    }
                })
                .sum()
        })
        .unwrap_or(0)
}

fn bench(c: &mut Criterion) {
    let out = support::scratch("campaign");
    let mut group = c.benchmark_group("campaign");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(1));
    group.measurement_time(Duration::from_secs(1));
    let mut breakdown = Vec::new();
    group.bench_function("paper_protocol_80_runs_virtual_time", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let (t, in_runs, bytes) = campaign(&out);
                breakdown.push((t, in_runs, bytes));
                total += t;
            }
            total
        })
    });
    group.finish();
    let n = breakdown.len() as f64;
    let mean =
        |f: &dyn Fn(&(Duration, Duration, u64)) -> f64| breakdown.iter().map(f).sum::<f64>() / n;
    let total_s = mean(&|b| b.0.as_secs_f64());
    let runs_s = mean(&|b| b.1.as_secs_f64());
    let mb = mean(&|b| b.2 as f64) / 1e6;
    eprintln!(
        "campaign: {n} campaigns, mean {total_s:.2} s wall each: {runs_s:.2} s ({:.1} %) inside the 80 runs \
         ({:.0} ms per run), {:.2} s campaign work (journal, checksums of {mb:.0} MB of recordings, plan, folder)",
        100.0 * runs_s / total_s,
        1000.0 * runs_s / 80.0,
        total_s - runs_s,
    );
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(benches, bench);
criterion_main!(benches);
