//! The `rigd serve` process itself: exit 78 (EX_CONFIG) on a bad config, READY/STATUS/WATCHDOG to
//! a notify socket as systemd would see them, the socket 0660, SIGTERM -> exit 0 with the socket
//! file removed, and a stale socket file from a killed daemon taken over.

use std::os::unix::fs::MetadataExt;
use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const RIGD: &str = env!("CARGO_BIN_EXE_rigd");
const CONFIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/rig-configs/3wpg-3000.toml");

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rigd-daemon-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn serve(dir: &Path, notify: Option<&PathBuf>) -> Child {
    let mut cmd = Command::new(RIGD);
    cmd.args(["serve", "--sim", "--config", CONFIG, "--state-dir"])
        .arg(dir.join("state"))
        .arg("--socket")
        .arg(dir.join("rigd.sock"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .env_remove("NOTIFY_SOCKET")
        .env_remove("WATCHDOG_USEC");
    if let Some(n) = notify {
        cmd.env("NOTIFY_SOCKET", n).env("WATCHDOG_USEC", "300000");
    }
    cmd.spawn().unwrap()
}

fn wait_exit(child: &mut Child, within: Duration) -> std::process::ExitStatus {
    let end = Instant::now() + within;
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        assert!(Instant::now() < end, "rigd did not exit within {within:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_bad_config_exits_78() {
    let dir = tmp("badconfig");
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
    let dir = tmp("notify");
    let notify_path = dir.join("notify.sock");
    let notify = UnixDatagram::bind(&notify_path).unwrap();
    notify
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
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
    let status = Command::new(RIGD)
        .args(["status", "--socket"])
        .arg(&socket)
        .output()
        .unwrap();
    assert!(status.status.success());
    assert!(String::from_utf8_lossy(&status.stdout).contains("bench simulated"));

    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let exit = wait_exit(&mut child, Duration::from_secs(20));
    assert_eq!(exit.code(), Some(0));
    assert!(!socket.exists(), "the socket is removed at exit");
    let mut rest = Vec::new();
    notify
        .set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    while let Ok(n) = notify.recv(&mut buf) {
        rest.push(String::from_utf8_lossy(&buf[..n]).into_owned());
    }
    assert!(rest.iter().any(|m| m.contains("STOPPING=1")), "{rest:?}");
}

#[test]
fn a_killed_daemons_socket_is_taken_over() {
    let dir = tmp("stale");
    let mut first = serve(&dir, None);
    let socket = dir.join("rigd.sock");
    let end = Instant::now() + Duration::from_secs(20);
    while !socket.exists() {
        assert!(Instant::now() < end);
        std::thread::sleep(Duration::from_millis(20));
    }
    // A second daemon on the same socket is refused while the first lives...
    let mut second = serve(&dir, None);
    assert_eq!(
        wait_exit(&mut second, Duration::from_secs(20)).code(),
        Some(1)
    );
    // ...and after SIGKILL (socket file left behind) a new one takes over.
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(socket.exists());
    let mut third = serve(&dir, None);
    let ok = (0..500).any(|_| {
        std::thread::sleep(Duration::from_millis(20));
        Command::new(RIGD)
            .args(["status", "--socket"])
            .arg(&socket)
            .output()
            .is_ok_and(|o| o.status.success())
    });
    assert!(ok, "the restarted daemon answers");
    third.kill().unwrap();
    third.wait().unwrap();
}
