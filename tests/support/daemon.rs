//! A `rigd serve --sim --virtual-time` daemon as the tests run it: on a scratch socket and state
//! directory, driven through the `rigd` client binary, its stderr read line by line on a thread of
//! its own so that every wait has a liveness limit.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use rigd::campaign::hooks::{FREEZE_AFTER_EVENT, HELD_MARKER, HOLD_AFTER_EVENT, TEAR_EVENT};
use serde_json::Value;

use super::process::{RIGD, signal, wait_exit};

/// How long anything here may take before the test gives up: a liveness limit only, generous for
/// a busy 2-core machine; no outcome depends on it.
pub const LIVENESS: Duration = Duration::from_secs(120);

/// The repository's rig config, the daemon's.
pub fn config() -> PathBuf {
    super::rig_configs().join("3wpg-3000.toml")
}

/// A `rigd serve` process; killed when dropped.
pub struct Served {
    /// The daemon process.
    pub child: Child,
    /// Its control socket.
    pub socket: PathBuf,
    /// Its state directory.
    pub state: PathBuf,
    /// Its stderr, line by line.
    pub stderr: mpsc::Receiver<String>,
}

impl Served {
    /// `rigd serve --sim --virtual-time` on the repository's rig config, with `dir/rigd.sock` and
    /// `dir/state`, and `env` set; returns once it answers `rigd status`.
    pub fn start(dir: &Path, env: &[(&str, &str)]) -> Self {
        Self::start_with(dir, env, &[], |_| {})
    }

