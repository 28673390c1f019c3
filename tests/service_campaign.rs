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

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rigd::campaign::folder::sha256_file;
use rigd::campaign::hooks::{FREEZE_AFTER_EVENT, FROZEN_MARKER, HOLD_AFTER_EVENT};
use rigd::campaign::journal::Event;
use serde_json::Value;
use support::campaign::{journal_events as events, plan};
use support::daemon::{LIVENESS, Served, config, lines_of, rest_of, wait_line};
use support::process::{RIGD, rigd_output, sim_campaign_args};
use support::{repo, rig_configs, scratch};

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

/// SIGHUP and SIGINT stop the daemon as SIGTERM does (the CLI's stop signals): the held run is
/// stopped safely, the journal says the operator aborted it, the daemon exits 0.
#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn sighup_and_sigint_stop_the_daemon_safely_as_sigterm_does() {
    for name in ["HUP", "INT"] {
        let dir = scratch(&format!("sig{name}"));
        let plan = write_plan(&dir, false);
        // Held in original/step/run-01 (journal line 3, as in the SIGTERM test).
        let served = Served::start(&dir, &[(HOLD_AFTER_EVENT, "3")]);
        served.ok(&["start", plan.to_str().unwrap()]);
        let campaign = campaign_dir(&served.wait_held_in(RUNS[0]));
        assert_eq!(served.stop_by(name), Some(0), "SIG{name}");
        let evs = events(&campaign);
        assert!(
            matches!(
                evs[3],
                Event::Operator {
                    action: rigd::campaign::OperatorAction::Abort
                }
            ),
            "SIG{name}: {evs:?}"
        );
        assert!(
            matches!(
                evs.last(),
                Some(Event::StoppedByOperator { immediate: true })
            ),
            "SIG{name}: {evs:?}"
        );
    }
}

/// Finding 6: a finished campaign is not verified again when the daemon starts. One whose
/// recording was damaged after it finished would be found out by a checksum of its recordings
/// (the run redone on resume): the daemon does not offer it, so it did not checksum them. Once
/// its journal no longer says it is done, the same folder is inspected, recordings and all.
#[test]
fn a_finished_campaigns_recordings_are_not_read_at_start() {
    let dir = scratch("finished");
    let plan = write_plan(&dir, false);
    let state = dir.join("state");
    let out = state.join("campaigns");
    let run = sim_campaign_args(plan.to_str().unwrap(), out.to_str().unwrap());
    let (code, _, err) = rigd_output(&[&run[..], &["--no-report"]].concat());
    assert_eq!(code, 0, "{err}");
    let campaign = support::campaign::the_campaign(&state);
    assert!(matches!(
        events(&campaign).last(),
        Some(Event::CampaignDone { .. })
    ));
    // Damage a recording: its sha256 no longer is the journal's.
    let recording = campaign.join(format!("runs/{}.mcap", RUNS[0]));
    let mut bytes = std::fs::read(&recording).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0xff;
    std::fs::write(&recording, bytes).unwrap();

    let served = Served::start(&dir, &[]);
    let status = served.status();
    assert_eq!(status["interrupted"], Value::Null, "{status:#}");

    // The journal without its `campaign_done` line: unfinished, so inspected, and the damaged
    // recording is found (that run is to be made again, the file moved aside first).
    let journal = campaign.join("journal.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.contains("\"campaign_done\""))
        .collect();
    std::fs::write(&journal, kept.join("\n") + "\n").unwrap();
    let status = served.status();
    let interrupted = &status["interrupted"];
    assert_eq!(interrupted["completed_runs"], 3, "{status:#}");
    assert!(
        interrupted["detail"]
            .as_str()
            .unwrap()
            .contains("moved aside first"),
        "{status:#}"
    );
    assert_eq!(served.terminate(), Some(0));
}

