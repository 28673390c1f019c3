//! Issue 15, finding 8: the exit codes `rigd::cli::exit` decides, as the commands give them
//! (0 ok, 1 runtime failure, 2 bad input, 78 the daemon's bad configuration, 130 operator stop),
//! and the daemon's answer to a resume it cannot make. `rigd export` and `rigd report` on a
//! damaged recording are in `record_export.rs` and `report_inputs.rs`, sim-rig's in
//! `sim-rig/tests/exit_codes.rs`.

mod support;

use std::time::Duration;

use rigd::campaign::bench::BenchChoice;
use rigd::campaign::hooks::CrashHooks;
use rigd::campaign::{ClockKind, start};
use rigd::service::Daemon;
use rigd::service::api::ApiError;
use rigd::service::campaigns::{Campaigns, CampaignsSetup};
use support::campaign::plan;
use support::process::{rigd, wait_exit};
use support::{rig_configs, scratch};

#[test]
fn serve_with_listen_and_no_token_file_is_a_configuration_systemd_does_not_restart() {
    let dir = scratch("serve-no-token");
    let mut child = rigd()
        .args(["serve", "--sim", "--listen", "127.0.0.1:0", "--config"])
        .arg(rig_configs().join("3wpg-3000.toml"))
        .arg("--state-dir")
        .arg(dir.join("state"))
        .arg("--socket")
        .arg(dir.join("rigd.sock"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // A liveness limit only: clap refuses the command line before anything starts.
    let status = wait_exit(&mut child, Duration::from_secs(60), "serve's refusal");
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    // 78 is the unit's RestartPreventExitStatus; clap's own 2 would be restarted for ever.
    assert_eq!(status.code(), Some(78), "{stderr}");
    assert!(stderr.contains("--token-file"), "{stderr}");
    // Help is not a refusal.
    let help = rigd().args(["serve", "--help"]).output().unwrap();
    assert_eq!(help.status.code(), Some(0));
    // Another command's bad flag stays bad input.
    let bad = rigd().args(["check", "--no-such-flag"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[tokio::test]
async fn a_resume_the_daemon_cannot_make_says_why_once() {
    let dir = scratch("resume-elsewhere");
    let state = dir.join("state");
    let path = plan("elsewhere")
        .settings("repeats = 1\nseed = 1\nconfirm = false\n")
        .excitations("[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nrise_time_s = 0.1\n")
        .write(dir.join("elsewhere.toml"));
    // An unfinished campaign of the simulated bench, offered to a daemon of the CAN bench.
    let session = start(
        &path,
        &state.join("campaigns"),
        ClockKind::Virtual,
        Some("simulated"),
        CrashHooks::default(),
    )
    .unwrap();
    drop(session);
    let backend = Campaigns::new(CampaignsSetup {
        rig_config: rig_configs().join("3wpg-3000.toml"),
        bench: BenchChoice::Can {
            interface: Some("can7".into()),
        },
        state_dir: state.clone(),
        hooks: CrashHooks::default(),
    })
    .unwrap();
    let daemon = Daemon::new(Box::new(backend), state);
    let Err(ApiError::Conflict(message)) = daemon.resume().await else {
        panic!("a resume on another bench is a conflict");
    };
    assert_eq!(message.matches("cannot be resumed").count(), 1, "{message}");
    assert!(
        message.ends_with(
            "cannot be resumed: it ran on the simulated bench; this daemon runs the can7 bench"
        ),
        "{message}"
    );
}
