//! A run killed mid-way (SIGKILL of the process, in real time against the emulated bench): its
//! `.partial` recording reads back up to its last whole chunk, with the metadata, attachments and
//! a contiguous run of samples.

mod run_support;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

use rigd::record::{ReadEnd, Recording};
use run_support::*;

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
        // Real time on a shared test machine: scheduling stalls of a few ms must not trip the
        // 10 ms sensor timeout before the parent kills the run.
        let mut rig = (*request.rig).clone();
        rig.timing.sensor_timeout_ms = 200;
        request.rig = std::sync::Arc::new(rig);
        tokio::spawn(async {
            // Past preflight, enable and into the excitation, with two chunks closed.
            tokio::time::sleep(Duration::from_millis(2500)).await;
            println!("{READY}");
        });
        let run = run_sim(request, Default::default()).await;
        eprintln!("child run ended: {:?}", run.result.err().map(|e| e.reason));
    });
}

#[test]
fn a_killed_run_leaves_a_readable_partial_recording() {
    let dir = temp_dir("run-kill");
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "kill_child",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(DIR_ENV, &dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut lines = BufReader::new(stdout).lines();
    loop {
        match lines.next() {
            Some(Ok(line)) if line.contains(READY) => break,
            Some(Ok(_)) => continue,
            other => {
                let _ = child.kill();
                panic!("the child stopped before the run was moving: {other:?}");
            }
        }
    }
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
