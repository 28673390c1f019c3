//! Rests that wait for the oil (issue 18 item 3), on the simulated bench in virtual time with the
//! suspension's thermal model on: the strut keeps its heat from run to run and cools while it
//! rests, the oil is read over the bus between runs, a rest lasts until the oil reads below the
//! plan's `rest_until_oil_c` (at least `rest_s`), no run starts hot, the campaign stops when the
//! oil is still hot at `rest_max_s`, and a campaign resumed in the middle of such a rest waits
//! for the oil again, within the first rest's latest end. With the thermal model off nothing of
//! it shows in the journal.

mod support;

use std::path::{Path, PathBuf};

use rigd::campaign::bench::{BenchChoice, BenchExecutor};
use rigd::campaign::hooks::CrashHooks;
use rigd::campaign::journal::{self, Entry, Event};
use rigd::campaign::{
    CampaignControl, CampaignEvent, CampaignRunner, ClockKind, ConfirmMode, ConfirmedBy, Outcome,
    Phase, Resumption, Session, resume_session, start,
};
use support::campaign::{ROAD_D_EXCITATION, plan, thermal_configs};
use support::scratch;

const BENCH: BenchChoice = BenchChoice::Simulated { virtual_time: true };

/// The oil the strut is fitted with, C: warmer than the hall's 20 C, so that it cools in rests.
const FITTED_WARM_C: f64 = 40.0;
/// The plan's `rest_until_oil_c` in the tests that complete: just under the fitted temperature,
/// so the variant's first run waits too, and every 10 s road run warms the oil back above it.
const LIMIT_C: f64 = 39.9;
const REST_S: f64 = 2.0;

/// A plan over a warm thermal bench in `dir`: the original strut, a 10 s class D road, `repeats`,
/// the given rest settings.
fn plan_in(dir: &Path, repeats: u32, rest: &str) -> PathBuf {
    let configs = thermal_configs(dir, FITTED_WARM_C);
    plan("oil-rest")
        .variants(&["original"])
        .configs(configs)
        .settings(&format!(
            "repeats = {repeats}\nexcitation_s = 10.0\nconfirm = false\non_failure = \"stop\"\n\
             seed = 3\n{rest}\n"
        ))
        .excitations(ROAD_D_EXCITATION)
        .write(dir.join("plan.toml"))
}

fn start_in(plan: &Path, dir: &Path) -> Session {
    start(
        plan,
        &dir.join("campaigns"),
        ClockKind::Virtual,
        Some("simulated"),
        CrashHooks::default(),
    )
    .unwrap()
}

fn runner_of(session: Session) -> (CampaignControl, CampaignRunner<BenchExecutor>, Resumption) {
    let executor = BenchExecutor::for_session(&session, &BENCH);
    let (control, link) = session.control();
    let confirm = ConfirmMode::Skip(ConfirmedBy::Plan);
    let (runner, resumption) = CampaignRunner::from_session(session, confirm, executor, link);
    (control, runner, resumption)
}

fn entries(campaign: &Path) -> Vec<Entry> {
    journal::read(&campaign.join("journal.jsonl"))
        .unwrap()
        .entries
}

/// The (start, end) oil temperatures of each completed run, in order.
fn run_oil(entries: &[Entry]) -> Vec<(f64, f64)> {
    entries
        .iter()
        .filter_map(|e| match &e.event {
            Event::RunDone {
                oil_start_c,
                oil_end_c,
                ..
            } => Some((oil_start_c.unwrap(), oil_end_c.unwrap())),
            _ => None,
        })
        .collect()
}

/// Each rest that waited for the oil: (start t, until, max_until, its oil at the start) and, if
/// it ended, (end t, rested_s, oil at the end).
type OilRestLines = ((u64, u64, u64, Option<f64>), Option<(u64, f64, f64)>);

