//! A whole campaign on the simulated bench in virtual time, in-process: the paper's protocol with
//! 2 repeats instead of 20 (10 s excitations, 60 s rests, both variants, both excitations), with
//! the real run engine and sim-rig's emulated bench. Checks the order, the rests on the virtual
//! clock, one finished recording per run holding every sample, the journal's checksums and
//! metrics, and that the two variants are told apart the way the paper says.

mod support;

use std::path::{Path, PathBuf};

use rigd::campaign::bench::{BenchChoice, BenchExecutor};
use rigd::campaign::hooks::CrashHooks;
use rigd::campaign::journal::{self, Event};
use rigd::campaign::{
    CampaignControl, CampaignEvent, CampaignRunner, ClockKind, ConfirmMode, ConfirmedBy, Outcome,
    Phase, Resumption, Session, start,
};
use rigd::record::Recording;
use support::{repo, scratch};
use tokio::time::Instant;

/// The shipped paper protocol with `repeats = 2`, written next to it so its relative paths hold.
fn short_paper_protocol(dir: &Path) -> PathBuf {
    let source = repo().join("rig-configs/campaigns/paper-protocol.toml");
    let text = std::fs::read_to_string(&source).unwrap();
    assert!(text.contains("repeats = 20"));
    let text = text
        .replace("repeats = 20", "repeats = 2")
        .replace("../", &format!("{}/rig-configs/", repo().display()));
    let path = dir.join("paper-protocol-2.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A session of the short paper protocol started in `dir`: virtual campaign clock, simulated
/// bench.
fn start_in(dir: &Path) -> Session {
    start(
        &short_paper_protocol(dir),
        &dir.join("campaigns"),
        ClockKind::Virtual,
        Some("simulated"),
        CrashHooks::default(),
    )
    .unwrap()
}

/// The simulated bench in virtual time.
const BENCH: BenchChoice = BenchChoice::Simulated { virtual_time: true };

/// The runner of `session` on [`BENCH`], the variants confirmed by `--yes`: its control handle,
/// the runner and where it starts.
fn runner_of(session: Session) -> (CampaignControl, CampaignRunner<BenchExecutor>, Resumption) {
    let executor = BenchExecutor::new(session.plan.clone(), &BENCH);
    let (control, link) = session.control();
    let confirm = ConfirmMode::Skip(ConfirmedBy::YesFlag);
    let (runner, resumption) = CampaignRunner::from_session(session, confirm, executor, link);
    (control, runner, resumption)
}

#[tokio::test(start_paused = true)]
async fn the_paper_protocol_with_two_repeats_in_virtual_time() {
    let dir = scratch("paper");
    let session = start_in(&dir);
    let campaign = session.dir.clone();
    let (control, runner, resumption) = runner_of(session);
    let mut events = control.subscribe();
    let t0 = Instant::now();
    // Watch the first run's steps go by while the campaign runs.
    let watcher = tokio::spawn(async move {
        let mut steps: Vec<String> = Vec::new();
        let mut first_eta_s = None;
        while let Ok(event) = events.recv().await {
            if let CampaignEvent::Status(status) = event {
                first_eta_s.get_or_insert(status.eta_s);
                if let Phase::Running {
                    index: 0, state, ..
                } = &status.phase
                    && steps.last() != Some(&state.step)
                {
                    steps.push(state.step.clone());
                }
                if matches!(status.phase, Phase::Finished { .. }) {
                    break;
                }
            }
        }
        (steps, first_eta_s)
    });
    let outcome = runner.run(resumption).await.unwrap();
    let elapsed_s = t0.elapsed().as_secs_f64();
    let (steps, first_eta_s) = watcher.await.unwrap();
    // The estimate shown before the first run (the runs as the engine schedules them, and the
    // rests) is the campaign's length to within the actuator's disable confirmations.
    let first_eta_s = first_eta_s.unwrap();
    assert!(
        (first_eta_s - elapsed_s).abs() < 0.005 * elapsed_s,
        "first estimate {first_eta_s} s, the campaign took {elapsed_s} s"
    );
    assert!(
        steps.iter().any(|s| s == "excitation") && steps.iter().any(|s| s == "ramp-home"),
        "the first run's steps as shown: {steps:?}"
    );
    assert_eq!(
        outcome,
        Outcome::Completed {
            completed: 8,
            skipped: 0
        }
    );

    let entries = journal::read(&campaign.join("journal.jsonl"))
        .unwrap()
        .entries;
    // The journal's metrics as their JSON, to read them by name as the report's JSON names them.
    let done: Vec<(&String, &String, &String, serde_json::Value)> = entries
        .iter()
        .filter_map(|e| match &e.event {
            Event::RunDone {
                run,
                file,
                sha256,
                metrics,
                ..
            } => Some((run, file, sha256, serde_json::to_value(metrics).unwrap())),
            _ => None,
        })
        .collect();
    let ids: Vec<&str> = done.iter().map(|d| d.0.as_str()).collect();
    assert_eq!(
        ids,
        [
            "original/step-0.05m/run-01",
            "original/step-0.05m/run-02",
            "original/road-class-d/run-01",
            "original/road-class-d/run-02",
            "optimized/step-0.05m/run-01",
            "optimized/step-0.05m/run-02",
            "optimized/road-class-d/run-01",
            "optimized/road-class-d/run-02",
        ]
    );
    // Six one-minute rests (none across the variant change) on the virtual clock, plus eight runs
    // of at least their 10 s excitation.
    let rests = entries
        .iter()
        .filter(|e| matches!(e.event, Event::RestStarted { .. }))
        .count();
    assert_eq!(rests, 6);
    let elapsed_s = t0.elapsed().as_secs_f64();
    assert!(
        elapsed_s > 6.0 * 60.0 + 8.0 * 10.0,
        "{elapsed_s} s of virtual time"
    );

    let rms = |run: &str, key: &str| -> f64 {
        done.iter().find(|d| d.0 == run).unwrap().3[key]
            .as_f64()
            .unwrap()
    };
    for (run, file, sha256, metrics) in &done {
        let path = campaign.join(file);
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(
            &rigd::campaign::folder::sha256_hex(&bytes),
            *sha256,
            "{run}"
        );
        let recording = Recording::from_bytes(&bytes, &path).unwrap();
        assert!(recording.is_complete(), "{run}");
        assert_eq!(recording.metadata.run.campaign, "paper-protocol");
        assert_eq!(recording.metadata.run.run_id, **run);
        // At least the excitation's 10 s at 1 kHz, with no gap in the DAQ counter.
        let counters: Vec<u64> = recording.sensors.iter().map(|s| s.msg.counter).collect();
        assert!(
            counters.len() >= 10_000,
            "{run}: {} samples",
            counters.len()
        );
        assert!(
            counters.windows(2).all(|w| w[1] == w[0] + 1),
            "{run}: counter gap"
        );
        assert!(
            metrics["body_acceleration_rms_mps2"].as_f64().unwrap() > 0.0,
            "{run}"
        );
    }
    // Same road, same step, different seeds: repeats agree closely but not exactly.
    let a1 = rms("original/road-class-d/run-01", "body_acceleration_rms_mps2");
    let a2 = rms("original/road-class-d/run-02", "body_acceleration_rms_mps2");
    assert!(a1 != a2 && (a1 - a2).abs() < 0.05 * a1, "{a1} vs {a2}");
    // The paper's finding on the class D road: the optimized suspension lowers the RMS body
    // acceleration (by 16.5 % on its bench).
    let optimized = rms(
        "optimized/road-class-d/run-01",
        "body_acceleration_rms_mps2",
    );
    assert!(
        optimized < a1,
        "optimized {optimized} vs original {a1} m/s^2"
    );
    // The report recomputes every run from its recording and finds the journal's figures to the
    // bit: the run engine's preview and the report extract the same series.
    let report = rigd::report::generate(&campaign).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report.json).unwrap()).unwrap();
    assert_eq!(
        report["journal"]["runs_compared"], 8,
        "{}",
        report["journal"]
    );
    assert_eq!(report["journal"]["disagreements"], serde_json::json!([]));
    let _ = std::fs::remove_dir_all(&dir);
}

