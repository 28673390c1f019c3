//! The `rigd` binary as the tests run it: a command for it, a finished run's exit code and
//! output, a child's stderr read up to a line, a signal to a child, and a wait for a child's exit
//! with a liveness limit.

use std::io::{BufRead, BufReader, Lines};
use std::process::{Child, ChildStderr, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// The `rigd` binary cargo built for these tests.
pub const RIGD: &str = env!("CARGO_BIN_EXE_rigd");

/// `rigd` with stdin closed (nothing a test runs may wait for a terminal), run in the repository
/// so that relative paths in its arguments are the repository's.
pub fn rigd() -> Command {
    let mut cmd = Command::new(RIGD);
    cmd.stdin(Stdio::null()).current_dir(super::repo());
    cmd
}

/// Runs `rigd <args>` to its end: the exit code (-1 if a signal ended it), stdout and stderr.
pub fn rigd_output(args: &[&str]) -> (i32, String, String) {
    let out = rigd().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A child's stderr, line by line.
pub type StderrLines = Lines<BufReader<ChildStderr>>;

/// The stderr of a child spawned with it piped, to read line by line.
pub fn stderr_lines(child: &mut Child) -> StderrLines {
    BufReader::new(child.stderr.take().expect("stderr piped")).lines()
}

/// Reads stderr up to the first line containing `marker`; the lines read, that one last. The
/// end of stderr before it is a failure (the process ended without saying it).
pub fn wait_for_line(lines: &mut StderrLines, marker: &str) -> Vec<String> {
    let mut read = Vec::new();
    for line in lines.by_ref() {
        let line = line.unwrap();
        let seen = line.contains(marker);
        read.push(line);
        if seen {
            return read;
        }
    }
    panic!("stderr ended without `{marker}`: {read:#?}");
}

/// Sends signal `name` (`INT`, `TERM`, ...) to a child, as the operator's Ctrl-C or systemd would.
pub fn signal(child: &Child, name: &str) {
    let status = Command::new("kill")
        .args([format!("-{name}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success(), "kill -{name} {}", child.id());
}

/// Waits for the child to exit; `limit` is a liveness limit only, `what` says what did not end.
pub fn wait_exit(child: &mut Child, limit: Duration, what: &str) -> ExitStatus {
    let end = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        assert!(Instant::now() < end, "{what} within {limit:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The child's exit status and output, read to its end; `limit` is a liveness limit only, `what`
/// says what did not end.
pub fn output_within(child: Child, limit: Duration, what: &str) -> std::process::Output {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || tx.send(child.wait_with_output()));
    rx.recv_timeout(limit)
        .unwrap_or_else(|_| panic!("{what}: no end within {limit:?}"))
        .unwrap()
}

/// `rigd run --sim` of the short step of `tests/vcan/step-short.toml` on the repository's rig
/// config and original suspension, recorded to `out`.
pub fn sim_run_args(out: &str) -> [&str; 10] {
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

/// `rigd campaign run <plan> --sim --yes --out <out>`: a whole campaign on the simulated bench,
/// no confirmation asked (the caller appends `--no-report`, `--json`, ...).
pub fn sim_campaign_args<'a>(plan: &'a str, out: &'a str) -> [&'a str; 7] {
    ["campaign", "run", plan, "--sim", "--yes", "--out", out]
}