fn oil_rests(entries: &[Entry]) -> Vec<OilRestLines> {
    let mut out: Vec<OilRestLines> = Vec::new();
    for e in entries {
        match &e.event {
            Event::RestStarted {
                until,
                until_oil_c,
                max_until,
                oil_c,
                ..
            } => {
                assert_eq!(*until_oil_c, Some(LIMIT_C));
                out.push(((e.t_unix_ns, *until, max_until.unwrap(), *oil_c), None));
            }
            Event::RestEnded { rested_s, oil_c } => {
                out.last_mut().unwrap().1 = Some((e.t_unix_ns, *rested_s, *oil_c));
            }
            _ => {}
        }
    }
    out
}

#[tokio::test(start_paused = true)]
async fn a_rest_waits_for_the_oil_and_no_run_starts_hot() {
    let dir = scratch("waits");
    let plan = plan_in(
        &dir,
        3,
        &format!("rest_s = {REST_S}\nrest_until_oil_c = {LIMIT_C}\nrest_max_s = 1800.0"),
    );
    let session = start_in(&plan, &dir);
    let campaign = session.dir.clone();
    let (control, runner, resumption) = runner_of(session);
    let mut events = control.subscribe();
    // The countdown shows the oil.
    let watcher = tokio::spawn(async move {
        let mut shown = Vec::new();
        while let Ok(event) = events.recv().await {
            if let CampaignEvent::Status(status) = event {
                if let Phase::Resting {
                    oil_c, until_oil_c, ..
                } = status.phase
                {
                    shown.push((oil_c, until_oil_c));
                }
                if matches!(status.phase, Phase::Finished { .. }) {
                    break;
                }
            }
        }
        shown
    });
    let outcome = runner.run(resumption).await.unwrap();
    assert_eq!(
        outcome,
        Outcome::Completed {
            completed: 3,
            skipped: 0
        }
    );
    let shown = watcher.await.unwrap();
    assert!(!shown.is_empty());
    assert!(
        shown
            .iter()
            .all(|(oil, limit)| oil.is_some() && *limit == Some(LIMIT_C)),
        "{shown:?}"
    );

    let entries = entries(&campaign);
    let oil = run_oil(&entries);
    assert_eq!(oil.len(), 3);
    for (i, (start_c, end_c)) in oil.iter().enumerate() {
        // No run starts hot, and each warms the oil back above the limit.
        assert!(*start_c < LIMIT_C, "run {}: starts at {start_c} C", i + 1);
        assert!(*end_c > *start_c, "run {}: {start_c} -> {end_c} C", i + 1);
        assert!(*end_c > LIMIT_C, "run {}: ends at {end_c} C", i + 1);
    }
    // The strut carries its heat: each run starts where the last one ended, less the rest's
    // cooling (a fresh bench would start every run at the fitted 40 C).
    for w in oil.windows(2) {
        assert!(w[1].0 < w[0].1 && w[1].0 > w[0].1 - 0.5, "{oil:?}");
    }
    // Three rests that waited for the oil: before the variant's first run (the strut fitted at
    // 40 C, no rest_s owed), and after each of the first two runs (at least rest_s, longer
    // because the oil came off each run above the limit).
    let rests = oil_rests(&entries);
    assert_eq!(rests.len(), 3, "{rests:?}");
    for (k, ((t0, until, max_until, oil_at_start), end)) in rests.iter().enumerate() {
        let (t1, rested_s, oil_at_end) = end.expect("every rest ended");
        assert!(
            oil_at_start.unwrap() >= LIMIT_C,
            "rest {k}: {oil_at_start:?}"
        );
        assert!(oil_at_end < LIMIT_C, "rest {k}: ended at {oil_at_end} C");
        assert!(
            (rested_s - (t1 - t0) as f64 * 1e-9).abs() < 1e-6,
            "rest {k}: {rested_s} s"
        );
        assert_eq!(*max_until, t0 + 1800 * 1_000_000_000, "rest {k}");
        if k == 0 {
            assert_eq!(until, t0, "the first run owes no rest_s");
        } else {
            assert!(*until > *t0, "rest {k} owes rest_s");
            assert!(rested_s > REST_S + 1.0, "rest {k}: {rested_s} s");
        }
    }
    // The journal's reading at a rest's end is the run's start reading (the same sensor, a
    // moment later).
    for (k, rest) in rests.iter().enumerate() {
        let oil_at_end = rest.1.unwrap().2;
        assert!((oil[k].0 - oil_at_end).abs() < 0.02, "{oil:?} {rests:?}");
    }
}

