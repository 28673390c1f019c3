//! Kill tests: the real `rigd` binary runs a small campaign on the simulated bench in virtual
//! time (2 variants x 2 excitations x 2 repeats, short runs, short rests) and is SIGKILLed at
//! chosen points (right after a journal line, mid-run, mid-rest, in the middle of a journal
//! write) and at random times, then resumed (and killed again) until it completes. Every such
//! campaign must end with exactly one completed recording per planned run, nothing lost or
//! duplicated, and the same metrics and sensor samples, bit for bit, as an uninterrupted
//! campaign with the same seeds.
//!
//! The chosen points use the binary's hidden test hooks (`rigd::campaign::hooks`): the process
//! freezes there and says so on stderr, and the test sends SIGKILL (`Child::kill`).

mod support;

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use rigd::campaign::hooks::{FREEZE_AFTER_EVENT, FROZEN_MARKER, TEAR_EVENT};
use rigd::campaign::journal::{self, Event};
use rigd::record::{Recording, SensorSample};
use support::campaign::{ROAD_D_EXCITATION, RUNS_2X2X2, the_campaign};
use support::scratch;

/// The small plan, written once per test folder.
fn plan(dir: &Path) -> PathBuf {
    let settings = "repeats = 2\nrest_s = 5.0\nexcitation_s = 1.5\nconfirm = true\n\
                    on_failure = \"stop\"\nseed = 99\n";
    let step = "[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nstart_s = 0.3\n\
                rise_time_s = 0.1\n\n";
    support::campaign::plan("kill")
        .settings(settings)
        .excitations(&format!("{step}{ROAD_D_EXCITATION}"))
        .write(dir.join("kill.toml"))
}

/// `rigd`, its stderr piped for the hooks' markers.
fn rigd() -> Command {
    let mut cmd = support::process::rigd();
    cmd.stdout(Stdio::null()).stderr(Stdio::piped());
    cmd
}

fn start_cmd(dir: &Path) -> Command {
    let mut cmd = rigd();
    cmd.args(["campaign", "run", "--sim", "--yes", "--no-report", "--out"])
        .arg(dir.join("campaigns"))
        .arg(plan(dir));
    cmd
}

fn resume_cmd(campaign: &Path) -> Command {
    let mut cmd = rigd();
    cmd.args(["campaign", "resume", "--yes", "--no-report"])
        .arg(campaign);
    cmd
}

