//! The runner in virtual time with a scripted run engine: order, rests, confirmations, the
//! failure policies, the operator's stop / abort / pause, and start + resume through sessions.

mod support;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use rigd::campaign::hooks::CrashHooks;
use rigd::campaign::journal::{self, Event};
use rigd::campaign::{
    CampaignControl, CampaignEvent, CampaignRunner, ClockKind, ConfirmMode, ConfirmedBy,
    FailureAction, FailureKind, OperatorAction, Outcome, Phase, RunAttempt, RunExecutor, RunFailed,
    RunState, RunSuccess, Session, StopRequest, resume_session, start,
};
use support::campaign::{ROAD_D_EXCITATION, RUNS_2X2X2, journal_events};
use support::scratch;
use tokio::sync::watch;
use tokio::time::Instant;

const RUN_S: f64 = 12.0;
const REST_S: f64 = 60.0;
/// How a campaign of the plan ends when all its 8 runs are made.
const ALL_DONE: Outcome = Outcome::Completed {
    completed: 8,
    skipped: 0,
};
/// Variants confirmed by `--yes`, as on the simulated bench.
const YES_FLAG: ConfirmMode = ConfirmMode::Skip(ConfirmedBy::YesFlag);

/// A run engine that takes `RUN_S` of virtual time, writes `<out>.partial` and renames it, and
/// fails the attempts it is told to.
#[derive(Default)]
struct Scripted {
    fail: BTreeMap<(u32, u32), FailureKind>,
}

impl Scripted {
    fn failing(fail: &[((u32, u32), FailureKind)]) -> Self {
        Self {
            fail: fail.iter().copied().collect(),
        }
    }
}

impl RunExecutor for Scripted {
    async fn execute(
        &self,
        job: &RunAttempt,
        mut stop: watch::Receiver<StopRequest>,
        state: watch::Sender<RunState>,
    ) -> Result<RunSuccess, RunFailed> {
        state.send_replace(RunState {
            step: "scripted".into(),
            t_s: 0.0,
            total_s: RUN_S,
        });
        let partial = PathBuf::from(format!("{}.partial", job.out_path.display()));
        std::fs::write(
            &partial,
            format!("{} seed {}", job.run.id, job.run.noise_seed),
        )
        .unwrap();
        let stopped = async {
            while *stop.borrow_and_update() != StopRequest::Now {
                if stop.changed().await.is_err() {
                    std::future::pending::<()>().await;
                }
            }
        };
        tokio::select! {
            () = tokio::time::sleep(Duration::from_secs_f64(RUN_S)) => {}
            () = stopped => {
                return Err(RunFailed { kind: FailureKind::Stopped, reason: "stopped by the operator".into(), recording: Some(partial) });
            }
        }
        std::fs::rename(&partial, &job.out_path).unwrap();
        if let Some(&kind) = self.fail.get(&(job.run.index, job.attempt)) {
            return Err(RunFailed {
                kind,
                reason: format!("scripted failure of {}", job.run.id),
                recording: Some(job.out_path.clone()),
            });
        }
        Ok(RunSuccess {
            recording: job.out_path.clone(),
            metrics: None,
            summary: serde_json::json!({"seed": job.run.noise_seed}),
        })
    }
}

/// 2 variants x 2 excitations x 2 repeats, 60 s rests. (The scripted engine reads no
/// excitation: only the plan's runs and rests matter here.)
fn plan(dir: &Path, on_failure: &str) -> PathBuf {
    let retries = if on_failure == "retry" { 1 } else { 0 };
    let settings = format!(
        "repeats = 2\nrest_s = {REST_S}\nexcitation_s = 2.0\non_failure = \"{on_failure}\"\n\
         max_retries = {retries}\nseed = 7\n"
    );
    let step = "[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nrise_time_s = 0.1\n\n";
    support::campaign::plan("small")
        .settings(&settings)
        .excitations(&format!("{step}{ROAD_D_EXCITATION}"))
        .write(dir.join("small.toml"))
}

/// A session started on the plan in a fresh folder, and its campaign folder.
fn begin(name: &str, on_failure: &str) -> (Session, PathBuf) {
    let dir = scratch(name);
    let session = start(
        &plan(&dir, on_failure),
        &dir.join("campaigns"),
        ClockKind::Virtual,
        Some("simulated"),
        CrashHooks::default(),
    )
    .unwrap();
    let campaign = session.dir.clone();
    (session, campaign)
}

