//! Runs for the `run_*` tests and `benches/run.rs`: a run against sim-rig's emulated bench
//! in-process on a virtual bus (under paused time in the tests that want it), and the specs and
//! paths they share.

use std::path::Path;
use std::time::{Duration, SystemTime};

use rig_core::config::Rig;
use rig_core::excitation::ExcitationSpec;
use rigd::run::sim::{SimRun, run_with_sim};
use rigd::run::{CancelRequest, RunCancel, RunProgress, RunRequest};
use sim_rig::bench::{BenchOptions, Fault, FaultKind, FaultPlan};

pub const RIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/rig-configs/3wpg-3000.toml");
pub const ORIGINAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/rig-configs/suspensions/original.toml"
);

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
    run_with_sim(request, options, cancel, RunProgress::unwatched()).await
}

/// Runs `request` against the emulated bench without faults, the operator asking to stop the
/// run now at `stop_at_s` of bench time.
pub async fn run_sim_stopped_at(request: RunRequest, stop_at_s: f64) -> SimRun {
    let (cancel_tx, cancel) = RunCancel::channel();
    tokio::spawn(async move {
        tokio::time::sleep(Duration::from_secs_f64(stop_at_s)).await;
        cancel_tx.send(CancelRequest::StopNow).unwrap();
        // Keep the sender: a dropped sender is not a request.
        tokio::time::sleep(Duration::from_secs(60)).await;
    });
    run_sim_cancellable(request, FaultPlan::none(), cancel).await
}

/// One fault from `at_s` (bench time, which is run time) on.
pub fn fault(at_s: f64, kind: FaultKind) -> FaultPlan {
    FaultPlan::none().with(Fault::at(at_s, kind))
}

/// The original suspension with its thermal model on and the oil (and gas) starting at
/// `initial_c`, written as `dir/thermal.toml`.
pub fn thermal_suspension(dir: &Path, initial_c: f64) -> std::path::PathBuf {
    let text = std::fs::read_to_string(ORIGINAL).unwrap();
    let on = text
        .replacen("\nenabled = false\n", "\nenabled = true\n", 1)
        .replacen(
            "initial_temperature_c = 20.0",
            &format!("initial_temperature_c = {initial_c:?}"),
            1,
        );
    assert_ne!(on, text, "the original suspension has a [thermal] section");
    let path = dir.join("thermal.toml");
    std::fs::write(&path, on).unwrap();
    path
}