/// Runs to the end; returns the exit code and stderr.
fn finish(mut cmd: Command) -> (i32, String) {
    let out = cmd.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs until the process freezes at its hook, then SIGKILLs it. Panics if it ends first.
fn kill_when_frozen(mut cmd: Command, env: (&str, &str)) {
    let mut child = cmd.env(env.0, env.1).spawn().unwrap();
    let stderr = child.stderr.take().unwrap();
    let mut seen = String::new();
    for line in BufReader::new(stderr).lines() {
        let line = line.unwrap();
        seen.push_str(&line);
        seen.push('\n');
        if line.starts_with(FROZEN_MARKER) {
            child.kill().unwrap();
            child.wait().unwrap();
            return;
        }
    }
    let status = child.wait().unwrap();
    panic!(
        "{}={}: the process ended ({status}) before freezing:\n{seen}",
        env.0, env.1
    );
}

/// SIGKILLs the process after `after` of wall time, if it is still running; true if killed.
fn kill_after(mut child: Child, after: Duration) -> bool {
    let deadline = Instant::now() + after;
    while Instant::now() < deadline {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let killed = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    child.wait().unwrap();
    killed
}

/// Resumes the campaign, which must then complete.
fn resume_to_end(campaign: &Path) {
    let (code, err) = finish(resume_cmd(campaign));
    assert_eq!(code, 0, "resume failed:\n{err}");
}

/// What a finished campaign folder holds, per run: the metrics journaled with its (last)
/// run_done and the sensor samples of its recording.
struct Result {
    metrics: BTreeMap<String, Option<Box<rig_core::metrics::RunMetrics>>>,
    samples: BTreeMap<String, Vec<SensorSample>>,
}

fn check_and_read(campaign: &Path) -> Result {
    let parsed = journal::read(&campaign.join("journal.jsonl")).unwrap();
    assert!(
        parsed.torn.is_none(),
        "a finished campaign has no torn line"
    );
    assert!(matches!(
        parsed.entries.last().map(|e| &e.event),
        Some(Event::CampaignDone {
            completed: 8,
            skipped: 0
        })
    ));
    let mut metrics = BTreeMap::new();
    let mut sha = BTreeMap::new();
    for e in &parsed.entries {
        if let Event::RunDone {
            run,
            sha256,
            metrics: m,
            ..
        } = &e.event
        {
            // A run is done again only after its recording was lost; here none is.
            assert!(
                metrics.insert(run.clone(), m.clone()).is_none(),
                "{run} completed twice"
            );
            sha.insert(run.clone(), sha256.clone());
        }
    }
    assert_eq!(metrics.keys().collect::<Vec<_>>(), {
        let mut r = RUNS_2X2X2.to_vec();
        r.sort();
        r
    });
    let mut samples = BTreeMap::new();
    for run in RUNS_2X2X2 {
        let (variant_excitation, stem) = run.rsplit_once('/').unwrap();
        let folder = campaign.join("runs").join(variant_excitation);
        let names: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        let completed: Vec<&String> = names
            .iter()
            .filter(|n| **n == format!("{stem}.mcap"))
            .collect();
        assert_eq!(completed.len(), 1, "{run}: {names:?}");
        // Whatever else is there was moved aside, never left in the way.
        for n in names
            .iter()
            .filter(|n| n.starts_with(stem) && **n != format!("{stem}.mcap"))
        {
            assert!(n.contains(".mcap.interrupted-"), "{run}: unexpected {n}");
        }
        let path = folder.join(format!("{stem}.mcap"));
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(
            rigd::campaign::folder::sha256_hex(&bytes),
            sha[run],
            "{run}: checksum"
        );
        let recording = Recording::open(&path).unwrap();
        assert!(recording.is_complete(), "{run}: recording not finished");
        samples.insert(
            run.to_string(),
            recording.sensors.iter().map(|s| s.msg).collect(),
        );
    }
    Result { metrics, samples }
}

/// Where two finished campaigns differ (nothing, if they are the same bit for bit).
fn differences(reference: &Result, other: &Result) -> Vec<String> {
    let mut out = Vec::new();
    for run in RUNS_2X2X2 {
        if reference.metrics[run] != other.metrics[run] {
            out.push(format!("{run}: metrics differ"));
        }
        let (a, b) = (&reference.samples[run], &other.samples[run]);
        if a != b {
            out.push(format!(
                "{run}: sensor samples differ ({} vs {} samples)",
                a.len(),
                b.len()
            ));
        }
    }
    out
}

fn same_as_reference(reference: &Result, other: &Result, what: &str) {
    let diff = differences(reference, other);
    assert!(diff.is_empty(), "{what}: {diff:?}");
}

/// What a kill must have left for resume to deal with, checked after the campaign completed.
enum Evidence {
    /// A file moved aside, relative to the campaign folder.
    MovedAside(&'static str),
    /// A journal note containing this.
    Note(&'static str),
    /// The resumed session rested until the very end the killed one had journaled.
    SameRestEnd,
    /// Nothing to clean up: no note, nothing moved.
    Clean,
}

fn check_evidence(campaign: &Path, evidence: &Evidence, name: &str) {
    let entries = journal::read(&campaign.join("journal.jsonl"))
        .unwrap()
        .entries;
    let resumed_at = entries
        .iter()
        .position(|e| matches!(e.event, Event::CampaignResumed { .. }))
        .unwrap_or_else(|| panic!("{name}: the campaign was never resumed"));
    let notes: Vec<&String> = entries
        .iter()
        .filter_map(|e| match &e.event {
            Event::Note { message } => Some(message),
            _ => None,
        })
        .collect();
    let moved = entries
        .iter()
        .filter(|e| matches!(e.event, Event::FileMovedAside { .. }))
        .count();
    match evidence {
        Evidence::MovedAside(file) => {
            assert!(
                campaign.join(file).is_file(),
                "{name}: {file} is not there; notes: {notes:?}"
            )
        }
        Evidence::Note(text) => assert!(
            notes.iter().any(|n| n.contains(text)),
            "{name}: no note with `{text}`: {notes:?}"
        ),
        Evidence::SameRestEnd => {
            let rest_ends = |entries: &[journal::Entry]| -> Vec<u64> {
                entries
                    .iter()
                    .filter_map(|e| match e.event {
                        Event::RestStarted { until, .. } => Some(until),
                        _ => None,
                    })
                    .collect()
            };
            let before = rest_ends(&entries[..resumed_at]);
            let after = rest_ends(&entries[resumed_at..]);
            assert_eq!(
                before.last(),
                after.first(),
                "{name}: the rest owed was not the one journaled"
            );
        }
        Evidence::Clean => assert!(
            notes.is_empty() && moved == 0,
            "{name}: {notes:?}, {moved} moved"
        ),
    }
}

/// One campaign killed at a hook and resumed to the end.
fn killed_at(name: &str, env: (&str, &str), evidence: &Evidence) -> Result {
    let dir = scratch(name);
    kill_when_frozen(start_cmd(&dir), env);
    let campaign = the_campaign(&dir);
    resume_to_end(&campaign);
    let result = check_and_read(&campaign);
    check_evidence(&campaign, evidence, name);
    let _ = std::fs::remove_dir_all(&dir);
    result
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn killed_anywhere_and_resumed_ends_like_an_uninterrupted_campaign() {
    let dir = scratch("reference");
    let (code, err) = finish(start_cmd(&dir));
    assert_eq!(code, 0, "{err}");
    let reference = check_and_read(&the_campaign(&dir));
    assert!(reference.metrics.values().all(|m| {
        m.as_ref()
            .is_some_and(|m| m.body_acceleration_rms_mps2 > 0.0)
    }));

    // Journal lines of the reference campaign: 1 campaign_started, 2 variant_confirmed,
    // 3 run_started, 4 run_done, 5 rest_started, 6 run_started, ...
    use Evidence::*;
    let cases: &[(&str, (&str, &str), Evidence)] = &[
        ("after-start", (FREEZE_AFTER_EVENT, "1"), Clean),
        (
            "after-run-started",
            (FREEZE_AFTER_EVENT, "3"),
            Note("original/step/run-01: interrupted mid-run; it left no recording"),
        ),
        (
            "mid-run",
            (FREEZE_AFTER_EVENT, "3+2.0"),
            MovedAside("runs/original/step/run-01.mcap.interrupted-1"),
        ),
        ("after-run-done", (FREEZE_AFTER_EVENT, "4"), Clean),
        ("mid-rest", (FREEZE_AFTER_EVENT, "5+2.5"), SameRestEnd),
        // The recording of run 2 was finished, but its run_done line never made it.
        (
            "torn-run-done",
            (TEAR_EVENT, "7"),
            MovedAside("runs/original/step/run-02.mcap.interrupted-1"),
        ),
        ("torn-rest", (TEAR_EVENT, "5"), Note("cut short")),
        (
            "mid-second-variant",
            (FREEZE_AFTER_EVENT, "24+1.0"),
            MovedAside("runs/optimized/road/run-02.mcap.interrupted-1"),
        ),
    ];
    for (name, env, evidence) in cases {
        let result = killed_at(name, *env, evidence);
        same_as_reference(&reference, &result, name);
    }
    // The comparison can fail: another base seed gives other sensor noise, hence other samples
    // and metrics in every run.
    let other_dir = scratch("other-seed");
    let plan_path = plan(&other_dir);
    let text = std::fs::read_to_string(&plan_path)
        .unwrap()
        .replace("seed = 99", "seed = 100");
    std::fs::write(&plan_path, text).unwrap();
    let mut cmd = rigd();
    cmd.args(["campaign", "run", "--sim", "--yes", "--no-report", "--out"])
        .arg(other_dir.join("campaigns"))
        .arg(&plan_path);
    assert_eq!(finish(cmd).0, 0);
    let other = check_and_read(&the_campaign(&other_dir));
    assert_eq!(differences(&reference, &other).len(), 2 * RUNS_2X2X2.len());
    let _ = std::fs::remove_dir_all(&other_dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn killed_again_while_resuming() {
    let dir = scratch("twice");
    kill_when_frozen(start_cmd(&dir), (FREEZE_AFTER_EVENT, "6+1.0"));
    let campaign = the_campaign(&dir);
    // The resumed process is killed mid-run too, then in the middle of writing a line.
    kill_when_frozen(resume_cmd(&campaign), (FREEZE_AFTER_EVENT, "4+0.5"));
    kill_when_frozen(resume_cmd(&campaign), (TEAR_EVENT, "5"));
    resume_to_end(&campaign);
    let result = check_and_read(&campaign);
    // Against its own reference, made in the same test for independence.
    let ref_dir = scratch("twice-reference");
    assert_eq!(finish(start_cmd(&ref_dir)).0, 0);
    let reference = check_and_read(&the_campaign(&ref_dir));
    same_as_reference(&reference, &result, "killed three times");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&ref_dir);
}

#[test]
#[cfg_attr(
    not(feature = "test-hooks"),
    ignore = "needs the test hooks: cargo test --features rigd/test-hooks"
)]
fn killed_at_random_times() {
    let dir = scratch("random-reference");
    let t0 = Instant::now();
    assert_eq!(finish(start_cmd(&dir)).0, 0);
    let campaign_ms = t0.elapsed().as_millis() as u64;
    let reference = check_and_read(&the_campaign(&dir));
    // Wall-clock kill times spread over a whole campaign's wall time, from a fixed splitmix
    // sequence so that a failure can be replayed (the wall time itself varies with the load).
    let mut state = 0x5EED_u64;
    let mut next_ms = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) % campaign_ms.max(1)
    };
    for round in 0..3 {
        let dir = scratch(&format!("random-{round}"));
        let child = start_cmd(&dir).spawn().unwrap();
        kill_after(child, Duration::from_millis(next_ms()));
        let Some(campaign) = std::fs::read_dir(dir.join("campaigns"))
            .ok()
            .and_then(|mut d| d.next())
            .map(|e| e.unwrap().path())
        else {
            continue; // killed before the folder existed: nothing to resume
        };
        // Kill some resumes too, then let one finish.
        for _ in 0..2 {
            let child = resume_cmd(&campaign).spawn().unwrap();
            kill_after(child, Duration::from_millis(next_ms()));
        }
        let (code, err) = finish(resume_cmd(&campaign));
        if code == 2 && (err.contains("not a campaign folder") || err.contains("never started")) {
            continue; // killed between creating the folder and writing the journal's first line
        }
        assert_eq!(code, 0, "round {round}:\n{err}");
        same_as_reference(
            &reference,
            &check_and_read(&campaign),
            &format!("random round {round}"),
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
