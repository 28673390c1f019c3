//! The daemon's start-up look at its state directory (issue 15, finding 6): what `rigd serve`
//! waits for before its first `STATUS=` line and `READY=1`, and each `GET /status` after a
//! campaign folder changed. With N finished campaigns in `<state-dir>/campaigns/`:
//! - `scan`: a fresh [`Scanner`] (a daemon just started) finding the campaign to offer: a finished
//!   campaign costs a journal read;
//! - `inspect_each`: what the scan did before, [`inspect`] on every folder, which checksums every
//!   recording (and grows with them).
//!
//! The campaigns are copies of one small finished campaign (2 variants x 1 step x 2 repeats, 1 s
//! runs: 4 recordings) made by `rigd campaign run --sim`; real ones (80 runs of 10 s) make the
//! second far slower, the first not.
//!
//! `cargo bench --bench service`

#[path = "../tests/support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rigd::campaign::{Inspection, inspect};
use rigd::service::campaigns::scan::Scanner;

/// One finished campaign under `out/campaigns/`, made by the `rigd` binary.
fn finished_campaign(out: &Path) -> PathBuf {
    std::fs::create_dir_all(out).unwrap();
    let plan = support::campaign::plan("bench")
        .settings(
            "repeats = 2\nrest_s = 2.0\nexcitation_s = 1.0\nconfirm = false\nseed = 7\n",
        )
        .excitations(
            "[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nstart_s = 0.2\nrise_time_s = 0.1\n",
        )
        .write(out.join("bench.toml"));
    let campaigns = out.join("campaigns");
    let (code, _, err) = support::process::rigd_output(&[
        "campaign",
        "run",
        plan.to_str().unwrap(),
        "--sim",
        "--yes",
        "--no-report",
        "--out",
        campaigns.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    support::campaign::the_campaign(out)
}

/// `n` copies of `campaign` in a fresh `root`.
fn state_dir(root: &Path, campaign: &Path, n: usize) -> PathBuf {
    let _ = std::fs::remove_dir_all(root);
    for k in 0..n {
        copy_dir(campaign, &root.join(format!("bench-{k:03}")));
    }
    root.to_path_buf()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

fn bench(c: &mut Criterion) {
    let scratch = support::scratch("bench-service");
    let campaign = finished_campaign(&scratch.join("one"));
    let no_veto = |_: &Inspection| None;
    let mut group = c.benchmark_group("start_up_scan");
    group.sample_size(10);
    for n in [10, 30] {
        let root = state_dir(&scratch.join(format!("state-{n}")), &campaign, n);
        group.bench_with_input(BenchmarkId::new("scan", n), &root, |b, root| {
            b.iter(|| {
                let found = Scanner::default().find(root, &no_veto).unwrap();
                assert!(found.is_none());
            })
        });
        group.bench_with_input(BenchmarkId::new("inspect_each", n), &root, |b, root| {
            b.iter(|| {
                for entry in std::fs::read_dir(root).unwrap() {
                    let i = inspect(&entry.unwrap().path()).unwrap();
                    assert!(i.resumption.pending.is_empty());
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
