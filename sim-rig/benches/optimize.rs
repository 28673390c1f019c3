//! Model evaluations per second of the suspension design problem (`sim-rig optimize`, issue 14):
//! one evaluation is one 10 s ISO 8608 class D run at 1 kHz output of a design (the
//! paper-protocol plan's road, already synthesised: the problem builds it once), plus the
//! equilibrium and constraint checks. A batch of designs is evaluated as the optimizers do
//! (`rig_optim::problem::evaluate_all`, in parallel on the rayon pool), on a pool of one thread
//! and on a pool of every core, in both model forms.
//!
//! The designs are drawn uniformly from Table 3's box (the optimizers' initial population), but only
//! those whose run completes are kept (checked before timing), so every evaluation is a whole
//! run: a design refused before its run (no equilibrium, an unbuildable strut) costs microseconds
//! and would inflate the figure. Criterion's throughput is in evaluations (elements) per second.
//!
//! On the team's two shared cores the wall clock counts the time other processes held a core, so
//! the pool of one is also timed in the process's CPU time (`/proc/self/stat`, user plus system,
//! every thread): evaluations per CPU-second, what one idle core gives whatever the load.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rig_optim::Problem;
use rig_optim::problem::evaluate_all;
use sim_rig::model::{Form, QuarterCar, RunSettings, SuspensionParams};
use sim_rig::optimize::{Design, SuspensionProblem, paper_protocol_road};

/// Designs per batch: a multiple of the usual core counts, so both pools end level.
const BATCH: usize = 24;

fn problem(form: Form) -> SuspensionProblem {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../rig-configs/suspensions/original.toml");
    let base = SuspensionParams::load(&path).unwrap();
    let settings = RunSettings {
        form,
        duration_s: 10.0,
        rate_hz: 1000.0,
        max_step_s: QuarterCar::DEFAULT_MAX_STEP_S,
    };
    SuspensionProblem::new(base, paper_protocol_road(), 8608, settings).unwrap()
}

/// `BATCH` designs from Table 3's box whose run completes on `problem`.
fn designs(problem: &SuspensionProblem) -> Vec<Vec<f64>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
    let mut kept = Vec::with_capacity(BATCH);
    while kept.len() < BATCH {
        let x: Vec<f64> = Design::TABLE3_BOUNDS
            .iter()
            .map(|b| b.lower + b.width() * rng.random::<f64>())
            .collect();
        if !problem.assess(&Design::from_vector(&x)).metrics.is_empty() {
            kept.push(x);
        }
    }
    kept
}

/// User plus system CPU time of the whole process (`/proc/self/stat` fields 14 and 15, in clock
/// ticks of 10 ms: coarse, so it is summed over a whole batch of iterations).
fn process_cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name, which is in parentheses and may contain spaces.
    let rest = &text[text.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: u64 = fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?;
    // USER_HZ is 100 on every Linux architecture the team builds for.
    Some(Duration::from_millis(ticks * 10))
}

fn benches(c: &mut Criterion) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    for (name, form) in [("paper", Form::Paper), ("physical", Form::Physical)] {
        let p = problem(form);
        let points = designs(&p);
        assert_eq!(p.objective_count(), 3);
        let mut group = c.benchmark_group(format!(
            "suspension problem, {name} form, {BATCH} designs, one 10 s class D run each"
        ));
        group.throughput(Throughput::Elements(BATCH as u64));
        group.sample_size(10);
        for threads in [1, cores] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            group.bench_function(format!("rayon pool of {threads}"), |b| {
                b.iter(|| pool.install(|| evaluate_all(&p, black_box(&points), true)))
            });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        group.bench_function("rayon pool of 1, process CPU time", |b| {
            b.iter_custom(|iters| {
                let (cpu0, wall0) = (process_cpu_time(), Instant::now());
                for _ in 0..iters {
                    pool.install(|| black_box(evaluate_all(&p, black_box(&points), true)));
                }
                match (cpu0, process_cpu_time()) {
                    (Some(a), Some(b)) => b - a,
                    _ => wall0.elapsed(),
                }
            })
        });
        group.finish();
    }
}

criterion_group!(optimize, benches);
criterion_main!(optimize);
