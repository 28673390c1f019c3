//! `rigd campaign ...` as a technician meets it: bad input refused with exit code 2 and a message
//! naming the file and place, `status` on a stopped campaign, a tampered folder refused.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};

use rigd::campaign::{Event, OperatorAction};
use support::campaign::{journal_events, plan, the_campaign};
use support::process::{StderrLines, rigd_output as rigd, signal, stderr_lines, wait_for_line};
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

/// `text` says `words`, else the test fails showing all of it.
#[track_caller]
fn assert_says(text: &str, words: &str) {
    assert!(text.contains(words), "no `{words}` in:\n{text}");
}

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
    let mut lines = stderr_lines(&mut child);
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
    assert_says(&err, "bad.toml:5:1: campaign.repeats");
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
    assert_says(&err, "--sim");
}

#[test]
fn no_input_to_confirm_with_stops_the_campaign() {
    // On the simulated bench without --yes and with confirm = true, the prompt meets a closed
    // stdin: the campaign stops before any run, as the operator would have stopped it.
    let dir = scratch("prompt");
    let plan = small_plan(&dir);
    let (code, _, err) = campaign_run(&plan, &dir, &[]);
    assert_eq!(code, 130, "{err}");
    assert_says(&err, "Fit the `original` suspension");
    assert_says(&err, "stdin closed");
    let campaign = the_campaign(&dir);
    let (code, status, err) = rigd_campaign(&["status"], &campaign);
    assert_eq!(code, 0, "{err}");
    assert_says(
        &status,
        "2 runs: 0 done and verified, 0 skipped, 2 to make; stopped by the operator",
    );
    assert_says(&status, "next run: original/step/run-01");
}

