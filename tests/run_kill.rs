//! A run killed mid-way (SIGKILL of the process, in real time against the emulated bench): its
//! `.partial` recording reads back up to its last whole chunk, with the metadata, attachments and
//! a contiguous run of samples.

mod support;

use rigd::record::{ReadEnd, Recording};
use support::child::spawn_until_ready;
use support::run::*;
use support::scratch;

const DIR_ENV: &str = "RIGD_RUN_KILL_DIR";
const READY: &str = "RUN IS MOVING";

/// The child: a real-time run, recorded through the recorder thread, until it is killed.
#[test]
#[ignore = "helper process for a_killed_run_leaves_a_readable_partial_recording"]
fn kill_child() {
    let Some(dir) = std::env::var_os(DIR_ENV) else {
        return;
    };
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    runtime.block_on(async move {
        let mut request = request(std::path::Path::new(&dir), "road", road_spec());
        request.record_inline = false;
        request.wall_clock_origin = std::time::SystemTime::now();
        // Real time on a shared test machine: a scheduling stall (89 ms seen under a parallel
        // build, 750 ms at a first enable in the VM) must not trip a timeout before the parent
        // kills the run. Every timeout is a liveness limit here, set to seconds: the sensor
        // timeout, the command watchdog (and the status timeout rigd derives from it), the
        // heartbeat timeout (1 s: preflight listens for one heartbeat timeout) and the enable
        // window.
        let mut rig = (*request.rig).clone();
        rig.timing.sensor_timeout_ms = 5000;
        rig.timing.heartbeat_timeout_ms = 1000;
        rig.actuator.command_watchdog_ms = 5000;
        rig.actuator.enable_timeout_ms = 5000;
        request.rig = std::sync::Arc::new(rig);
        // Ready once the excitation is under way and 3 s of samples are in (two chunks closed),
        // told by the run's progress rather than by wall time, so that a loaded machine cannot
        // make the parent kill the run before there is anything to recover.
        let (progress, mut seen) = tokio::sync::watch::channel(rigd::run::RunProgress::default());
        tokio::spawn(async move {
            while seen.changed().await.is_ok() {
                let p = seen.borrow();
                if p.phase == Some(rigd::actuator::RunPhase::Excitation) && p.samples >= 3000 {
                    println!("{READY}");
                    break;
                }
            }
        });
        let options = sim_rig::bench::BenchOptions::default();
        let run =
            rigd::run::sim::run_with_sim(request, options, rigd::run::RunCancel::never(), progress)
                .await;
        eprintln!("child run ended: {:?}", run.result.err().map(|e| e.reason));
    });
}

#[test]
fn a_killed_run_leaves_a_readable_partial_recording() {
    let dir = scratch("run-kill");
    let mut child = spawn_until_ready(
        "kill_child",
        (DIR_ENV, dir.as_os_str()),
        READY,
        "the run was moving",
    );
    child.kill().unwrap();
    assert!(!child.wait().unwrap().success());

    assert!(
        !dir.join("road.mcap").exists(),
        "a killed run must not look finished"
    );
    let rec = Recording::open(dir.join("road.mcap.partial")).unwrap();
    let ReadEnd::Truncated { reason, .. } = &rec.end else {
        panic!("a killed run's file must read as truncated");
    };
    eprintln!(
        "killed run: {} samples recovered; {reason}",
        rec.sensors.len()
    );
    assert!(rec.recording_end.is_none());
    assert_eq!(rec.metadata.excitation.kind, "road");
    assert!(rec.attachment("rig.toml").is_some());
    // At least the first two seconds, one sample per counter value.
    assert!(rec.sensors.len() >= 1900, "{}", rec.sensors.len());
    for w in rec.sensors.windows(2) {
        assert_eq!(w[1].msg.counter, w[0].msg.counter + 1);
    }
    assert!(rec.events.iter().any(|e| e.msg.text == "preflight passed"));
    assert!(rec.commands.iter().any(|c| c.msg.enable));
}
