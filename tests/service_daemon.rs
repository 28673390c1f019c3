//! The `rigd serve` process itself: exit 78 (EX_CONFIG) on a bad config, READY/STATUS/WATCHDOG to
//! a notify socket as systemd would see them, the socket 0660, SIGTERM -> exit 0 with the socket
//! file removed, its log without terminal colours on a pipe, and a stale socket file from a killed
//! daemon taken over.

mod support;

use std::os::unix::fs::MetadataExt;
use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use support::process::RIGD;
use support::process::signal;
use support::scratch;

const CONFIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/rig-configs/3wpg-3000.toml");

/// How long anything here may take before the test gives up: a liveness limit only, generous for
/// a busy 2-core machine; no outcome depends on it.
const LIVENESS: Duration = Duration::from_secs(60);

fn serve(dir: &Path, notify: Option<&PathBuf>) -> Child {
    let mut cmd = Command::new(RIGD);
    cmd.args(["serve", "--sim", "--config", CONFIG, "--state-dir"])
        .arg(dir.join("state"))
        .arg("--socket")
        .arg(dir.join("rigd.sock"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .env_remove("NOTIFY_SOCKET")
        .env_remove("WATCHDOG_USEC")
        // Text on stderr, coloured or not by whether it is a terminal alone.
        .env_remove("JOURNAL_STREAM")
        .env_remove("NO_COLOR");
    if let Some(n) = notify {
        cmd.env("NOTIFY_SOCKET", n).env("WATCHDOG_USEC", "300000");
    }
    cmd.spawn().unwrap()
}

/// Waits for the child to exit (the deadline is a liveness limit).
fn wait_exit(child: &mut Child) -> std::process::ExitStatus {
    support::process::wait_exit(child, LIVENESS, "rigd did not exit")
}

/// `rigd status` against `socket`.
fn status(socket: &Path) -> std::process::Output {
    Command::new(RIGD)
        .args(["status", "--socket"])
        .arg(socket)
        .output()
        .unwrap()
}

/// Waits until a daemon answers `rigd status` on `socket` (listening: the socket file alone
/// exists from the bind on, a moment before the daemon listens); the deadline is a liveness
/// limit. `child` is the daemon expected to answer: its early exit is a failure.
fn wait_answering(socket: &Path, child: &mut Child) {
    let end = Instant::now() + LIVENESS;
    loop {
        let out = status(socket);
        if out.status.success() {
            return;
        }
        if let Some(exit) = child.try_wait().unwrap() {
            panic!(
                "rigd serve exited ({exit}) before it answered on {}",
                socket.display()
            );
        }
        assert!(
            Instant::now() < end,
            "no daemon answers `rigd status` on {} within {LIVENESS:?}: {}",
            socket.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_bad_config_exits_78() {
    let dir = scratch("badconfig");
    let config = dir.join("rig.toml");
    std::fs::write(&config, "name = \"x\"\nbogus = 1\n").unwrap();
    let out = Command::new(RIGD)
        .args(["serve", "--config"])
        .arg(&config)
        .arg("--state-dir")
        .arg(dir.join("state"))
        .arg("--socket")
        .arg(dir.join("rigd.sock"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(78),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("rig.toml"));
    assert!(!dir.join("rigd.sock").exists());
}

#[test]
fn notifies_systemd_and_stops_cleanly_on_sigterm() {
    let dir = scratch("notify");
    let notify_path = dir.join("notify.sock");
    let notify = UnixDatagram::bind(&notify_path).unwrap();
    // A liveness limit only: each message is waited for as it comes.
    notify.set_read_timeout(Some(LIVENESS)).unwrap();
    let mut child = serve(&dir, Some(&notify_path));
    let mut messages = Vec::new();
    let mut buf = [0u8; 4096];
    // READY first, then at least two watchdog pings (every 100 ms for a 300 ms watchdog).
    while messages
        .iter()
        .filter(|m: &&String| m.contains("WATCHDOG=1"))
        .count()
        < 2
    {
        let n = notify
            .recv(&mut buf)
            .expect("no sd_notify message from rigd");
        messages.push(String::from_utf8_lossy(&buf[..n]).into_owned());
    }
    assert!(
        messages[0].contains("READY=1") && messages[0].contains("STATUS=idle"),
        "{messages:?}"
    );
    let socket = dir.join("rigd.sock");
    assert_eq!(
        std::fs::symlink_metadata(&socket).unwrap().mode() & 0o777,
        0o660
    );
    let answer = status(&socket);
    assert!(answer.status.success());
    assert!(String::from_utf8_lossy(&answer.stdout).contains("bench simulated"));

    signal(&child, "TERM");
    let exit = wait_exit(&mut child);
    assert_eq!(exit.code(), Some(0));
    assert!(!socket.exists(), "the socket is removed at exit");
    // The process has exited: whatever it sent is queued on our socket already. Read it all,
    // without waiting for more.
    let mut rest = Vec::new();
    notify.set_nonblocking(true).unwrap();
    loop {
        match notify.recv(&mut buf) {
            Ok(n) => rest.push(String::from_utf8_lossy(&buf[..n]).into_owned()),
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break,
            Err(e) => panic!("reading the notify socket: {e}"),
        }
    }
    assert!(rest.iter().any(|m| m.contains("STOPPING=1")), "{rest:?}");
    // Its log, on a pipe: plain text, no terminal colours (issue 17 item 8).
    let mut log = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut log).unwrap();
    assert!(log.contains("INFO"), "{log}");
    assert!(
        !log.contains('\x1b'),
        "ANSI escapes in a log that is not a terminal: {log:?}"
    );
}

#[test]
fn a_killed_daemons_socket_is_taken_over() {
    let dir = scratch("stale");
    let mut first = serve(&dir, None);
    let socket = dir.join("rigd.sock");
    // Listening, not just bound: a daemon that answers.
    wait_answering(&socket, &mut first);
    // A second daemon on the same socket is refused while the first lives...
    let mut second = serve(&dir, None);
    assert_eq!(wait_exit(&mut second).code(), Some(1));
    // ...and after SIGKILL (socket file left behind) a new one takes over.
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(socket.exists());
    let mut third = serve(&dir, None);
    // The restarted daemon answers.
    wait_answering(&socket, &mut third);
    third.kill().unwrap();
    third.wait().unwrap();
}
