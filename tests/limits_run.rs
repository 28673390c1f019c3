//! Issue 15, finding 2, on rigd's side: every command refuses what `rig_core::limits` bounds
//! through the one validation the config and plan loaders make, and a run's length, its
//! recording's expected size and the free disk are checked before anything moves, each refusal
//! with its numbers. The values are the ones that once passed: a protocol default of 1e4 s, a
//! `campaign.excitation_s` of 1e7 s (hours of feasibility check inside `POST /campaigns`), a
//! ramp at 1e-12 m/s, a heartbeat timeout of 4e9 ms, a sample rate of i64::MAX.

mod support;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use rig_core::excitation::{ExcitationSpec, SineSpec};
use rigd::campaign::hooks::CrashHooks;
use rigd::campaign::{ClockKind, SessionError, load_plan, load_plan_text, start_plan};
use rigd::run::prepare::prepare;
use rigd::run::{FailureKind, RunRequest};
use support::campaign::plan;
use support::process::{rigd, rigd_output, wait_exit};
use support::run::{request, step_spec};
use support::{rig_configs, scratch};

/// The liveness limit of a command that must refuse at once (it is no timing assertion).
const REFUSED_WITHIN: Duration = Duration::from_secs(120);

/// `request` with its rig config changed by `edit` (the struct, past the config's validation:
/// what the run's own checks see).
fn edited(
    mut request: RunRequest,
    edit: impl FnOnce(&mut rig_core::config::RigConfig),
) -> RunRequest {
    let mut rig = (*request.rig).clone();
    edit(&mut rig);
    request.rig = Arc::new(rig);
    request
}

fn refusal(request: &RunRequest) -> (FailureKind, String) {
    match prepare(request) {
        Ok(_) => panic!("{} was not refused", request.run_id()),
        Err(f) => (f.kind, f.reason),
    }
}

#[test]
fn a_run_longer_than_the_bound_is_refused_before_its_feasibility_with_each_phase() {
    let dir = scratch("long-run");
    // A ramp at 1e-12 m/s: the raised-cosine ramp home from the step's 50 mm (pi/2 x 50 mm /
    // 1e-12 m/s) would last 2500 years.
    let slow = edited(request(&dir, "slow", step_spec()), |rig| {
        rig.actuator.ramp_velocity_mps = 1e-12;
    });
    let (kind, reason) = refusal(&slow);
    assert_eq!(kind, FailureKind::BadInput, "{reason}");
    assert!(
        reason.starts_with("the run is scheduled to last ")
            && reason.contains(": must be above 0 s, at most 3600 s (preflight 0.35, enable 0.2, ")
            && reason.contains(", ramp home 78539816339.745, disable up to 0.5 s)"),
        "{reason}"
    );
    // A heartbeat timeout of 4e9 ms: preflight alone would listen for 46 days.
    let deaf = edited(request(&dir, "deaf", step_spec()), |rig| {
        rig.timing.heartbeat_timeout_ms = 4_000_000_000;
    });
    let (kind, reason) = refusal(&deaf);
    assert_eq!(kind, FailureKind::BadInput, "{reason}");
    assert!(
        reason.contains("(preflight 4000000, enable 0.2,"),
        "{reason}"
    );
}

#[test]
fn an_excitation_beyond_the_bound_is_refused_naming_the_field() {
    let dir = scratch("long-excitation");
    let mut sine = SineSpec::new(0.01, 1.0);
    sine.duration_s = 1e4;
    let (kind, reason) = refusal(&request(&dir, "sine", ExcitationSpec::Sine(sine)));
    assert_eq!(kind, FailureKind::BadInput);
    assert_eq!(
        reason,
        "excitation sine: invalid excitation: duration_s: 10000 s: must be above 0 s, at most 1800 s"
    );
}

#[test]
fn a_recording_larger_than_the_bound_is_refused_with_its_size_and_rate() {
    let dir = scratch("big-recording");
    // 10 kHz control and sampling over the longest excitation: some 20 GB of messages. (Recording
    // format 3's base64 frame data is 4 bytes shorter than format 2's hex for 8 data bytes: 40 040
    // frames/s make the 0.160 MB/s less than the 13.738 MB/s of format 2; the 10 Hz oil
    // temperature, its frame and its `/oil_temperature` message, adds 0.003 MB/s.)
    let mut sine = SineSpec::new(0.01, 1.0);
    sine.duration_s = 1800.0;
    let fast = edited(request(&dir, "fast", ExcitationSpec::Sine(sine)), |rig| {
        rig.timing.control_rate_hz = 10_000.0;
        rig.timing.sample_rate_hz = 10_000.0;
    });
    let (kind, reason) = refusal(&fast);
    assert_eq!(kind, FailureKind::BadInput, "{reason}");
    assert_eq!(
        reason,
        "its recording is expected to take up to 24500.897 MB: must be above 0 MB, at most \
         4000 MB (1804.05 s at 13.581 MB/s before compression)"
    );
}

#[test]
fn a_disk_without_room_for_the_recording_and_the_reserve_refuses_the_run() {
    let dir = scratch("no-room");
    let free_mb = rigd::safety::disk::free_space_mb(&dir).unwrap();
    // A reserve a terabyte beyond what is free now cannot be met.
    let reserve_mb = free_mb + 1_000_000;
    let full = edited(request(&dir, "step", step_spec()), |rig| {
        rig.preflight.min_free_disk_mb = reserve_mb;
    });
    let (kind, reason) = refusal(&full);
    // Not bad input: the same run goes once there is room.
    assert_eq!(kind, FailureKind::PreflightRefused, "{reason}");
    assert!(
        reason.starts_with("disk: ")
            && reason.contains(&format!(
                " MB needed for the recording and {reserve_mb} MB kept free \
                 (preflight.min_free_disk_mb), but {} has ",
                dir.display()
            )),
        "{reason}"
    );
    // With the bench's reserve the same run prepares.
    prepare(&request(&dir, "step", step_spec())).unwrap();
}