async fn run_session(session: Session, confirm: ConfirmMode, exec: Scripted) -> Outcome {
    let (_control, link) = session.control();
    let (runner, start) = CampaignRunner::from_session(session, confirm, exec, link);
    runner.run(start).await.unwrap()
}

fn kinds(events: &[Event]) -> Vec<String> {
    events
        .iter()
        .map(|e| {
            serde_json::to_value(e).unwrap()["event"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect()
}

fn runs_done(events: &[Event]) -> Vec<String> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::RunDone { run, .. } => Some(run.clone()),
            _ => None,
        })
        .collect()
}

#[tokio::test(start_paused = true)]
async fn a_whole_campaign_in_order_with_rests_between_runs_of_a_variant() {
    let (session, campaign) = begin("whole", "stop");
    let t0 = Instant::now();
    let outcome = run_session(session, YES_FLAG, Scripted::default()).await;
    assert_eq!(outcome, ALL_DONE);
    // 8 runs, 3 rests within each variant, none across the variant change.
    let expected_s = 8.0 * RUN_S + 6.0 * REST_S;
    assert!(
        (t0.elapsed().as_secs_f64() - expected_s).abs() < 1e-6,
        "{:?}",
        t0.elapsed()
    );
    let ev = journal_events(&campaign);
    assert_eq!(runs_done(&ev), RUNS_2X2X2);
    let k = kinds(&ev);
    assert_eq!(k.iter().filter(|k| *k == "rest_started").count(), 6);
    assert_eq!(k.iter().filter(|k| *k == "variant_confirmed").count(), 2);
    assert_eq!(k.first().map(String::as_str), Some("campaign_started"));
    assert_eq!(k.last().map(String::as_str), Some("campaign_done"));
    // Confirmation comes right before the first run of each variant.
    let confirmed: Vec<usize> = k
        .iter()
        .enumerate()
        .filter(|(_, k)| *k == "variant_confirmed")
        .map(|(i, _)| i)
        .collect();
    assert_eq!(k[confirmed[0] + 1], "run_started");
    assert!(
        matches!(&ev[confirmed[1]], Event::VariantConfirmed { variant, by: ConfirmedBy::YesFlag } if variant == "optimized")
    );
    // Every journaled checksum is the file's.
    for e in &ev {
        if let Event::RunDone {
            file,
            sha256,
            summary,
            ..
        } = e
        {
            let bytes = std::fs::read(campaign.join(file)).unwrap();
            assert_eq!(&rigd::campaign::folder::sha256_hex(&bytes), sha256);
            assert!(summary["seed"].is_u64());
        }
    }
    // Rests are journaled with their end on the campaign clock.
    let t: Vec<u64> = journal::read(&campaign.join("journal.jsonl"))
        .unwrap()
        .entries
        .iter()
        .map(|e| e.t_unix_ns)
        .collect();
    assert!(t.windows(2).all(|w| w[0] <= w[1]), "journal times go back");
}

#[tokio::test(start_paused = true)]
async fn retry_then_success_moves_the_failed_recording_aside() {
    let (session, campaign) = begin("retry", "retry");
    let exec = Scripted::failing(&[((1, 1), FailureKind::Runtime)]);
    let outcome = run_session(session, ConfirmMode::Skip(ConfirmedBy::Plan), exec).await;
    assert_eq!(outcome, ALL_DONE);
    let ev = journal_events(&campaign);
    assert_eq!(runs_done(&ev), RUNS_2X2X2);
    let failed: Vec<&Event> = ev
        .iter()
        .filter(|e| matches!(e, Event::RunFailed { .. }))
        .collect();
    assert_eq!(failed.len(), 1);
    let Event::RunFailed {
        run,
        attempt,
        file,
        then,
        ..
    } = failed[0]
    else {
        unreachable!()
    };
    assert_eq!(
        (run.as_str(), *attempt, *then),
        ("original/step/run-02", 1, FailureAction::Retry)
    );
    assert_eq!(
        file.as_deref(),
        Some("runs/original/step/run-02.mcap.failed-1")
    );
    assert!(
        campaign
            .join("runs/original/step/run-02.mcap.failed-1")
            .is_file()
    );
    assert!(ev.iter().any(
        |e| matches!(e, Event::RunStarted { run, attempt: 2, .. } if run == "original/step/run-02")
    ));
}

