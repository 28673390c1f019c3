//! Test support for the run engine's integration tests: a run against sim-rig's emulated bench
//! in-process on a virtual bus (under paused time in the tests that want it), and the specs and
//! paths they share.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use rig_core::config::Rig;
use rig_core::excitation::ExcitationSpec;
use rigd::run::sim::{SimRun, run_with_sim};
use rigd::run::{RunCancel, RunProgress, RunRequest};
use sim_rig::bench::{BenchOptions, Fault, FaultKind, FaultPlan};
use tokio::sync::watch;

pub const RIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/rig-configs/3wpg-3000.toml");
pub const ORIGINAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/rig-configs/suspensions/original.toml"
);

/// A fresh directory for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn step_spec() -> ExcitationSpec {
    rigd::cli::run::builtin_excitation("step").unwrap()
}

pub fn road_spec() -> ExcitationSpec {
    rigd::cli::run::builtin_excitation("road").unwrap()
}

/// A request for `spec` on the 3WPG-3000 rig with the original suspension, recorded inline in
/// `dir/<name>.mcap`, at a fixed wall-clock origin.
pub fn request(dir: &Path, name: &str, spec: ExcitationSpec) -> RunRequest {
    let rig = Rig::load(Path::new(RIG)).unwrap();
    let mut request = RunRequest::new(
        &rig,
        ORIGINAL,
        "original",
        name,
        spec,
        dir.join(format!("{name}.mcap")),
    );
    request.record_inline = true;
    // The test machine's disk is not what these tests are about (a test of its own checks it).
    let mut rig = (*request.rig).clone();
    rig.preflight.min_free_disk_mb = 1;
    request.rig = std::sync::Arc::new(rig);
    request.wall_clock_origin = SystemTime::UNIX_EPOCH + Duration::from_secs(1_700_000_000);
    request.campaign = "test".into();
    request
}

/// Runs `request` against the emulated bench with `faults`.
pub async fn run_sim(request: RunRequest, faults: FaultPlan) -> SimRun {
    run_sim_cancellable(request, faults, RunCancel::never()).await
}

pub async fn run_sim_cancellable(
    request: RunRequest,
    faults: FaultPlan,
    cancel: RunCancel,
) -> SimRun {
    let options = BenchOptions {
        faults,
        ..BenchOptions::default()
    };
    run_with_sim(
        request,
        options,
        cancel,
        watch::channel(RunProgress::default()).0,
    )
    .await
}

/// One fault from `at_s` (bench time, which is run time) on.
pub fn fault(at_s: f64, kind: FaultKind) -> FaultPlan {
    FaultPlan::none().with(Fault::at(at_s, kind))
}
