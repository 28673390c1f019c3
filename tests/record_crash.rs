//! A run killed mid-way: a child process records and is killed with SIGKILL while it writes;
//! the `.partial` it leaves reads back with every message of its complete chunks.

mod support;

use std::time::Duration;

use rigd::record::*;
use support::child::spawn_until_ready;
use support::record::*;
use support::scratch;

const PATH_ENV: &str = "RIGD_RECORD_CRASH_PATH";
const READY: &str = "RECORDER READY";
/// Milliseconds of the synthetic run written before the child says it is ready.
const BEFORE_READY_MS: u64 = 3000;

/// The child's side: records until it is killed. Run only by the test below (through an
/// environment variable), so it is ignored in normal runs.
#[test]
#[ignore = "helper process for a_run_killed_mid_way_reads_back_to_its_last_chunk"]
fn crash_child() {
    let Some(path) = std::env::var_os(PATH_ENV) else {
        return;
    };
    let mut rec = unfinished_run_with_attachments(path.as_ref(), BEFORE_READY_MS);
    // The first message of the next second closes the last chunk before READY: the parent may
    // kill this process at any moment after it.
    for item in items_at(BEFORE_READY_MS) {
        item.write_to(&mut rec).unwrap();
    }
    println!("{READY}");
    // Keep writing, ten times faster than real time, until the parent kills this process.
    for ms in BEFORE_READY_MS + 1.. {
        for item in items_at(ms) {
            item.write_to(&mut rec).unwrap();
        }
        std::thread::sleep(Duration::from_micros(100));
    }
}

#[test]
fn a_run_killed_mid_way_reads_back_to_its_last_chunk() {
    let dir = scratch("crash");
    let final_path = dir.join("run-01.mcap");
    let mut child = spawn_until_ready(
        "crash_child",
        (PATH_ENV, final_path.as_os_str()),
        READY,
        "it was ready",
    );
    // Let it write for a while (about three more seconds of log time), then kill it mid-write.
    std::thread::sleep(Duration::from_millis(400));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(
        !status.success(),
        "the child must have been killed, not finished"
    );

    assert!(!final_path.exists(), "a killed run must not look finished");
    let partial = dir.join("run-01.mcap.partial");
    let back = Recording::open(&partial).unwrap();
    let ReadEnd::Truncated {
        reason,
        messages_read,
        ..
    } = &back.end
    else {
        panic!("a killed run's file must read as truncated");
    };
    eprintln!(
        "killed run: {} sensor samples, {messages_read} messages recovered; stopped: {reason}",
        back.sensors.len()
    );
    assert_eq!(back.metadata, meta());
    assert_eq!(back.attachments, attachments());
    assert!(back.recording_end.is_none());

    // Chunks close on whole seconds of log time, so the file holds whole seconds: at least the
    // ones written before READY, and every message of them, exactly as written.
    let n = back.sensors.len() as u64;
    assert!(
        n >= BEFORE_READY_MS,
        "only {n} samples of the {BEFORE_READY_MS} written before READY"
    );
    assert_eq!(
        n % 1000,
        0,
        "{n} samples: not a whole number of one-second chunks"
    );
    assert_same_messages(&actual(&back), &expected(n), "back");
}
