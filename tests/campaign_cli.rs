//! `rigd campaign ...` as a technician meets it: bad input refused with exit code 2 and a message
//! naming the file and place, `status` on a stopped campaign, a tampered folder refused.

mod support;

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};

use support::campaign::{journal_events, plan, the_campaign};
use support::process::{rigd_output as rigd, signal};
use support::scratch;

/// A 2 x 1 x 1 plan with short runs.
fn small_plan(dir: &Path) -> PathBuf {
    plan("cli")
        .settings("repeats = 1\nrest_s = 1.0\nexcitation_s = 1.0\nseed = 5\n")
        .excitations(
            "[excitations.step]\nkind = \"step\"\nheight_m = 0.02\nstart_s = 0.2\nrise_time_s = 0.1\n",
        )
        .write(dir.join("cli.toml"))
}

/// `rigd campaign run <plan> --sim --no-report --out <dir>/campaigns <flags>`, to its end.
fn campaign_run(plan: &Path, dir: &Path, flags: &[&str]) -> (i32, String, String) {
    let (plan, out) = (plan.to_str().unwrap(), dir.join("campaigns"));
    let mut args = vec!["campaign", "run", plan, "--sim", "--no-report", "--out"];
    args.push(out.to_str().unwrap());
    args.extend(flags);
    rigd(&args)
}

/// `rigd campaign <verb and flags> <folder>` to its end: exit code, stdout, stderr.
fn rigd_campaign(verb_and_flags: &[&str], folder: &Path) -> (i32, String, String) {
    let mut args = vec!["campaign"];
    args.extend(verb_and_flags);
    args.push(folder.to_str().unwrap());
    rigd(&args)
}

/// A child's stderr, line by line.
type StderrLines = std::io::Lines<std::io::BufReader<std::process::ChildStderr>>;

/// `rigd campaign run <plan> --sim --yes --no-report --out <dir>/campaigns` spawned with the
/// test hook `hook` (variable, value) set, once it has said `marker` on stderr: the child and the
/// rest of its stderr.
fn spawn_until(plan: &Path, dir: &Path, hook: (&str, &str), marker: &str) -> (Child, StderrLines) {
    let mut child = support::process::rigd()
        .args(["campaign", "run"])
        .arg(plan)
        .args(["--sim", "--yes", "--no-report", "--out"])
        .arg(dir.join("campaigns"))
        .env(hook.0, hook.1)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = std::io::BufReader::new(child.stderr.take().unwrap()).lines();
    wait_for_line(&mut lines, marker);
    (child, lines)
}