#[test]
fn a_plan_with_an_excitation_of_days_is_refused_at_once_by_the_cli_and_the_loader() {
    let dir = scratch("plan-days");
    let path = plan("days")
        .settings("excitation_s = 1e7\nseed = 1\n")
        .excitations("[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nrise_time_s = 0.1\n")
        .write(dir.join("days.toml"));
    let e = load_plan(&path).unwrap_err().to_string();
    assert!(
        e.contains(
            "days.toml:4:1: campaign.excitation_s: 10000000 s: must be above 0 s, at most 1800 s"
        ),
        "{e}"
    );
    let mut child = rigd()
        .args(["campaign", "run", "--sim", "--yes", "--out"])
        .arg(dir.join("campaigns"))
        .arg(&path)
        .spawn()
        .unwrap();
    let status = wait_exit(
        &mut child,
        REFUSED_WITHIN,
        "the refusal of a 1e7 s excitation",
    );
    assert_eq!(status.code(), Some(2));
    assert!(
        !dir.join("campaigns").exists(),
        "no campaign folder is made"
    );
}

#[test]
fn a_plan_of_too_many_runs_is_refused_with_the_count() {
    let excitations: String = (0..32)
        .map(|k| {
            format!("[excitations.s{k}]\nkind = \"step\"\nheight_m = 0.05\nrise_time_s = 0.1\n")
        })
        .collect();
    let text = plan("many")
        .settings("repeats = 999\nseed = 1\n")
        .excitations(&excitations)
        .text();
    let e = load_plan_text(&text, "many.toml", Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("many.toml:1:2: campaign: 63936 runs: must be 1 to 10000"),
        "{e}"
    );
}

#[test]
fn a_campaign_whose_recordings_the_disk_cannot_hold_does_not_start() {
    let dir = scratch("campaign-no-room");
    let path = plan("full")
        .settings("repeats = 2\nseed = 1\n")
        .excitations("[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nrise_time_s = 0.1\n")
        .write(dir.join("full.toml"));
    let mut source = load_plan(&path).unwrap();
    let free_mb = rigd::safety::disk::free_space_mb(&dir).unwrap();
    let reserve_mb = free_mb + 1_000_000;
    let mut rig = (*source.rig).clone();
    rig.preflight.min_free_disk_mb = reserve_mb;
    source.rig = Arc::new(rig);
    let out_root = dir.join("campaigns");
    let e = start_plan(
        source,
        &out_root,
        ClockKind::Virtual,
        Some("simulated"),
        CrashHooks::default(),
    )
    .unwrap_err();
    assert!(matches!(e, SessionError::Disk(_)), "{e}");
    let e = e.to_string();
    assert!(
        e.starts_with("disk: ")
            && e.contains(&format!(
                " MB needed for the campaign's 4 recordings still to make and {reserve_mb} MB \
                 kept free (preflight.min_free_disk_mb), but {} has ",
                dir.display()
            )),
        "{e}"
    );
    assert!(!out_root.exists(), "no campaign folder is made");
}

/// A copy of the bench config with `from` replaced by `to`, next to the bench DBC.
fn bench_config_with(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(rig_configs().join("3wpg-3000.toml")).unwrap();
    assert!(text.contains(from));
    let dbc = rig_configs().join("3wpg-3000.dbc");
    let text = text.replace(from, to).replace(
        "dbc = \"3wpg-3000.dbc\"",
        &format!("dbc = {:?}", dbc.display().to_string()),
    );
    let path = dir.join("rig.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn check_run_and_serve_refuse_a_sample_rate_no_bus_carries_alike() {
    let dir = scratch("huge-rate");
    let config = bench_config_with(
        &dir,
        "sample_rate_hz = 1000.0",
        "sample_rate_hz = 9223372036854775807",
    );
    let config_arg = config.to_str().unwrap();
    let expected = format!(
        "{config_arg}:21:1: timing.sample_rate_hz: 9223372036854776000 Hz: must be 10 to 10000 Hz"
    );
    let (code, _, stderr) = rigd_output(&["check", config_arg]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains(&expected), "{stderr}");
    let out = dir.join("run.mcap");
    let (code, _, stderr) = rigd_output(&[
        "run",
        "--sim",
        "--config",
        config_arg,
        "--excitation",
        "step",
        "--suspension",
        "rig-configs/suspensions/original.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains(&expected), "{stderr}");
    let mut serve = rigd()
        .args([
            "serve",
            "--sim",
            "--log-format",
            "text",
            "--config",
            config_arg,
        ])
        .arg("--state-dir")
        .arg(dir.join("state"))
        .arg("--socket")
        .arg(dir.join("rigd.sock"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait_exit(&mut serve, REFUSED_WITHIN, "serve's refusal of the config");
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut serve.stderr.take().unwrap(), &mut stderr).unwrap();
    // Bad configuration: the unit does not restart it.
    assert_eq!(status.code(), Some(78), "{stderr}");
    assert!(stderr.contains(&expected), "{stderr}");
}