#[tokio::test(start_paused = true)]
async fn retries_run_out_then_the_campaign_stops() {
    let (session, campaign) = begin("retry-out", "retry");
    let exec = Scripted::failing(&[
        ((2, 1), FailureKind::Runtime),
        ((2, 2), FailureKind::Runtime),
    ]);
    let outcome = run_session(session, ConfirmMode::Skip(ConfirmedBy::Plan), exec).await;
    assert!(
        matches!(&outcome, Outcome::StoppedOnFailure { run, kind: FailureKind::Runtime, .. } if run == "original/road/run-01"),
        "{outcome:?}"
    );
    let ev = journal_events(&campaign);
    assert!(
        matches!(ev.last(), Some(Event::CampaignStopped { reason }) if reason.contains("failed 2 times")),
        "{:?}",
        ev.last()
    );
    assert_eq!(runs_done(&ev), RUNS_2X2X2[..2]);
}

#[tokio::test(start_paused = true)]
async fn skip_goes_on_and_bad_input_stops_whatever_the_policy() {
    let (session, campaign) = begin("skip", "skip");
    let exec = Scripted::failing(&[((3, 1), FailureKind::Runtime)]);
    let outcome = run_session(session, ConfirmMode::Skip(ConfirmedBy::Plan), exec).await;
    assert_eq!(
        outcome,
        Outcome::Completed {
            completed: 7,
            skipped: 1
        }
    );
    assert!(matches!(
        journal_events(&campaign).last(),
        Some(Event::CampaignDone {
            completed: 7,
            skipped: 1
        })
    ));

    let (session, _) = begin("bad-input", "skip");
    let exec = Scripted::failing(&[((0, 1), FailureKind::BadInput)]);
    let outcome = run_session(session, ConfirmMode::Skip(ConfirmedBy::Plan), exec).await;
    assert!(
        matches!(
            outcome,
            Outcome::StoppedOnFailure {
                kind: FailureKind::BadInput,
                ..
            }
        ),
        "{outcome:?}"
    );
}

/// Runs a session while `operate` plays the operator on the control handle.
async fn with_operator<F, Fut>(
    session: Session,
    confirm: ConfirmMode,
    exec: Scripted,
    operate: F,
) -> Outcome
where
    F: FnOnce(CampaignControl) -> Fut,
    Fut: std::future::Future<Output = ()> + Send + 'static,
{
    let (control, link) = session.control();
    let (runner, start) = CampaignRunner::from_session(session, confirm, exec, link);
    let operator = tokio::spawn(operate(control));
    let outcome = runner.run(start).await.unwrap();
    operator.abort();
    outcome
}

/// Waits for the first status whose phase matches.
async fn until_phase(control: &CampaignControl, matches: impl Fn(&Phase) -> bool) {
    let mut status = control.watch_status();
    loop {
        if matches(&status.borrow_and_update().phase) {
            return;
        }
        status.changed().await.unwrap();
    }
}

#[tokio::test(start_paused = true)]
async fn ctrl_c_once_finishes_the_run_then_stops_and_resume_completes() {
    let (session, campaign) = begin("stop", "stop");
    let outcome = with_operator(session, YES_FLAG, Scripted::default(), |c| async move {
        until_phase(&c, |p| matches!(p, Phase::Running { index: 2, .. })).await;
        tokio::time::sleep(Duration::from_secs(3)).await;
        assert_eq!(c.interrupt(), StopRequest::AfterRun);
    })
    .await;
    assert_eq!(outcome, Outcome::StoppedByOperator { immediate: false });
    let ev = journal_events(&campaign);
    assert_eq!(runs_done(&ev), RUNS_2X2X2[..3]);
    assert!(ev.iter().any(|e| matches!(
        e,
        Event::Operator {
            action: OperatorAction::Stop
        }
    )));
    assert!(matches!(
        ev.last(),
        Some(Event::StoppedByOperator { immediate: false })
    ));

    let session = resume_session(&campaign, CrashHooks::default()).unwrap();
    assert_eq!(session.resumption.completed, [0, 1, 2]);
    // The rest owed after run 3 is honoured in full (virtual time resumes at the journal's end).
    let t0 = Instant::now();
    let outcome = run_session(session, YES_FLAG, Scripted::default()).await;
    assert_eq!(outcome, ALL_DONE);
    assert!(
        (t0.elapsed().as_secs_f64() - (5.0 * RUN_S + 4.0 * REST_S)).abs() < 1e-6,
        "{:?}",
        t0.elapsed()
    );
    assert_eq!(runs_done(&journal_events(&campaign)), RUNS_2X2X2);
}

