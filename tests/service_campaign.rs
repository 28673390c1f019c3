//! The daemon running real campaigns: the `rigd serve --sim --virtual-time` binary on a temporary
//! socket and state directory, driven through the `rigd` client binary (start, watch, confirm,
//! pause, resume, abort, status) over a small plan (2 variants x 1 excitation x 2 repeats, 1 s
//! steps, 2 s rests; relative paths into the repository's rig-configs). Also: a daemon SIGKILLed
//! mid-run (at a known point, through the test hook `RIGD_TEST_FREEZE_AFTER_EVENT`) and restarted
//! on the same state directory offers the campaign for resume and completes it without losing or
//! redoing a completed run; plans with errors get 422s naming file:line and field, and the daemon
//! keeps running.
//!
//! Nothing here waits for time to pass: a request that must land mid-run is sent once the daemon
//! says its campaign is held there (the test hook `RIGD_TEST_HOLD_AFTER_EVENT`: the virtual clock
//! stands still until the request), a watcher is followed once it says it is subscribed, and the
//! deadlines are liveness limits only.

mod support;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use rigd::campaign::folder::sha256_file;
use rigd::campaign::hooks::{
    FREEZE_AFTER_EVENT, FROZEN_MARKER, HELD_MARKER, HOLD_AFTER_EVENT, TEAR_EVENT,
};
use rigd::campaign::journal::Event;
use serde_json::Value;
use support::campaign::{journal_events as events, plan};
use support::process::{RIGD, rigd_output, signal, wait_exit};
use support::{repo, rig_configs, scratch};

/// How long anything here may take before the test gives up: a liveness limit only, generous for
/// a busy 2-core machine; no outcome depends on it.
const LIVENESS: Duration = Duration::from_secs(120);

fn config() -> PathBuf {
    rig_configs().join("3wpg-3000.toml")
}

/// `to` written relative to the directory `from` (both absolute).
fn relative(from: &Path, to: &Path) -> PathBuf {
    let up = from.components().count() - 1;
    let mut rel = PathBuf::new();
    for _ in 0..up {
        rel.push("..");
    }
    rel.join(to.strip_prefix("/").unwrap())
}

/// The small plan in `dir`, its paths relative to `dir`.
fn write_plan(dir: &Path, confirm: bool) -> PathBuf {
    plan("svc")
        .configs(relative(dir, &rig_configs()))
        .settings(&format!(
            "repeats = 2\nrest_s = 2.0\nexcitation_s = 1.0\nconfirm = {confirm}\n\
             on_failure = \"stop\"\nseed = 7\n"
        ))
        .excitations(
            "[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nstart_s = 0.2\nrise_time_s = 0.1\n",
        )
        .write(dir.join("svc.toml"))
}

const RUNS: [&str; 4] = [
    "original/step/run-01",
    "original/step/run-02",
    "optimized/step/run-01",
    "optimized/step/run-02",
];

/// A `rigd serve` process; killed when dropped.
struct Served {
    child: Child,
    socket: PathBuf,
    state: PathBuf,
    stderr: mpsc::Receiver<String>,
}