#[tokio::test(start_paused = true)]
async fn abort_stops_the_run_safely_and_resume_makes_it_again() {
    let dir = scratch("abort");
    let session = start_in(&dir);
    let campaign = session.dir.clone();
    let (control, runner, resumption) = runner_of(session);
    // Abort in the middle of the second run's excitation.
    let operator = tokio::spawn(async move {
        let mut status = control.watch_status();
        loop {
            if let Phase::Running {
                index: 1, state, ..
            } = &status.borrow_and_update().phase
                && state.step == "excitation"
                && state.t_s > 5.0
            {
                break;
            }
            status.changed().await.unwrap();
        }
        control.abort();
    });
    let outcome = runner.run(resumption).await.unwrap();
    operator.await.unwrap();
    assert_eq!(outcome, Outcome::StoppedByOperator { immediate: true });
    let entries = journal::read(&campaign.join("journal.jsonl"))
        .unwrap()
        .entries;
    let failed = entries.iter().find_map(|e| match &e.event {
        Event::RunFailed {
            run, reason, file, ..
        } => Some((run.clone(), reason.clone(), file.clone())),
        _ => None,
    });
    let (run, reason, file) = failed.expect("the aborted run is journaled as failed");
    assert_eq!(run, "original/step-0.05m/run-02");
    assert!(
        reason.contains("operator") || reason.contains("stop"),
        "{reason}"
    );
    // The run engine closed its recording, which was moved aside and reads back.
    let file = file.expect("the stopped run left a recording");
    assert!(file.ends_with("run-02.mcap.stopped-1"), "{file}");
    let recording = Recording::open(campaign.join(&file)).unwrap();
    assert!(
        recording.sensors.len() > 5000,
        "{} samples",
        recording.sensors.len()
    );

    // Resume redoes it: same seed, same recording content as if it had never been stopped.
    let session = rigd::campaign::resume_session(&campaign, CrashHooks::default()).unwrap();
    assert_eq!(session.resumption.pending[0], 1);
    let (_control, runner, resumption) = runner_of(session);
    assert_eq!(
        runner.run(resumption).await.unwrap(),
        Outcome::Completed {
            completed: 8,
            skipped: 0
        }
    );
    let _ = std::fs::remove_dir_all(&dir);
}