/// Finding 1: a plan naming a FIFO or `/dev/zero` as its rig config, a suspension or a drive file
/// is refused at once (422, naming the field and saying what the file is), and the daemon answers
/// throughout.
#[test]
fn plans_naming_a_fifo_or_a_device_are_refused_at_once() {
    let dir = scratch("special");
    let served = Served::start(&dir, &[]);
    let fifo = dir.join("fifo.toml");
    nix::unistd::mkfifo(&fifo, nix::sys::stat::Mode::S_IRWXU).unwrap();
    let plan = write_plan(&dir, true);
    let text = std::fs::read_to_string(&plan).unwrap();
    let rig_line = text.lines().find(|l| l.starts_with("rig = ")).unwrap();
    let suspension = text
        .lines()
        .find(|l| l.starts_with("suspension = "))
        .unwrap();
    let replay = "[excitations.drive]\nkind = \"replay\"\n";
    for (name, special, what) in [
        ("rig-fifo", fifo.as_path(), "a FIFO"),
        (
            "suspension-zero",
            Path::new("/dev/zero"),
            "a character device",
        ),
        ("drive-fifo", fifo.as_path(), "a FIFO"),
    ] {
        let named = format!("\"{}\"", special.display());
        let bad = if name.starts_with("rig") {
            text.replace(rig_line, &format!("rig = {named}"))
        } else if name.starts_with("suspension") {
            text.replace(suspension, &format!("suspension = {named}"))
        } else {
            format!("{text}{replay}file = {named}\n")
        };
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, bad).unwrap();
        let out = served.client(&["start", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains("422"), "{name}: {err}");
        assert!(
            err.contains(&format!("not a regular file ({what})")),
            "{name}: {err}"
        );
        assert_eq!(served.status()["campaign"], Value::Null);
    }
    assert_eq!(served.terminate(), Some(0));
}

/// Finding 1: an error about a file the client may not read says which file the plan names and
/// what it should be, not what is in it; to the daemon's own uid the loader's message is given in
/// full. Needs root, to run the client as another uid.
#[test]
fn a_file_the_client_may_not_read_is_named_not_quoted() {
    use std::os::unix::fs::PermissionsExt;
    use std::os::unix::process::CommandExt;
    if !nix::unistd::geteuid().is_root() {
        eprintln!("not root: cannot run a client as another uid; the check is skipped");
        return;
    }
    let dir = scratch("secret");
    let mode = |p: &Path, m: u32| {
        std::fs::set_permissions(p, std::fs::Permissions::from_mode(m)).unwrap();
    };
    mode(&dir, 0o755);
    // A file of the daemon's uid that others may not read, as /etc/shadow is root's.
    let secret = dir.join("secret.toml");
    std::fs::write(
        &secret,
        "api_key = \"hunter2\"\n[variant]\nname = \"original\"\n",
    )
    .unwrap();
    mode(&secret, 0o600);
    let plan = write_plan(&dir, true);
    let text = std::fs::read_to_string(&plan).unwrap();
    let first = text
        .lines()
        .find(|l| l.starts_with("suspension = "))
        .unwrap();
    std::fs::write(
        &plan,
        text.replace(first, &format!("suspension = \"{}\"", secret.display())),
    )
    .unwrap();
    mode(&plan, 0o644);
    // nogroup: the client (uid 65533, gid nogroup) may connect to the socket.
    let served = Served::start_with(&dir, &[], &["--socket-group", "nogroup"], |_| {});
    let out = Command::new(RIGD)
        .args(["start", plan.to_str().unwrap(), "--socket"])
        .arg(&served.socket)
        .uid(65533)
        .gid(65534)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("422"), "{err}");
    assert!(
        err.contains(&format!(
            "variants[0].suspension: `{}` is not a valid suspension file",
            secret.display()
        )),
        "{err}"
    );
    for content in ["api_key", "hunter2", "unknown field"] {
        assert!(
            !err.contains(content),
            "`{content}` told to another uid: {err}"
        );
    }
    // The daemon's own uid could read the file itself: told in full.
    let own = served.client(&["start", plan.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&own.stderr);
    assert!(err.contains("api_key"), "{err}");
    assert_eq!(served.terminate(), Some(0));
}

/// `method path` over the daemon's TCP listener (`addr`) with the bearer token `token`, by curl:
/// the answer's HTTP status and JSON body. `--max-time` is a liveness limit.
fn over_tcp(addr: &str, token: &str, method: &str, path: &str) -> (u16, Value) {
    let out = Command::new("curl")
        .args([
            "-s",
            "-o",
            "-",
            "-w",
            "\n%{http_code}",
            "-X",
            method,
            "--max-time",
        ])
        .arg(LIVENESS.as_secs().to_string())
        .arg("-H")
        .arg(format!("Authorization: Bearer {token}"))
        .arg(format!("http://{addr}{path}"))
        .stdin(Stdio::null())
        .output()
        .expect("curl runs (.ci/run installs it)");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let (body, code) = text.rsplit_once('\n').unwrap_or(("", &text));
    let code = code.trim().parse().unwrap_or(0);
    (code, serde_json::from_str(body).unwrap_or(Value::Null))
}