#[tokio::test(start_paused = true)]
async fn past_rest_max_s_with_the_oil_hot_the_campaign_stops() {
    let dir = scratch("too-hot");
    let plan = plan_in(
        &dir,
        2,
        "rest_s = 2.0\nrest_until_oil_c = 30.0\nrest_max_s = 45.0",
    );
    let session = start_in(&plan, &dir);
    let campaign = session.dir.clone();
    let (_control, runner, resumption) = runner_of(session);
    let t0 = tokio::time::Instant::now();
    let outcome = runner.run(resumption).await.unwrap();
    let Outcome::StoppedOnFailure { run, reason, kind } = outcome else {
        panic!("{outcome:?}")
    };
    assert_eq!(run, "original/road/run-01");
    assert_eq!(kind, rigd::campaign::FailureKind::Runtime);
    assert!(
        reason.contains("rest_max_s = 45 s") && reason.contains("rest_until_oil_c = 30 C"),
        "{reason}"
    );
    // 45 s of virtual time waited, not more.
    let waited_s = t0.elapsed().as_secs_f64();
    assert!((45.0..46.0).contains(&waited_s), "{waited_s} s");
    let events: Vec<Event> = entries(&campaign).into_iter().map(|e| e.event).collect();
    assert!(!events.iter().any(|e| matches!(e, Event::RunStarted { .. })));
    assert!(!events.iter().any(|e| matches!(e, Event::RestEnded { .. })));
    assert!(
        matches!(events.last(), Some(Event::CampaignStopped { reason: r }) if *r == reason),
        "{events:?}"
    );
    // The oil cooled a little meanwhile, and the journal says how hot it was at the start.
    let Some(Event::RestStarted { oil_c, .. }) = events
        .iter()
        .find(|e| matches!(e, Event::RestStarted { .. }))
    else {
        panic!()
    };
    let start_c = oil_c.unwrap();
    assert!((start_c - FITTED_WARM_C).abs() < 0.02, "{start_c}");
    let end_c: f64 = reason
        .split("reads ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!(end_c < start_c && end_c > 39.0, "{start_c} -> {end_c}");
}

#[tokio::test(start_paused = true)]
async fn a_campaign_resumed_in_an_oil_waiting_rest_waits_for_the_oil_again() {
    let dir = scratch("resume");
    let plan = plan_in(
        &dir,
        2,
        &format!("rest_s = {REST_S}\nrest_until_oil_c = {LIMIT_C}\nrest_max_s = 1800.0"),
    );
    let session = start_in(&plan, &dir);
    let campaign = session.dir.clone();
    let (control, runner, resumption) = runner_of(session);
    let mut events = control.subscribe();
    // Stop in the rest after the first run, once it has passed rest_s and waits for the oil.
    let stopper = tokio::spawn(async move {
        while let Ok(event) = events.recv().await {
            if let CampaignEvent::Status(status) = event
                && status.completed == 1
                && let Phase::Resting {
                    oil_c: Some(oil_c), ..
                } = status.phase
                && oil_c >= LIMIT_C
            {
                tokio::time::sleep(std::time::Duration::from_secs_f64(REST_S + 1.0)).await;
                control.stop();
                return oil_c;
            }
        }
        panic!("no oil-waiting rest after the first run")
    });
    let outcome = runner.run(resumption).await.unwrap();
    assert_eq!(outcome, Outcome::StoppedByOperator { immediate: false });
    let hot_c = stopper.await.unwrap();
    let before = entries(&campaign);
    let first = oil_rests(&before);
    assert_eq!(first.len(), 2, "{first:?}");
    let ((_, until, max_until, _), end) = first[1];
    assert!(end.is_none(), "the rest was interrupted");

    // Resumed in another session: the pure resume keeps the rest's ends and the last reading.
    let session = resume_session(&campaign, CrashHooks::default()).unwrap();
    let r = &session.resumption;
    assert_eq!(r.pending, [1]);
    assert_eq!(r.rest_until_ns, Some(until));
    assert_eq!(r.rest_max_until_ns, Some(max_until));
    let (variant, last_c, _) = r.last_oil_end.unwrap();
    assert_eq!(variant, 0);
    assert!(
        last_c >= LIMIT_C && last_c >= hot_c - 0.1,
        "{last_c} {hot_c}"
    );
    let (_control, runner, resumption) = runner_of(session);
    let outcome = runner.run(resumption).await.unwrap();
    assert_eq!(
        outcome,
        Outcome::Completed {
            completed: 2,
            skipped: 0
        }
    );
    let after = entries(&campaign);
    let resumed = &after[before.len()..];
    let rests = oil_rests(resumed);
    // The resumed rest: the same latest end, the strut as warm as the journal left it (a fresh
    // strut would be at the fitted 40 C, above; a cold one at 20 C would not wait at all), and
    // it waited until the oil read below the limit.
    assert_eq!(rests.len(), 1, "{rests:?}");
    let ((_, _, resumed_max_until, oil_at_start), end) = rests[0];
    assert_eq!(resumed_max_until, max_until);
    let oil_at_start = oil_at_start.unwrap();
    assert!(
        oil_at_start >= LIMIT_C && oil_at_start <= last_c,
        "{oil_at_start} vs {last_c}"
    );
    let (_, _, oil_at_end) = end.unwrap();
    assert!(oil_at_end < LIMIT_C);
    let oil = run_oil(resumed);
    assert_eq!(oil.len(), 1);
    assert!(oil[0].0 < LIMIT_C, "{oil:?}");
}

#[tokio::test(start_paused = true)]
async fn with_the_thermal_model_off_the_journal_has_no_oil() {
    // The shipped suspensions (thermal model off): the emulated DAQ flags the oil invalid, the
    // strut carries nothing, and the journal's lines are the ones written before rests knew of
    // the oil.
    let dir = scratch("off");
    let plan = plan("plain")
        .variants(&["original"])
        .settings(
            "repeats = 2\nrest_s = 1.0\nexcitation_s = 1.0\nconfirm = false\n\
             on_failure = \"stop\"\nseed = 3\n",
        )
        .excitations(
            "[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nstart_s = 0.2\n\
             rise_time_s = 0.1\n",
        )
        .write(dir.join("plan.toml"));
    let session = start_in(&plan, &dir);
    let campaign = session.dir.clone();
    let (_control, runner, resumption) = runner_of(session);
    let outcome = runner.run(resumption).await.unwrap();
    assert!(matches!(outcome, Outcome::Completed { completed: 2, .. }));
    let text = std::fs::read_to_string(campaign.join("journal.jsonl")).unwrap();
    // The same plan told to wait for the oil cannot: the isothermal strut has no temperature,
    // the emulated DAQ says so, and the campaign stops at rest_max_s saying why.
    let oil_plan = support::campaign::plan("plain")
        .variants(&["original"])
        .settings(
            "repeats = 1\nrest_s = 1.0\nexcitation_s = 1.0\nconfirm = false\n\
             on_failure = \"stop\"\nseed = 3\nrest_until_oil_c = 40.0\nrest_max_s = 20.0\n",
        )
        .excitations(
            "[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nstart_s = 0.2\n\
             rise_time_s = 0.1\n",
        )
        .write(dir.join("plan-oil.toml"));
    let (_control, runner, resumption) = runner_of(start_in(&oil_plan, &dir));
    let Outcome::StoppedOnFailure { reason, .. } = runner.run(resumption).await.unwrap() else {
        panic!()
    };
    assert!(
        reason.contains("unknown") && reason.contains("thermal model is off"),
        "{reason}"
    );
    for key in [
        "\"oil_c\"",
        "\"oil_start_c\"",
        "\"oil_end_c\"",
        "until_oil_c",
        "max_until",
        "rest_ended",
    ] {
        assert!(!text.contains(key), "{key} in {text}");
    }
    assert_eq!(text.matches("\"event\":\"rest_started\"").count(), 1);
}
