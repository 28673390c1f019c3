//! `rigd export --candump`: the raw bus of a recording as a candump `-L` log, checked line by
//! line and read by can-utils' own `log2asc` (fails, not skips, when can-utils is missing,
//! unless `RIGD_SKIP_CAN_UTILS=1`).

mod support;

use std::path::Path;
use std::process::Command;

use rigd::record::*;
use support::process::rigd_output;
use support::record::*;
use support::scratch;

/// `rigd export <args>` in the repository, to its end: exit code, stdout, stderr.
fn export(args: &[&str]) -> (i32, String, String) {
    rigd_output(&[&["export"], args].concat())
}

/// `path` as an argument.
fn arg(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn frame(id: u32, extended: bool, error: bool, data: &[u8], direction: Direction) -> CanFrameMsg {
    CanFrameMsg {
        t_s: 0.0,
        id,
        extended,
        error,
        dlc: data.len() as u8,
        data: CanData::from_slice(data).unwrap(),
        direction,
    }
}

fn write_recording(dir: &Path) -> std::path::PathBuf {
    let mut rec = RunRecorder::create(dir.join("run.mcap"), &meta()).unwrap();
    let t = 1_700_000_000_123_456_789;
    rec.write_frame(
        t,
        &frame(
            0x123,
            false,
            false,
            &[0xDE, 0xAD, 0xBE, 0xEF],
            Direction::Rx,
        ),
    )
    .unwrap();
    rec.write_frame(
        t + 1_000_000,
        &frame(0x1234_5678, true, false, &[1, 2], Direction::Tx),
    )
    .unwrap();
    // Controller problem (0x04) and bus-off (0x40), 8 data bytes as SocketCAN delivers them.
    rec.write_frame(
        t + 2_000_000,
        &frame(
            0x44,
            false,
            true,
            &[0, 0x10, 0, 0, 0, 0, 0, 0],
            Direction::Rx,
        ),
    )
    .unwrap();
    rec.write_frame(
        t + 3_000_999,
        &frame(0x7FF, false, false, &[], Direction::Rx),
    )
    .unwrap();
    // Other channels do not appear in the log.
    write_run(&mut rec, 3);
    rec.finish().unwrap()
}

#[test]
fn export_writes_candump_lines_that_log2asc_reads() {
    let dir = scratch("export");
    let mcap = write_recording(&dir);
    let log = dir.join("run.log");
    let (code, _, stderr) = export(&[
        "--candump",
        arg(&mcap),
        "--out",
        arg(&log),
        "--iface",
        "vcan0",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let text = std::fs::read_to_string(&log).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4 + 3 * 4, "{text}");
    assert_eq!(lines[0], "(1700000000.123456) vcan0 123#DEADBEEF");
    assert_eq!(lines[1], "(1700000000.124456) vcan0 12345678#0102");
    assert_eq!(
        lines[2],
        "(1700000000.125456) vcan0 20000044#0010000000000000"
    );
    assert_eq!(lines[3], "(1700000000.126457) vcan0 7FF#");

    if std::env::var("RIGD_SKIP_CAN_UTILS").as_deref() == Ok("1") {
        eprintln!("RIGD_SKIP_CAN_UTILS=1: not running log2asc");
        return;
    }
    let asc = dir.join("run.asc");
    let out = Command::new("log2asc")
        .arg("-I")
        .arg(&log)
        .arg("-O")
        .arg(&asc)
        .arg("vcan0")
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run log2asc ({e}): apt-get install can-utils, or RIGD_SKIP_CAN_UTILS=1")
        });
    assert!(
        out.status.success(),
        "log2asc refused the log: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let asc = std::fs::read_to_string(&asc).unwrap();
    let body: Vec<&str> = asc
        .lines()
        .skip_while(|l| !l.contains("no internal events"))
        .skip(1)
        .collect();
    assert_eq!(body.len(), lines.len(), "{asc}");
    assert!(
        body[0].ends_with("1  123             Rx   d 4 DE AD BE EF"),
        "{}",
        body[0]
    );
    assert!(
        body[1].contains("12345678x") && body[1].ends_with("d 2 01 02"),
        "{}",
        body[1]
    );
    assert!(body[2].ends_with("ErrorFrame"), "{}", body[2]);
    assert!(
        body[3].contains("7FF") && body[3].ends_with("d 0"),
        "{}",
        body[3]
    );
    // log2asc's times are relative to the first frame: 1 ms apart, as recorded.
    assert!(body[1].trim_start().starts_with("0.001000 "), "{}", body[1]);

    // With --direction, log2asc sees which frames rigd sent.
    let (code, stdout, stderr) = export(&["--direction", "--candump", arg(&mcap)]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.starts_with(
            "(1700000000.123456) can0 123#DEADBEEF R\n(1700000000.124456) can0 12345678#0102 T\n"
        ),
        "{stdout}"
    );
    let mut child = Command::new("log2asc")
        .arg("can0")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdout.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let asc = String::from_utf8_lossy(&out.stdout);
    assert!(asc.contains("12345678x       Tx"), "{asc}");
}

#[test]
fn export_of_a_crashed_run_writes_what_there_is_and_says_so() {
    let dir = scratch("export-partial");
    drop(unfinished_run(&dir.join("run.mcap"), 1500));
    // Cut the file as a crash would, inside its last chunk.
    let partial = dir.join("run.mcap.partial");
    let bytes = std::fs::read(&partial).unwrap();
    std::fs::write(&partial, &bytes[..bytes.len() * 3 / 4]).unwrap();
    let (code, stdout, stderr) = export(&["--candump", arg(&partial)]);
    // The log has every frame up to the damage, and the exit code says it is not the whole run
    // (issue 15, finding 8: it was 0).
    assert_eq!(code, 2, "{stderr}");
    // The same end as the library reader finds in the same file (a count, not a pinned number:
    // it moves whenever a channel is added).
    let end = Recording::open(&partial).unwrap().end;
    assert!(matches!(end, ReadEnd::Truncated { .. }), "{end}");
    assert!(
        stderr.contains(&format!("the recording is {end}")),
        "{stderr}"
    );
    assert_eq!(stdout.lines().count(), 4000, "{stderr}");
}

#[test]
fn export_errors_name_the_problem() {
    let dir = scratch("export-bad");
    let (code, _, stderr) = export(&["--candump", arg(&dir.join("none.mcap"))]);
    // A file that is not there is bad input.
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("none.mcap: cannot read the file"),
        "{stderr}"
    );
    let mcap = write_recording(&dir);
    let (code, _, stderr) = export(&["--iface", "can 0", "--candump", arg(&mcap)]);
    assert!(
        stderr.contains("interface name `can 0` is not usable"),
        "{stderr}"
    );
    // A bad flag is bad input (issue 15, finding 8: it was 1).
    assert_eq!(code, 2, "{stderr}");
}