/// Finding 3: more idle connections than the daemon takes, on TCP and then on the Unix socket,
/// while a campaign runs under a descriptor limit they would exhaust (320: each flood alone is
/// more). The daemon takes its cap and leaves the rest in the listen backlog, so the campaign
/// completes (its recordings, journal and report get their descriptors) and the other listener
/// keeps answering; once the flood closes, the flooded listener answers again. (The daemon drops
/// an idle connection after 10 s and takes the next from the backlog: a flood of 320 keeps its
/// cap full for minutes, far longer than the test looks. The backlogs must hold the floods:
/// `net.core.somaxconn` >= 512, Linux's default is 4096.)
#[test]
fn a_connection_flood_neither_starves_the_campaign_nor_the_other_listener() {
    use std::os::unix::process::CommandExt;
    const LIMIT: u64 = 320;
    let dir = scratch("flood");
    let plan = write_plan(&dir, true);
    let token = "flood-test-token-0123456789";
    let token_file = dir.join("token");
    std::fs::write(&token_file, format!("{token}\n")).unwrap();
    let listen = [
        "--listen",
        "127.0.0.1:0",
        "--token-file",
        token_file.to_str().unwrap(),
    ];
    let served = Served::start_with(&dir, &[], &listen, |cmd| {
        // SAFETY: setrlimit is async-signal-safe; nothing else runs between fork and exec.
        unsafe {
            cmd.pre_exec(|| {
                use nix::sys::resource::{Resource, setrlimit};
                setrlimit(Resource::RLIMIT_NOFILE, LIMIT, LIMIT).map_err(std::io::Error::from)
            });
        }
    });
    let line = served.wait_stderr("TCP listener");
    let port: String = line[line.find("127.0.0.1:").expect("the bound address") + 10..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    let addr = format!("127.0.0.1:{port}");
    served.ok(&["start", plan.to_str().unwrap()]);
    let status = served.wait_awaiting("original", 0);
    let (unix_max, tcp_max) = (
        status["daemon"]["connections"]["unix"]["max"]
            .as_u64()
            .unwrap(),
        status["daemon"]["connections"]["tcp"]["max"]
            .as_u64()
            .unwrap(),
    );
    assert!(unix_max + tcp_max < LIMIT, "{status:#}");

    // TCP: more connections than the descriptor limit, none sending a byte.
    let flood: Vec<std::net::TcpStream> = (0..LIMIT + 50)
        .map(|_| std::net::TcpStream::connect(&addr).unwrap())
        .collect();
    served.wait_for("every TCP slot taken", |s| {
        s["daemon"]["connections"]["tcp"]["open"] == tcp_max
    });
    // The socket answers, and the campaign's first variant runs (recordings, journal).
    served.ok(&["confirm", "original"]);
    served.wait_awaiting("optimized", 2);
    drop(flood);
    // The TCP listener answers again once the flood has closed.
    let end = Instant::now() + LIVENESS;
    while over_tcp(&addr, token, "GET", "/status").0 != 200 {
        assert!(
            Instant::now() < end,
            "the TCP listener does not answer again"
        );
        std::thread::sleep(Duration::from_millis(50));
    }

    // The Unix socket: more connections than its cap; the campaign is steered over TCP meanwhile.
    let flood: Vec<std::os::unix::net::UnixStream> = (0..LIMIT)
        .map(|_| std::os::unix::net::UnixStream::connect(&served.socket).unwrap())
        .collect();
    let tcp_status = |what: &str, pred: &dyn Fn(&Value) -> bool| {
        let end = Instant::now() + LIVENESS;
        loop {
            let (code, s) = over_tcp(&addr, token, "GET", "/status");
            if code == 200 && pred(&s) {
                return s;
            }
            assert!(
                Instant::now() < end,
                "{what} not seen over TCP: {code} {s:#}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    tcp_status("every socket slot taken", &|s| {
        s["daemon"]["connections"]["unix"]["open"] == unix_max
    });
    let (code, said) = over_tcp(&addr, token, "POST", "/campaigns/current/confirm");
    assert_eq!(code, 200, "{said:#}");
    let ended = tcp_status("the campaign's end", &|s| s["campaign"]["active"] == false);
    assert_eq!(
        ended["campaign"]["outcome"]["result"], "completed",
        "{ended:#}"
    );
    assert!(campaign_dir(&ended).join("report/report.html").is_file());
    drop(flood);
    // The socket answers again.
    let status = served.status();
    assert_eq!(status["campaign"]["outcome"]["result"], "completed");
    assert_eq!(served.terminate(), Some(0));
}

fn evs_last(campaign: &Path) -> Option<Event> {
    events(campaign).pop()
}

/// `rigd <args>` without a daemon: exit code and stdout.
fn rigd_cli(args: &[&str]) -> (i32, String) {
    let (code, stdout, _) = rigd_output(args);
    (code, stdout)
}