    /// [`Served::start`] with more arguments to `rigd serve`, and `setup` applied to its
    /// command (a descriptor limit, say).
    pub fn start_with(
        dir: &Path,
        env: &[(&str, &str)],
        args: &[&str],
        setup: impl FnOnce(&mut Command),
    ) -> Self {
        let (socket, state) = (dir.join("rigd.sock"), dir.join("state"));
        let mut cmd = Command::new(RIGD);
        cmd.args(["serve", "--sim", "--virtual-time", "--config"])
            .arg(config())
            .arg("--state-dir")
            .arg(&state)
            .arg("--socket")
            .arg(&socket)
            .env_remove("NOTIFY_SOCKET")
            .env_remove(FREEZE_AFTER_EVENT)
            .env_remove(TEAR_EVENT)
            .env_remove(HOLD_AFTER_EVENT)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        for (k, v) in env {
            cmd.env(k, v);
        }
        cmd.args(args);
        setup(&mut cmd);
        let mut child = cmd.spawn().unwrap();
        let stderr = lines_of(child.stderr.take().unwrap());
        let served = Self {
            child,
            socket,
            state,
            stderr,
        };
        // Ready when it answers (the socket file exists a moment before it listens).
        let end = Instant::now() + LIVENESS;
        loop {
            let out = served.client(&["status"]);
            if out.status.success() {
                break;
            }
            assert!(
                Instant::now() < end,
                "the daemon does not answer `rigd status` within {LIVENESS:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        served
    }

    /// `rigd <args> --socket <its socket>`; the daemon must answer within the liveness limit.
    pub fn client(&self, args: &[&str]) -> Output {
        let child = Command::new(RIGD)
            .args(args)
            .arg("--socket")
            .arg(&self.socket)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        super::process::output_within(child, LIVENESS, &format!("rigd {args:?}"))
    }

    /// A client verb that must succeed; its stdout.
    pub fn ok(&self, args: &[&str]) -> String {
        let out = self.client(args);
        assert!(
            out.status.success(),
            "rigd {args:?}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// `rigd status --json`, parsed.
    pub fn status(&self) -> Value {
        serde_json::from_str(&self.ok(&["status", "--json"])).unwrap()
    }

    /// Polls the status until `pred` holds (the deadline is a liveness limit).
    pub fn wait_for(&self, what: &str, pred: impl Fn(&Value) -> bool) -> Value {
        let end = Instant::now() + LIVENESS;
        loop {
            let s = self.status();
            if pred(&s) {
                return s;
            }
            assert!(Instant::now() < end, "timed out waiting for {what}: {s:#}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Waits until the campaign awaits `variant`'s confirmation with `completed` runs done.
    pub fn wait_awaiting(&self, variant: &str, completed: u64) -> Value {
        self.wait_for(&format!("waiting for `{variant}`"), |s| {
            let c = &s["campaign"]["status"];
            c["phase"]["phase"] == "awaiting_confirmation"
                && c["phase"]["variant"] == variant
                && c["completed"] == completed
        })
    }

    /// Waits until the campaign is no longer active.
    pub fn wait_ended(&self) -> Value {
        self.wait_for("the campaign to end", |s| s["campaign"]["active"] == false)
    }

    /// Waits for a line on the daemon's stderr containing `marker`.
    pub fn wait_stderr(&self, marker: &str) -> String {
        wait_line(&self.stderr, marker, "the daemon's stderr")
    }

    /// Waits until the daemon's campaign says it is held (`RIGD_TEST_HOLD_AFTER_EVENT`), then
    /// checks that the status agrees: running `run`, held at its start.
    pub fn wait_held_in(&self, run: &str) -> Value {
        let held = self.wait_stderr(HELD_MARKER);
        let status = self.status();
        let phase = &status["campaign"]["status"]["phase"];
        assert!(
            phase["phase"] == "running" && phase["run"] == run,
            "{held}: {status:#}"
        );
        status
    }

    /// SIGTERM, then the exit code.
    pub fn terminate(self) -> Option<i32> {
        self.stop_by("TERM")
    }

    /// The signal `SIG<name>`, then the exit code (`None`: killed by a signal).
    pub fn stop_by(mut self, name: &str) -> Option<i32> {
        signal(&self.child, name);
        let what = format!("rigd serve did not stop on SIG{name}");
        wait_exit(&mut self.child, LIVENESS, &what).code()
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The lines of a child's pipe, as they come, read on a thread of their own (so that a wait for
/// one can have a liveness limit).
pub fn lines_of(pipe: impl std::io::Read + Send + 'static) -> mpsc::Receiver<String> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(pipe).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                return;
            }
        }
    });
    rx
}

/// Waits for a line containing `marker` on `lines` (from `what`).
pub fn wait_line(lines: &mpsc::Receiver<String>, marker: &str, what: &str) -> String {
    let end = Instant::now() + LIVENESS;
    loop {
        let left = end.saturating_duration_since(Instant::now());
        match lines.recv_timeout(left) {
            Ok(line) if line.contains(marker) => return line,
            Ok(_) => {}
            Err(e) => panic!("no `{marker}` on {what}: {e}"),
        }
    }
}

/// Every line still to come on `lines`, until the pipe closes.
pub fn rest_of(lines: &mpsc::Receiver<String>, what: &str) -> Vec<String> {
    let end = Instant::now() + LIVENESS;
    let mut rest = Vec::new();
    loop {
        let left = end.saturating_duration_since(Instant::now());
        match lines.recv_timeout(left) {
            Ok(line) => rest.push(line),
            Err(mpsc::RecvTimeoutError::Disconnected) => return rest,
            Err(e) => panic!("{what} did not end: {e}; so far: {rest:#?}"),
        }
    }
}

/// Runs `verb` with each of the client's command lines (without `--socket`), each once the
/// daemon is where it succeeds: `status` and `watch` (no campaign: it says so and ends), `start`
/// of a campaign of two variants written into `dir`, `watch` and `confirm` while it awaits the
/// first variant, `pause`, `resume` and `abort` while it awaits the second (no run races them),
/// and `abandon` once it has ended.
pub fn every_verb(served: &Served, dir: &Path, mut verb: impl FnMut(&[&str])) {
    let plan = super::campaign::short_steps("verbs", true).write(dir.join("verbs.toml"));
    verb(&["status"]);
    verb(&["watch"]);
    verb(&["start", plan.to_str().unwrap()]);
    served.wait_awaiting("original", 0);
    verb(&["status"]);
    verb(&["watch"]);
    verb(&["confirm"]);
    served.wait_awaiting("optimized", 1);
    for args in [["pause"], ["resume"], ["abort"]] {
        verb(&args);
    }
    served.wait_ended();
    verb(&["abandon"]);
}