#[tokio::test(start_paused = true)]
async fn ctrl_c_twice_stops_the_run_now_and_resume_redoes_it() {
    let (session, campaign) = begin("abort", "retry");
    let t0 = Instant::now();
    let outcome = with_operator(session, YES_FLAG, Scripted::default(), |c| async move {
        until_phase(&c, |p| matches!(p, Phase::Running { index: 1, .. })).await;
        tokio::time::sleep(Duration::from_secs(2)).await;
        c.interrupt();
        c.interrupt();
    })
    .await;
    assert_eq!(outcome, Outcome::StoppedByOperator { immediate: true });
    // Run 1, a rest, 2 s of run 2.
    assert!(
        (t0.elapsed().as_secs_f64() - (RUN_S + REST_S + 2.0)).abs() < 1e-6,
        "{:?}",
        t0.elapsed()
    );
    let ev = journal_events(&campaign);
    assert!(ev.iter().any(|e| matches!(e, Event::RunFailed { then: FailureAction::Stop, file: Some(f), .. } if f == "runs/original/step/run-02.mcap.stopped-1")), "{ev:?}");
    assert!(ev.iter().any(|e| matches!(
        e,
        Event::Operator {
            action: OperatorAction::Abort
        }
    )));

    let session = resume_session(&campaign, CrashHooks::default()).unwrap();
    assert_eq!(session.resumption.pending[0], 1);
    let outcome = run_session(session, YES_FLAG, Scripted::default()).await;
    assert_eq!(outcome, ALL_DONE);
    assert_eq!(runs_done(&journal_events(&campaign)), RUNS_2X2X2);
}

#[tokio::test(start_paused = true)]
async fn the_technician_confirms_each_variant() {
    let (session, campaign) = begin("confirm", "stop");
    let outcome = with_operator(session, ConfirmMode::Ask, Scripted::default(), |c| async move {
        until_phase(&c, |p| matches!(p, Phase::AwaitingConfirmation { variant, .. } if variant == "original")).await;
        // Nothing happens until confirmed, however long.
        tokio::time::sleep(Duration::from_secs(3600)).await;
        assert_eq!(c.status().completed, 0);
        assert!(c.confirm("optimized").is_err());
        c.confirm("original").unwrap();
        until_phase(&c, |p| matches!(p, Phase::AwaitingConfirmation { variant, .. } if variant == "optimized")).await;
        assert_eq!(c.status().completed, 4);
        c.confirm("optimized").unwrap();
    })
    .await;
    assert_eq!(outcome, ALL_DONE);
    let ev = journal_events(&campaign);
    let by: Vec<ConfirmedBy> = ev
        .iter()
        .filter_map(|e| match e {
            Event::VariantConfirmed { by, .. } => Some(*by),
            _ => None,
        })
        .collect();
    assert_eq!(by, [ConfirmedBy::Operator, ConfirmedBy::Operator]);
}

