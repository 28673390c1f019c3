//! Output to a closed pipe (`rigd ... | head`): every command that prints a result ends quietly
//! with its own exit code, never a panic (issue 15, finding 7). Rust ignores SIGPIPE, so a write
//! to a closed pipe returns EPIPE, which `println!` turned into a panic and exit 101.
//!
//! The child's stdout is a pipe whose read end is closed before the child starts, so its first
//! write fails with EPIPE whatever the timing.

mod support;

use std::process::{Command, Stdio};

use support::process::RIGD;
use support::{repo, scratch};

/// Runs `program args` with stdout a closed pipe: its exit code and stderr.
fn with_closed_stdout(program: &str, args: &[&str]) -> (Option<i32>, String) {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(program)
        .args(args)
        .current_dir(repo())
        .stdin(Stdio::null())
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `rigd run --sim` of a short step, recorded to `out`.
fn sim_run(out: &str) -> [&str; 10] {
    [
        "run",
        "--sim",
        "--config",
        "rig-configs/3wpg-3000.toml",
        "--suspension",
        "rig-configs/suspensions/original.toml",
        "--excitation",
        "tests/vcan/step-short.toml",
        "--out",
        out,
    ]
}

fn assert_quiet(program: &str, args: &[&str], code: i32) {
    let (status, stderr) = with_closed_stdout(program, args);
    assert!(!stderr.contains("panicked"), "{program} {args:?}: {stderr}");
    assert_eq!(status, Some(code), "{program} {args:?}: {stderr}");
}

#[test]
fn every_command_that_prints_a_result_ends_quietly_on_a_closed_pipe() {
    let dir = scratch("closed-pipe");
    let rec = dir.join("run.mcap");
    let rec_arg = rec.to_str().unwrap();
    assert_quiet(RIGD, &["check", "rig-configs/3wpg-3000.toml"], 0);
    assert_quiet(
        RIGD,
        &["signal", "--stats", "step", "--height-m", "0.05"],
        0,
    );
    let mut run = sim_run(rec_arg).to_vec();
    run.push("--json");
    assert_quiet(RIGD, &run, 0);
    assert_quiet(RIGD, &["export", "--candump", rec_arg], 0);
    // sim-rig's own: sim-rig/tests/model_cli.rs.
}

#[test]
fn export_to_dev_stdout_writes_the_log_without_fsyncing_a_pipe() {
    let dir = scratch("export-dev-stdout");
    let rec = dir.join("run.mcap");
    let (code, _, err) = support::process::rigd_output(&sim_run(rec.to_str().unwrap()));
    assert_eq!(code, 0, "{err}");
    let plain = support::process::rigd_output(&["export", "--candump", rec.to_str().unwrap()]);
    let to_dev = support::process::rigd_output(&[
        "export",
        "--candump",
        rec.to_str().unwrap(),
        "--out",
        "/dev/stdout",
    ]);
    assert_eq!(to_dev.0, 0, "{}", to_dev.2);
    assert!(!plain.1.is_empty());
    assert_eq!(to_dev.1, plain.1);
}