#[test]
fn run_status_resume_and_a_tampered_folder() {
    let dir = scratch("flow");
    let plan = small_plan(&dir);
    let (code, _, err) = campaign_run(&plan, &dir, &["--yes"]);
    assert_eq!(code, 0, "{err}");
    assert_says(&err, "done: 2 runs completed, 0 skipped");
    assert_says(&err, "original/step/run-01 done: RMS body acc.");
    let campaign = the_campaign(&dir);

    let (code, status, _) = rigd_campaign(&["status"], &campaign);
    assert_eq!(code, 0);
    assert_says(
        &status,
        "2 runs: 2 done and verified, 0 skipped, 0 to make; done",
    );
    let (code, json, _) = rigd_campaign(&["status", "--json"], &campaign);
    assert_eq!(code, 0);
    let json: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(json["completed"].as_array().unwrap().len(), 2);
    assert_eq!(json["state"], "done");

    // Resuming a done campaign does nothing and says so.
    let (code, _, err) = rigd_campaign(&["resume", "--yes", "--no-report"], &campaign);
    assert_eq!(code, 0, "{err}");
    assert_says(&err, "done: 2 runs completed");

    // A recording that lost its checksum is redone on resume; the changed file is kept aside.
    let rec = campaign.join("runs/optimized/step/run-01.mcap");
    let mut bytes = std::fs::read(&rec).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0xff;
    std::fs::write(&rec, &bytes).unwrap();
    let (_, status, _) = rigd_campaign(&["status"], &campaign);
    assert_says(
        &status,
        "resume would note: optimized/step/run-01: its recording's sha256",
    );
    let (code, _, err) = rigd_campaign(&["resume", "--yes", "--no-report"], &campaign);
    assert_eq!(code, 0, "{err}");
    assert!(
        campaign
            .join("runs/optimized/step/run-01.mcap.corrupt-1")
            .is_file()
    );
    let (_, status, _) = rigd_campaign(&["status"], &campaign);
    assert_says(&status, "2 done and verified");

    // An edited frozen plan is refused.
    let frozen = campaign.join("plan.toml");
    let text = std::fs::read_to_string(&frozen).unwrap();
    std::fs::write(&frozen, text.replace("rest_s = 1.0", "rest_s = 2.0")).unwrap();
    let (code, _, err) = rigd_campaign(&["resume", "--yes"], &campaign);
    assert_eq!(code, 2, "{err}");
    assert_says(&err, "frozen plan was changed");

    let (code, _, err) = rigd_campaign(&["status"], &dir);
    assert_eq!(code, 2);
    assert_says(&err, "not a campaign folder");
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
    assert_says(&status, "running (another rigd process holds its journal)");
    let (code, _, err) = rigd_campaign(&["resume", "--yes"], &campaign);
    assert_eq!(code, 2, "{err}");
    assert_says(&err, "another rigd process holds this campaign's journal");
    child.kill().unwrap();
    child.wait().unwrap();
    // Once it is gone, the campaign can be taken over.
    let (_, status, _) = rigd_campaign(&["status"], &campaign);
    assert_says(&status, "interrupted (killed): resume it");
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

/// What a campaign held in run-02 and stopped there by the operator left: what it said on stderr
/// after the hold, its folder and its journal. Checked for what every such stop has: exit code
/// 130, the journal's sixth line the start of original/step/run-02 (where it was held), and a last
/// line `stopped_by_operator` with `immediate` as given.
struct Stopped {
    stderr: String,
    campaign: PathBuf,
    events: Vec<Event>,
}

impl Stopped {
    /// Reads the rest of the child's stderr (after `read`) to its exit and checks the stop.
    fn check(
        mut child: Child,
        lines: StderrLines,
        mut read: Vec<String>,
        dir: &Path,
        immediate: bool,
    ) -> Stopped {
        read.extend(lines.map(|l| l.unwrap()));
        assert_eq!(child.wait().unwrap().code(), Some(130), "{read:?}");
        let campaign = the_campaign(dir);
        let events = journal_events(&campaign);
        assert!(
            matches!(&events[5], Event::RunStarted { run, .. } if run == "original/step/run-02"),
            "{events:#?}"
        );
        assert_eq!(
            events.last(),
            Some(&Event::StoppedByOperator { immediate }),
            "{events:#?}"
        );
        let stderr = read.join("\n");
        Stopped {
            stderr,
            campaign,
            events,
        }
    }

    /// How many lines of the journal `is` picks.
    fn count(&self, is: fn(&Event) -> bool) -> usize {
        self.events.iter().filter(|e| is(e)).count()
    }
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn ctrl_c_once_finishes_the_run_then_stops() {
    let dir = scratch("ctrl-c-once");
    let (child, lines) = start_held_in_a_run(&dir, "6");
    ctrl_c(&child);
    let stop = Stopped::check(child, lines, Vec::new(), &dir, false);
    assert_says(&stop.stderr, "Ctrl-C: the current run finishes");
    // The Ctrl-C came mid-run: journaled right after the run's start, the run finished after it.
    let events = &stop.events;
    assert_eq!(
        events[6],
        Event::Operator {
            action: OperatorAction::Stop
        },
        "{events:#?}"
    );
    assert!(
        matches!(&events[7], Event::RunDone { run, .. } if run == "original/step/run-02"),
        "{events:#?}"
    );
    assert_eq!(events.len(), 9, "{events:#?}");
    // Every run started was finished: none was cut short.
    let started = stop.count(|e| matches!(e, Event::RunStarted { .. }));
    let done = stop.count(|e| matches!(e, Event::RunDone { .. }));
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
    let dir = scratch("ctrl-c-twice");
    // Held until the operator's second request: both Ctrl-Cs land in the same instant of the run.
    let (child, mut lines) = start_held_in_a_run(&dir, "6:2");
    ctrl_c(&child);
    // The second Ctrl-C once the first has been journaled: two signals sent back to back may be
    // delivered as one (a pending signal is not queued twice), and two requests read at once are
    // journaled as one.
    let read = wait_for_line(&mut lines, "operator: stop at the end of this run");
    assert_says(&read.join("\n"), "Ctrl-C: the current run finishes");
    ctrl_c(&child);
    let stop = Stopped::check(child, lines, read, &dir, true);
    assert_says(&stop.stderr, "stopping the current run safely now");
    let events = &stop.events;
    let requests =
        [OperatorAction::Stop, OperatorAction::Abort].map(|action| Event::Operator { action });
    assert_eq!(events[6..8], requests, "{events:#?}");
    // The signals landed in run-02: it was stopped, its recording kept aside, and resume makes
    // it again.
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
        file.contains(".mcap.stopped-1") && stop.campaign.join(file).is_file(),
        "{file}"
    );
    let (_, status, _) = rigd_campaign(&["status"], &stop.campaign);
    assert_says(&status, &format!("next run: {run}"));
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn sigterm_and_sighup_stop_the_current_run_safely_now() {
    // Issue 15, finding 4: SIGTERM and SIGHUP ended the process at once (exit 143/129), leaving
    // the actuator to its watchdog and the run's recording and journal unclosed.
    for (name, signal_name) in [("TERM", "SIGTERM"), ("HUP", "SIGHUP")] {
        let dir = scratch(&format!("sig{name}"));
        let (child, lines) = start_held_in_a_run(&dir, "6");
        signal(&child, name);
        let stop = Stopped::check(child, lines, Vec::new(), &dir, true);
        assert_says(
            &stop.stderr,
            &format!("{signal_name}: stopping the current run safely now"),
        );
        let events = &stop.events;
        assert_eq!(
            events[6],
            Event::Operator {
                action: OperatorAction::Abort
            },
            "{events:#?}"
        );
        assert!(
            matches!(&events[7], Event::RunFailed { run, file: Some(_), .. } if run == "original/step/run-02"),
            "{events:#?}"
        );
    }
}