#[tokio::test(start_paused = true)]
async fn pause_waits_at_the_end_of_the_run_and_stop_during_a_rest_is_at_once() {
    let (session, campaign) = begin("pause", "stop");
    let t0 = Instant::now();
    let outcome = with_operator(session, YES_FLAG, Scripted::default(), |c| async move {
        until_phase(&c, |p| matches!(p, Phase::Running { index: 0, .. })).await;
        c.pause();
        until_phase(&c, |p| matches!(p, Phase::Paused)).await;
        assert_eq!(c.status().completed, 1);
        tokio::time::sleep(Duration::from_secs(1000)).await;
        assert_eq!(c.status().completed, 1);
        c.resume();
        // The pause counted towards the rest: the next run starts at once.
        until_phase(&c, |p| matches!(p, Phase::Running { index: 1, .. })).await;
        until_phase(&c, |p| matches!(p, Phase::Resting { .. })).await;
        tokio::time::sleep(Duration::from_secs(10)).await;
        c.stop();
    })
    .await;
    assert_eq!(outcome, Outcome::StoppedByOperator { immediate: false });
    assert!(
        (t0.elapsed().as_secs_f64() - (2.0 * RUN_S + 1000.0 + 10.0)).abs() < 1e-6,
        "{:?}",
        t0.elapsed()
    );
    let k = kinds(&journal_events(&campaign));
    let ops: Vec<&String> = k.iter().filter(|k| *k == "operator").collect();
    assert_eq!(ops.len(), 3);
    assert_eq!(runs_done(&journal_events(&campaign)), RUNS_2X2X2[..2]);
}

#[tokio::test(start_paused = true)]
async fn status_and_events_report_progress() {
    let (session, _) = begin("events", "stop");
    let (control, link) = session.control();
    let mut rx = control.subscribe();
    let (runner, start) =
        CampaignRunner::from_session(session, YES_FLAG, Scripted::default(), link);
    let outcome = runner.run(start).await.unwrap();
    assert_eq!(outcome, ALL_DONE);
    let mut journal_lines = 0;
    let mut etas = Vec::new();
    while let Ok(event) = rx.try_recv() {
        match event {
            CampaignEvent::Journal(_) => journal_lines += 1,
            CampaignEvent::Status(s) => etas.push((s.completed, s.eta_s)),
        }
    }
    // Every journal line after the first (written before the runner existed) was broadcast.
    assert!(journal_lines > 20, "{journal_lines}");
    // The estimate falls as the campaign goes on and ends at zero.
    assert_eq!(etas.last().map(|e| e.1), Some(0.0));
    let first = etas.first().unwrap().1;
    assert!(first > 8.0 * 2.0 + 6.0 * REST_S - 1.0, "{first}");
    assert_eq!(control.status().completed, 8);
}

/// Issue 15, finding 8: a client toggling pause and resume while a run goes writes at most
/// `limits::PAUSE_LINES_PER_RUN` lines for the run (each an fsync'd journal line), and the journal
/// still says which state took effect.
#[tokio::test(start_paused = true)]
async fn pause_and_resume_spam_is_journaled_up_to_a_count_per_run() {
    let (session, campaign) = begin("pause-spam", "stop");
    let outcome = with_operator(session, YES_FLAG, Scripted::default(), |c| async move {
        until_phase(&c, |p| matches!(p, Phase::Running { index: 0, .. })).await;
        for _ in 0..100 {
            c.pause();
            tokio::time::sleep(Duration::from_millis(1)).await;
            c.resume();
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
        // The last request holds: paused at the end of the run, then resumed.
        c.pause();
        until_phase(&c, |p| matches!(p, Phase::Paused)).await;
        c.resume();
        until_phase(&c, |p| matches!(p, Phase::Running { index: 1, .. })).await;
        c.stop();
    })
    .await;
    assert_eq!(outcome, Outcome::StoppedByOperator { immediate: false });
    let ops: Vec<OperatorAction> = journal_events(&campaign)
        .into_iter()
        .filter_map(|e| match e {
            Event::Operator { action } => Some(action),
            _ => None,
        })
        .collect();
    let cap = rig_core::limits::PAUSE_LINES_PER_RUN.max as usize;
    // In run 0: the cap, then the pause as it took effect and the resume that ended it; then the
    // stop in run 1.
    assert!(ops.len() <= cap + 3, "{} lines: {ops:?}", ops.len());
    let pauses: Vec<&OperatorAction> = ops
        .iter()
        .filter(|a| matches!(a, OperatorAction::Pause | OperatorAction::Resume))
        .collect();
    // They alternate, and end on the resume that let run 1 start.
    assert!(pauses.windows(2).all(|w| w[0] != w[1]), "{pauses:?}");
    assert_eq!(pauses.last(), Some(&&OperatorAction::Resume), "{pauses:?}");
    assert_eq!(ops.last(), Some(&OperatorAction::Stop), "{ops:?}");
}