impl Served {
    fn start(dir: &Path, env: &[(&str, &str)]) -> Self {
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

    fn client(&self, args: &[&str]) -> Output {
        Command::new(RIGD)
            .args(args)
            .arg("--socket")
            .arg(&self.socket)
            .stdin(Stdio::null())
            .output()
            .unwrap()
    }

    /// A client verb that must succeed; its stdout.
    fn ok(&self, args: &[&str]) -> String {
        let out = self.client(args);
        assert!(
            out.status.success(),
            "rigd {args:?}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    fn status(&self) -> Value {
        serde_json::from_str(&self.ok(&["status", "--json"])).unwrap()
    }

    /// Polls the status until `pred` holds (the deadline is a liveness limit).
    fn wait_for(&self, what: &str, pred: impl Fn(&Value) -> bool) -> Value {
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

    fn wait_awaiting(&self, variant: &str, completed: u64) -> Value {
        self.wait_for(&format!("waiting for `{variant}`"), |s| {
            let c = &s["campaign"]["status"];
            c["phase"]["phase"] == "awaiting_confirmation"
                && c["phase"]["variant"] == variant
                && c["completed"] == completed
        })
    }

    fn wait_ended(&self) -> Value {
        self.wait_for("the campaign to end", |s| s["campaign"]["active"] == false)
    }

    /// Waits for a line on the daemon's stderr containing `marker`.
    fn wait_stderr(&self, marker: &str) -> String {
        wait_line(&self.stderr, marker, "the daemon's stderr")
    }

    /// Waits until the daemon's campaign says it is held (`RIGD_TEST_HOLD_AFTER_EVENT`), then
    /// checks that the status agrees: running `run`, held at its start.
    fn wait_held_in(&self, run: &str) -> Value {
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
    fn terminate(mut self) -> Option<i32> {
        signal(&self.child, "TERM");
        let what = "rigd serve did not stop on SIGTERM";
        wait_exit(&mut self.child, LIVENESS, what).code()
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
fn lines_of(pipe: impl std::io::Read + Send + 'static) -> mpsc::Receiver<String> {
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
fn wait_line(lines: &mpsc::Receiver<String>, marker: &str, what: &str) -> String {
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
fn rest_of(lines: &mpsc::Receiver<String>, what: &str) -> Vec<String> {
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

fn runs_done(dir: &Path) -> Vec<(String, String)> {
    events(dir)
        .into_iter()
        .filter_map(|e| match e {
            Event::RunDone { run, sha256, .. } => Some((run, sha256)),
            _ => None,
        })
        .collect()
}

fn campaign_dir(status: &Value) -> PathBuf {
    PathBuf::from(status["campaign"]["dir"].as_str().unwrap())
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn a_campaign_driven_through_the_client() {
    let dir = scratch("drive");
    let plan = write_plan(&dir, true);
    // Journal lines: 1 campaign_started, 2 operator pause, 3 variant_confirmed, 4 run_started,
    // 5 run_done, 6 operator resume, 7 rest_started, 8 run_started, 9 run_done,
    // 10 variant_confirmed, 11 run_started of optimized/step/run-01: held there (the campaign
    // clock stands still) until the abort, which thus lands mid-run.
    let served = Served::start(&dir, &[(HOLD_AFTER_EVENT, "11")]);
    let plan_arg = plan.to_str().unwrap();

    let started = served.ok(&["start", plan_arg]);
    assert!(started.starts_with("campaign svc-"), "{started}");
    let status = served.wait_awaiting("original", 0);
    let campaign = campaign_dir(&status);
    assert!(campaign.starts_with(served.state.join("campaigns")));
    assert!(campaign.join("plan.toml").is_file());

    // A watcher follows it to the end, from its first line on: once it has it, it is subscribed.
    let mut watch = Command::new(RIGD)
        .args(["watch", "--socket"])
        .arg(&served.socket)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let watch_out = lines_of(watch.stdout.take().unwrap());
    let first = wait_line(&watch_out, "watching", "rigd watch's stdout");
    assert!(first.starts_with("watching campaign svc-"), "{first}");

    // One at a time.
    let second = served.client(&["start", plan_arg]);
    assert_eq!(second.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&second.stderr).contains("409"));

    // A pause asked for now takes effect at the end of the next run.
    assert!(
        served
            .ok(&["pause"])
            .contains("pauses at the end of the current run")
    );
    assert!(
        served
            .ok(&["confirm"])
            .contains("variant original confirmed")
    );
    let paused = served.wait_for("the pause", |s| {
        s["campaign"]["status"]["phase"]["phase"] == "paused"
    });
    assert_eq!(paused["campaign"]["status"]["completed"], 1);
    assert!(served.ok(&["status"]).contains("phase: paused"));
    assert!(served.ok(&["resume"]).contains("resumed"));

    // The second run of `original`, after its rest; then the variant change waits again.
    served.wait_awaiting("optimized", 2);
    let wrong = served.client(&["confirm", "original"]);
    assert_eq!(wrong.status.code(), Some(1), "a 409");
    assert!(String::from_utf8_lossy(&wrong.stderr).contains("optimized"));
    served.ok(&["confirm", "optimized"]);
    served.wait_held_in("optimized/step/run-01");
    assert!(
        served
            .ok(&["abort"])
            .contains("stopping the current run safely now")
    );
    let ended = served.wait_ended();
    assert_eq!(
        ended["campaign"]["outcome"]["result"], "stopped_by_operator",
        "{ended:#}"
    );

    let watched = rest_of(&watch_out, "rigd watch's stdout").join("\n");
    let out = watch.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{watched}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for line in [
        "variant `original` fitted (confirmed by the technician)",
        "original/step/run-01 done: RMS body acc.",
        "operator: pause at the end of this run",
        "operator: abort",
        "campaign stopped by the operator (its current run cut short)",
        "campaign ended",
    ] {
        assert!(
            watched.contains(line),
            "no `{line}` in the watch:\n{watched}"
        );
    }

    // The journal: the operator's actions, the two runs done, the safe stop.
    let evs = events(&campaign);
    let operator: Vec<String> = evs
        .iter()
        .filter_map(|e| match e {
            Event::Operator { action } => Some(format!("{action:?}")),
            _ => None,
        })
        .collect();
    assert_eq!(operator, ["Pause", "Resume", "Abort"], "{evs:?}");
    // Held where the plan says: the abort came right after optimized/step/run-01 started, and
    // cut that run short.
    assert!(
        matches!(&evs[10], Event::RunStarted { run, .. } if run == RUNS[2]),
        "{evs:#?}"
    );
    assert!(
        matches!(
            evs[11],
            Event::Operator {
                action: rigd::campaign::OperatorAction::Abort
            }
        ),
        "{evs:#?}"
    );
    assert!(
        matches!(&evs[12], Event::RunFailed { run, .. } if run == RUNS[2]),
        "{evs:#?}"
    );
    assert!(matches!(
        evs.last(),
        Some(Event::StoppedByOperator { immediate: true })
    ));
    assert_eq!(evs.len(), 14, "{evs:#?}");
    let done = runs_done(&campaign);
    assert_eq!(
        done[..2]
            .iter()
            .map(|(r, _)| r.as_str())
            .collect::<Vec<_>>(),
        &RUNS[..2]
    );

    // Stopped, it is offered for resume, and nothing new starts over it.
    let status = served.status();
    let interrupted = &status["interrupted"];
    assert_eq!(interrupted["resumable"], true, "{status:#}");
    assert_eq!(interrupted["total_runs"], 4);
    assert_eq!(interrupted["completed_runs"], done.len() as u64);
    assert!(
        served
            .ok(&["status"])
            .contains("resumable with `rigd resume`")
    );
    let over = served.client(&["start", plan_arg]);
    assert_eq!(over.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&over.stderr).contains("resume it"));

    // Resumed, it completes and writes its report.
    assert!(served.ok(&["resume"]).contains("resumed from its journal"));
    // A new process confirms the variant of its first run again: the technician checks the bench.
    served.wait_awaiting("optimized", done.len() as u64);
    served.ok(&["confirm", "optimized"]);
    let ended = served.wait_for("the resumed campaign to end", |s| {
        s["campaign"]["active"] == false
    });
    assert_eq!(
        ended["campaign"]["outcome"]["result"], "completed",
        "{ended:#}"
    );
    assert!(campaign.join("report/report.html").is_file());
    let done = runs_done(&campaign);
    assert_eq!(
        done.iter().map(|(r, _)| r.as_str()).collect::<Vec<_>>(),
        RUNS
    );
    assert_eq!(served.status()["interrupted"], Value::Null);

    assert_eq!(served.terminate(), Some(0));
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn a_killed_daemon_resumes_its_campaign_without_losing_a_run() {
    let dir = scratch("kill");
    let plan = write_plan(&dir, false);
    // Journal lines: 1 campaign_started, 2 variant_confirmed, 3 run_started, 4 run_done,
    // 5 rest_started, 6 run_started, 7 run_done, 8 variant_confirmed, 9 run_started: frozen half
    // a second (campaign clock) into the third run, then SIGKILLed.
    let served = Served::start(&dir, &[(FREEZE_AFTER_EVENT, "9+0.5")]);
    served.ok(&["start", plan.to_str().unwrap()]);
    let frozen = served.wait_stderr(FROZEN_MARKER);
    assert!(frozen.contains("after journal event 9"), "{frozen}");
    let campaign = campaign_dir(&served.status());
    drop(served); // SIGKILL

    let before = runs_done(&campaign);
    assert_eq!(
        before.iter().map(|(r, _)| r.as_str()).collect::<Vec<_>>(),
        &RUNS[..2]
    );
    let kept: Vec<String> = RUNS[..2]
        .iter()
        .map(|r| sha256_file(&campaign.join(format!("runs/{r}.mcap"))).unwrap())
        .collect();
    assert_eq!(
        kept,
        before.iter().map(|(_, s)| s.clone()).collect::<Vec<_>>()
    );
    assert!(matches!(
        events(&campaign).last(),
        Some(Event::RunStarted { .. })
    ));

    // Restarted on the same state directory: it offers the campaign, and resumes it on request.
    let served = Served::start(&dir, &[]);
    let status = served.status();
    assert_eq!(status["campaign"], Value::Null);
    let interrupted = &status["interrupted"];
    assert_eq!(interrupted["resumable"], true, "{status:#}");
    assert_eq!(interrupted["completed_runs"], 2);
    assert_eq!(interrupted["total_runs"], 4);
    assert_eq!(
        PathBuf::from(interrupted["dir"].as_str().unwrap()),
        campaign
    );
    assert!(
        interrupted["detail"]
            .as_str()
            .unwrap()
            .contains("next optimized/step/run-01"),
        "{status:#}"
    );
    let text = served.ok(&["status"]);
    assert!(text.contains("(2/4 runs done), resumable"), "{text}");
    assert!(served.ok(&["resume"]).contains("resumed from its journal"));
    let ended = served.wait_ended();
    assert_eq!(
        ended["campaign"]["outcome"]["result"], "completed",
        "{ended:#}"
    );

    // Every run done exactly once; the two made before the kill untouched; the interrupted one
    // redone, what it left moved aside.
    let done = runs_done(&campaign);
    assert_eq!(
        done.iter().map(|(r, _)| r.as_str()).collect::<Vec<_>>(),
        RUNS
    );
    for (k, run) in RUNS[..2].iter().enumerate() {
        assert_eq!(
            sha256_file(&campaign.join(format!("runs/{run}.mcap"))).unwrap(),
            kept[k]
        );
    }
    let aside: Vec<String> = std::fs::read_dir(campaign.join("runs/optimized/step"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("interrupted"))
        .collect();
    assert_eq!(aside.len(), 1, "{aside:?}");
    assert!(campaign.join("report/report.html").is_file());
    assert_eq!(served.terminate(), Some(0));
}

#[test]
fn plans_with_errors_are_refused_and_the_daemon_keeps_running() {
    let dir = scratch("bad");
    let served = Served::start(&dir, &[]);

    // An error in the plan: 422 with file:line:column and the field.
    let plan = write_plan(&dir, true);
    let text = std::fs::read_to_string(&plan)
        .unwrap()
        .replace("repeats = 2", "repeats = 0");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, text).unwrap();
    let out = served.client(&["start", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("422"), "{err}");
    assert!(err.contains(&format!("{}:4:", bad.display())), "{err}");
    assert!(err.contains("campaign.repeats"), "{err}");

    // A rig config that is not the daemon's (a copy with one comment more): refused at
    // `campaign.rig`; an identical copy is fine.
    let rigs = dir.join("rigs");
    std::fs::create_dir_all(&rigs).unwrap();
    std::fs::copy(
        repo().join("rig-configs/3wpg-3000.dbc"),
        rigs.join("3wpg-3000.dbc"),
    )
    .unwrap();
    let rig_text = std::fs::read_to_string(config()).unwrap();
    std::fs::write(rigs.join("edited.toml"), format!("# edited\n{rig_text}")).unwrap();
    let plan_text = std::fs::read_to_string(&plan).unwrap();
    let rig_line = plan_text.lines().find(|l| l.starts_with("rig = ")).unwrap();
    let other = dir.join("other-rig.toml");
    std::fs::write(
        &other,
        plan_text.replace(rig_line, "rig = \"rigs/edited.toml\""),
    )
    .unwrap();
    let out = served.client(&["start", other.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("{}:3:", other.display())), "{err}");
    assert!(err.contains("campaign.rig"), "{err}");
    assert!(err.contains("not this daemon's rig config"), "{err}");

    // Still answering, nothing started.
    let status = served.status();
    assert_eq!(status["campaign"], Value::Null);
    assert_eq!(status["interrupted"], Value::Null);

    // Posted without a path the daemon can read (curl, a sandboxed daemon), relative paths are
    // the rig config folder's `campaigns/`: the repository's paper protocol works as it is.
    let paper = std::fs::read(repo().join("rig-configs/campaigns/paper-protocol.toml")).unwrap();
    let curl = Command::new("curl")
        .args(["-s", "-o", "-", "-w", "\n%{http_code}", "--unix-socket"])
        .arg(&served.socket)
        .args([
            "-H",
            "Content-Type: application/toml",
            "--data-binary",
            "@-",
        ])
        .arg("http://rigd/campaigns")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .and_then(|mut c| {
            use std::io::Write;
            c.stdin.take().unwrap().write_all(&paper)?;
            c.wait_with_output()
        });
    let out = curl.expect("curl runs (.ci/run installs it): the API is documented for curl");
    let answer = String::from_utf8_lossy(&out.stdout);
    assert!(answer.ends_with("201"), "{answer}");
    served.wait_awaiting("original", 0);
    served.ok(&["abort"]);
    let ended = served.wait_ended();
    assert_eq!(
        ended["campaign"]["outcome"]["result"],
        "stopped_by_operator"
    );
    assert_eq!(served.terminate(), Some(0));
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn sigterm_stops_the_run_safely_and_leaves_the_campaign_resumable() {
    let dir = scratch("sigterm");
    let plan = write_plan(&dir, false);
    // Journal lines: 1 campaign_started, 2 variant_confirmed (by the plan), 3 run_started of
    // original/step/run-01: held there until the operator's request (SIGTERM aborts the run).
    let held = [(HOLD_AFTER_EVENT, "3")];
    let served = Served::start(&dir, &held);
    served.ok(&["start", plan.to_str().unwrap()]);
    let running = served.wait_held_in(RUNS[0]);
    let campaign = campaign_dir(&running);
    assert_eq!(served.terminate(), Some(0));
    let evs = events(&campaign);
    assert!(
        matches!(
            evs[3],
            Event::Operator {
                action: rigd::campaign::OperatorAction::Abort
            }
        ),
        "{evs:?}"
    );
    assert!(
        matches!(&evs[4], Event::RunFailed { run, .. } if run == RUNS[0]),
        "{evs:?}"
    );
    assert!(
        matches!(
            evs.last(),
            Some(Event::StoppedByOperator { immediate: true })
        ),
        "{evs:?}"
    );
    assert_eq!(evs.len(), 6, "{evs:?}");
    // Held again in the next campaign's first run, for the abort at the end (`rigd abandon`'s
    // one journal line is not a campaign's third).
    let served = Served::start(&dir, &held);
    let status = served.status();
    assert_eq!(status["interrupted"]["resumable"], true, "{status:#}");
    assert_eq!(
        PathBuf::from(status["interrupted"]["dir"].as_str().unwrap()),
        campaign
    );

    // The technician gives it up: a new campaign is refused until then, and starts after.
    let refused = served.client(&["start", plan.to_str().unwrap()]);
    assert!(!refused.status.success());
    let said = served.ok(&["abandon"]);
    assert!(said.contains("abandoned"), "{said}");
    let status = served.status();
    assert_eq!(status["interrupted"], Value::Null, "{status:#}");
    assert!(
        matches!(evs_last(&campaign), Some(Event::CampaignAbandoned { .. })),
        "{:?}",
        events(&campaign)
    );
    let again = served.client(&["abandon"]);
    assert!(!again.status.success(), "nothing is left to abandon");
    served.ok(&["start", plan.to_str().unwrap()]);
    served.wait_held_in(RUNS[0]);
    // The abandoned folder is as it was, and the one-shot CLI still reads it.
    assert!(campaign.join("journal.jsonl").is_file());
    let (code, shown) = rigd_cli(&["campaign", "status", campaign.to_str().unwrap()]);
    assert_eq!(code, 0, "{shown}");
    assert!(shown.contains("abandoned by the operator"), "{shown}");
    assert!(
        served
            .ok(&["abort"])
            .contains("stopping the current run safely now")
    );
    let ended = served.wait_ended();
    assert_eq!(
        ended["campaign"]["outcome"]["result"], "stopped_by_operator",
        "{ended:#}"
    );
}

fn evs_last(campaign: &Path) -> Option<Event> {
    events(campaign).pop()
}

/// `rigd <args>` without a daemon: exit code and stdout.
fn rigd_cli(args: &[&str]) -> (i32, String) {
    let (code, stdout, _) = rigd_output(args);
    (code, stdout)
}