#[test]
fn a_bad_plan_is_refused_with_its_place() {
    let dir = scratch("bad-plan");
    let plan = dir.join("bad.toml");
    std::fs::write(
        &plan,
        "[campaign]\nname = \"x\"\nrig = \"nowhere.toml\"\nseed = 1\nrepeats = 0\n",
    )
    .unwrap();
    let (code, _, err) = rigd(&["campaign", "run", plan.to_str().unwrap(), "--sim", "--yes"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("bad.toml:5:1: campaign.repeats"), "{err}");
    assert!(
        !dir.join("campaigns").exists(),
        "nothing is created for a bad plan"
    );
}

#[test]
fn yes_is_only_for_the_simulated_bench() {
    let dir = scratch("yes");
    let plan = small_plan(&dir);
    let (code, _, err) = rigd(&["campaign", "run", plan.to_str().unwrap(), "--yes"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--sim"), "{err}");
}

#[test]
fn no_input_to_confirm_with_stops_the_campaign() {
    // On the simulated bench without --yes and with confirm = true, the prompt meets a closed
    // stdin: the campaign stops before any run, as the operator would have stopped it.
    let dir = scratch("prompt");
    let plan = small_plan(&dir);
    let (code, _, err) = campaign_run(&plan, &dir, &[]);
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("Fit the `original` suspension"), "{err}");
    assert!(err.contains("stdin closed"), "{err}");
    let campaign = the_campaign(&dir);
    let (code, status, err) = rigd_campaign(&["status"], &campaign);
    assert_eq!(code, 0, "{err}");
    assert!(
        status
            .contains("2 runs: 0 done and verified, 0 skipped, 2 to make; stopped by the operator"),
        "{status}"
    );
    assert!(
        status.contains("next run: original/step/run-01"),
        "{status}"
    );
}

#[test]
fn run_status_resume_and_a_tampered_folder() {
    let dir = scratch("flow");
    let plan = small_plan(&dir);
    let (code, _, err) = campaign_run(&plan, &dir, &["--yes"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("done: 2 runs completed, 0 skipped"), "{err}");
    assert!(
        err.contains("original/step/run-01 done: RMS body acc."),
        "{err}"
    );
    let campaign = the_campaign(&dir);

    let (code, status, _) = rigd_campaign(&["status"], &campaign);
    assert_eq!(code, 0);
    assert!(
        status.contains("2 runs: 2 done and verified, 0 skipped, 0 to make; done"),
        "{status}"
    );
    let (code, json, _) = rigd_campaign(&["status", "--json"], &campaign);
    assert_eq!(code, 0);
    let json: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(json["completed"].as_array().unwrap().len(), 2);
    assert_eq!(json["state"], "done");

    // Resuming a done campaign does nothing and says so.
    let (code, _, err) = rigd_campaign(&["resume", "--yes", "--no-report"], &campaign);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("done: 2 runs completed"), "{err}");

    // A recording that lost its checksum is redone on resume; the changed file is kept aside.
    let rec = campaign.join("runs/optimized/step/run-01.mcap");
    let mut bytes = std::fs::read(&rec).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0xff;
    std::fs::write(&rec, &bytes).unwrap();
    let (_, status, _) = rigd_campaign(&["status"], &campaign);
    assert!(
        status.contains("resume would note: optimized/step/run-01: its recording's sha256"),
        "{status}"
    );
    let (code, _, err) = rigd_campaign(&["resume", "--yes", "--no-report"], &campaign);
    assert_eq!(code, 0, "{err}");
    assert!(
        campaign
            .join("runs/optimized/step/run-01.mcap.corrupt-1")
            .is_file()
    );
    let (_, status, _) = rigd_campaign(&["status"], &campaign);
    assert!(status.contains("2 done and verified"), "{status}");

    // An edited frozen plan is refused.
    let frozen = campaign.join("plan.toml");
    let text = std::fs::read_to_string(&frozen).unwrap();
    std::fs::write(&frozen, text.replace("rest_s = 1.0", "rest_s = 2.0")).unwrap();
    let (code, _, err) = rigd_campaign(&["resume", "--yes"], &campaign);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("frozen plan was changed"), "{err}");

    let (code, _, err) = rigd_campaign(&["status"], &dir);
    assert_eq!(code, 2);
    assert!(err.contains("not a campaign folder"), "{err}");
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn a_campaign_runs_in_one_process_at_a_time() {
    use rigd::campaign::hooks::{FREEZE_AFTER_EVENT, FROZEN_MARKER};
    let dir = scratch("busy");
    let plan = small_plan(&dir);
    let (mut child, _stderr) = spawn_until(&plan, &dir, (FREEZE_AFTER_EVENT, "3"), FROZEN_MARKER);
    let campaign = the_campaign(&dir);
    let (code, status, _) = rigd_campaign(&["status"], &campaign);
    assert_eq!(code, 0);
    assert!(
        status.contains("running (another rigd process holds its journal)"),
        "{status}"
    );
    let (code, _, err) = rigd_campaign(&["resume", "--yes"], &campaign);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("another rigd process holds this campaign's journal"),
        "{err}"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    // Once it is gone, the campaign can be taken over.
    let (_, status, _) = rigd_campaign(&["status"], &campaign);
    assert!(
        status.contains("interrupted (killed): resume it"),
        "{status}"
    );
}

/// Sends SIGINT (Ctrl-C) to a child by its pid.
fn ctrl_c(child: &Child) {
    signal(child, "INT");
}

/// Starts a simulated campaign (virtual time, 2 variants x 10 repeats) held, through the test
/// hook `RIGD_TEST_HOLD_AFTER_EVENT=<hold>`, right after journal line 6 (1 campaign_started,
/// 2 variant_confirmed, 3 run_started, 4 run_done, 5 rest_started, 6 run_started of
/// original/step/run-02), and waits for it to say it is held: its clock stands still there until
/// the operator's request(s), so the signals land mid-run however slow the machine.
fn start_held_in_a_run(dir: &Path, hold: &str) -> (Child, StderrLines) {
    use rigd::campaign::hooks::{HELD_MARKER, HOLD_AFTER_EVENT};
    let plan = small_plan(dir);
    // More repeats, so that the campaign has runs left when it stops.
    let text = std::fs::read_to_string(&plan)
        .unwrap()
        .replace("repeats = 1", "repeats = 10");
    std::fs::write(&plan, text).unwrap();
    spawn_until(&plan, dir, (HOLD_AFTER_EVENT, hold), HELD_MARKER)
}

/// Reads stderr up to the first line containing `marker`; the lines read, that one last. The
/// end of stderr before it is a failure (the process ended without saying it).
fn wait_for_line(lines: &mut StderrLines, marker: &str) -> Vec<String> {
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

/// The journal's sixth line is where the campaign was held: the start of original/step/run-02.
fn assert_held_in_run_02(events: &[rigd::campaign::Event]) {
    assert!(
        matches!(
            &events[5],
            rigd::campaign::Event::RunStarted { run, .. } if run == "original/step/run-02"
        ),
        "{events:#?}"
    );
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn ctrl_c_once_finishes_the_run_then_stops() {
    use rigd::campaign::{Event, OperatorAction};
    let dir = scratch("ctrl-c-once");
    let (mut child, lines) = start_held_in_a_run(&dir, "6");
    ctrl_c(&child);
    let rest: Vec<String> = lines.map(|l| l.unwrap()).collect();
    assert_eq!(child.wait().unwrap().code(), Some(130), "{rest:?}");
    let text = rest.join("\n");
    assert!(text.contains("Ctrl-C: the current run finishes"), "{text}");
    let events = journal_events(&the_campaign(&dir));
    assert_held_in_run_02(&events);
    // The Ctrl-C came mid-run: journaled right after the run's start, the run finished after it.
    assert!(
        matches!(
            events[6],
            Event::Operator {
                action: OperatorAction::Stop
            }
        ),
        "{events:#?}"
    );
    assert!(
        matches!(&events[7], Event::RunDone { run, .. } if run == "original/step/run-02"),
        "{events:#?}"
    );
    assert!(
        matches!(
            events.last(),
            Some(Event::StoppedByOperator { immediate: false })
        ),
        "{events:?}"
    );
    assert_eq!(events.len(), 9, "{events:#?}");
    // Every run started was finished: none was cut short.
    let started = events
        .iter()
        .filter(|e| matches!(e, Event::RunStarted { .. }))
        .count();
    let done = events
        .iter()
        .filter(|e| matches!(e, Event::RunDone { .. }))
        .count();
    assert!(
        done == 2 && done == started,
        "{started} started, {done} done"
    );
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn ctrl_c_twice_stops_at_once() {
    use rigd::campaign::{Event, OperatorAction};
    let dir = scratch("ctrl-c-twice");
    // Held until the operator's second request: both Ctrl-Cs land in the same instant of the run.
    let (mut child, mut lines) = start_held_in_a_run(&dir, "6:2");
    ctrl_c(&child);
    // The second Ctrl-C once the first has been journaled: two signals sent back to back may be
    // delivered as one (a pending signal is not queued twice), and two requests read at once are
    // journaled as one.
    let mut rest = wait_for_line(&mut lines, "operator: stop at the end of this run");
    assert!(
        rest.join("\n").contains("Ctrl-C: the current run finishes"),
        "{rest:?}"
    );
    ctrl_c(&child);
    rest.extend(lines.map(|l| l.unwrap()));
    assert_eq!(child.wait().unwrap().code(), Some(130), "{rest:?}");
    assert!(
        rest.join("\n")
            .contains("stopping the current run safely now"),
        "{rest:?}"
    );
    let campaign = the_campaign(&dir);
    let events = journal_events(&campaign);
    assert_held_in_run_02(&events);
    assert!(
        matches!(
            events[6..8],
            [
                Event::Operator {
                    action: OperatorAction::Stop
                },
                Event::Operator {
                    action: OperatorAction::Abort
                }
            ]
        ),
        "{events:#?}"
    );
    // The signals landed in run-02: it was stopped, its recording kept aside, and resume makes
    // it again.
    let Some(Event::StoppedByOperator { immediate: true }) = events.last() else {
        panic!("{events:#?}")
    };
    let Event::RunFailed {
        run,
        file: Some(file),
        ..
    } = &events[8]
    else {
        panic!("{events:#?}")
    };
    assert_eq!(run, "original/step/run-02");
    assert_eq!(events.len(), 10, "{events:#?}");
    assert!(
        file.contains(".mcap.stopped-1") && campaign.join(file).is_file(),
        "{file}"
    );
    let (_, status, _) = rigd_campaign(&["status"], &campaign);
    assert!(status.contains(&format!("next run: {run}")), "{status}");
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn sigterm_and_sighup_stop_the_current_run_safely_now() {
    // Issue 15, finding 4: SIGTERM and SIGHUP ended the process at once (exit 143/129), leaving
    // the actuator to its watchdog and the run's recording and journal unclosed.
    use rigd::campaign::{Event, OperatorAction};
    for (name, signal_name) in [("TERM", "SIGTERM"), ("HUP", "SIGHUP")] {
        let dir = scratch(&format!("sig{name}"));
        let (mut child, lines) = start_held_in_a_run(&dir, "6");
        signal(&child, name);
        let rest: Vec<String> = lines.map(|l| l.unwrap()).collect();
        assert_eq!(child.wait().unwrap().code(), Some(130), "{rest:?}");
        let text = rest.join("\n");
        assert!(
            text.contains(&format!(
                "{signal_name}: stopping the current run safely now"
            )),
            "{text}"
        );
        let events = journal_events(&the_campaign(&dir));
        assert_held_in_run_02(&events);
        assert!(
            matches!(
                events[6],
                Event::Operator {
                    action: OperatorAction::Abort
                }
            ),
            "{events:#?}"
        );
        assert!(
            matches!(&events[7], Event::RunFailed { run, file: Some(_), .. } if run == "original/step/run-02"),
            "{events:#?}"
        );
        assert!(
            matches!(
                events.last(),
                Some(Event::StoppedByOperator { immediate: true })
            ),
            "{events:#?}"
        );
    }
}
