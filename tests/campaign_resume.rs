//! Resume as a pure function: plan + journal + what is on disk -> what to keep, move aside, redo,
//! and how long to rest. Every case a kill can leave behind, and the journals it must refuse.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use rigd::campaign::journal::{Entry, Event, FailureAction, TornTail};
use rigd::campaign::resume::{ResumeError, Resumption, RunFiles, aside_name, resume};
use rigd::campaign::schedule::{PlannedRun, planned_runs};
use rigd::campaign::{ClockKind, ConfirmedBy};

const REST_S: f64 = 60.0;
const S: u64 = 1_000_000_000;
/// Campaign start, ns since the epoch.
const T0: u64 = 1_800_000_000 * S;

/// 2 variants x 2 excitations x 2 repeats: a/s/run-01, a/s/run-02, a/r/run-01, ... b/r/run-02.
fn runs() -> Vec<PlannedRun> {
    let v = ["a", "b"].map(String::from);
    let e = ["s", "r"].map(String::from);
    planned_runs(&v, &e, 2, 42)
}

/// A journal under construction, one second per line.
struct J {
    entries: Vec<Entry>,
}

impl J {
    fn new() -> Self {
        let mut j = J {
            entries: Vec::new(),
        };
        j.push(Event::CampaignStarted {
            campaign: "c".into(),
            plan_sha256: "00".into(),
            inputs: BTreeMap::new(),
            source: "plan.toml".into(),
            runs: 8,
            clock: ClockKind::Virtual,
            bench: "simulated".into(),
        });
        j
    }

    fn t(&self) -> u64 {
        T0 + self.entries.len() as u64 * S
    }

    fn push(&mut self, event: Event) -> &mut Self {
        let t_unix_ns = self.t();
        self.entries.push(Entry { t_unix_ns, event });
        self
    }

    fn started(&mut self, run: &PlannedRun) -> &mut Self {
        self.push(Event::RunStarted {
            run: run.id.clone(),
            attempt: 1,
            file: run.file.display().to_string(),
            noise_seed: run.noise_seed,
        })
    }

    fn done(&mut self, run: &PlannedRun) -> &mut Self {
        self.started(run);
        self.push(Event::RunDone {
            run: run.id.clone(),
            file: run.file.display().to_string(),
            sha256: sha(run),
            metrics: None,
            summary: serde_json::json!({}),
        })
    }

    /// `resume` of `runs` over this journal (its tail whole) and `disk` at `now_ns`, 60 s rests.
    fn resume_at(
        &self,
        runs: &[PlannedRun],
        disk: &BTreeMap<u32, RunFiles>,
        now_ns: u64,
    ) -> Resumption {
        resume(runs, &self.entries, None, disk, REST_S, now_ns).unwrap()
    }

    fn failed(&mut self, run: &PlannedRun, then: FailureAction) -> &mut Self {
        self.started(run);
        self.push(Event::RunFailed {
            run: run.id.clone(),
            attempt: 1,
            reason: "trip".into(),
            file: None,
            then,
        })
    }
}

/// The checksum the journal records for a run in these tests.
fn sha(run: &PlannedRun) -> String {
    format!("sha-of-{}", run.id)
}

/// Disk state: the finished recordings of the given runs, with their journaled checksums.
fn disk_with(runs: &[&PlannedRun]) -> BTreeMap<u32, RunFiles> {
    let mut files = BTreeMap::new();
    for run in runs {
        let name = run.file.file_name().unwrap().to_string_lossy().into_owned();
        files.insert(
            run.index,
            RunFiles {
                final_sha256: Some(sha(run)),
                partial: false,
                taken: BTreeSet::from([name]),
            },
        );
    }
    files
}

fn with_partial(files: &mut BTreeMap<u32, RunFiles>, run: &PlannedRun) {
    let name = run.file.file_name().unwrap().to_string_lossy().into_owned();
    let f = files.entry(run.index).or_default();
    f.partial = true;
    f.taken.insert(format!("{name}.partial"));
}

fn p(s: &str) -> PathBuf {
    PathBuf::from(s)
}

#[test]
fn fresh_campaign_has_everything_pending_and_no_rest() {
    let runs = runs();
    let j = J::new();
    let r = j.resume_at(&runs, &BTreeMap::new(), j.t());
    assert_eq!(r.pending, (0..8).collect::<Vec<u32>>());
    assert!(r.completed.is_empty() && r.moves.is_empty() && r.notes.is_empty());
    assert_eq!(r.last_variant, None);
    assert_eq!(r.rest_until_ns, None);
    assert!(!r.was_done);
}

#[test]
fn verified_runs_are_kept_and_the_rest_counts_from_the_last_run_end() {
    let runs = runs();
    let mut j = J::new();
    j.done(&runs[0]).done(&runs[1]);
    let end = j.entries.last().unwrap().t_unix_ns;
    let r = j.resume_at(&runs, &disk_with(&[&runs[0], &runs[1]]), j.t() + 5 * S);
    assert_eq!(r.completed, [0, 1]);
    assert_eq!(r.pending, (2..8).collect::<Vec<u32>>());
    assert_eq!(r.last_variant, Some(0));
    assert_eq!(r.rest_until_ns, Some(end + 60 * S));
    assert!(r.moves.is_empty(), "{:?}", r.moves);
    assert!(r.notes.is_empty(), "{:?}", r.notes);
}

#[test]
fn a_run_killed_mid_way_is_redone_and_its_partial_moved_aside() {
    let runs = runs();
    let mut j = J::new();
    j.done(&runs[0]).started(&runs[1]);
    let mut disk = disk_with(&[&runs[0]]);
    with_partial(&mut disk, &runs[1]);
    let now = j.t() + 3 * S;
    let r = j.resume_at(&runs, &disk, now);
    assert_eq!(r.completed, [0]);
    assert_eq!(r.pending[0], 1);
    assert_eq!(r.moves.len(), 1);
    assert_eq!(r.moves[0].from, p("runs/a/s/run-02.mcap.partial"));
    assert_eq!(r.moves[0].to, p("runs/a/s/run-02.mcap.interrupted-1"));
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("a/s/run-02") && n.contains("interrupted")),
        "{:?}",
        r.notes
    );
    // The run's end is unknown: a whole rest from now.
    assert_eq!(r.rest_until_ns, Some(now + 60 * S));
    assert_eq!(r.last_variant, Some(0));
}

#[test]
fn a_finished_file_the_journal_never_heard_of_is_moved_aside() {
    // Killed between the recorder's rename and the journal's run_done.
    let runs = runs();
    let mut j = J::new();
    j.started(&runs[0]);
    let mut disk = disk_with(&[&runs[0]]);
    disk.get_mut(&0).unwrap().final_sha256 = Some("whatever".into());
    let r = j.resume_at(&runs, &disk, j.t());
    assert_eq!(r.pending[0], 0);
    assert_eq!(r.moves[0].from, p("runs/a/s/run-01.mcap"));
    assert_eq!(r.moves[0].to, p("runs/a/s/run-01.mcap.interrupted-1"));
}

#[test]
fn both_a_final_file_and_a_partial_get_distinct_names() {
    let runs = runs();
    let mut j = J::new();
    j.started(&runs[0]);
    let mut disk = disk_with(&[&runs[0]]);
    with_partial(&mut disk, &runs[0]);
    disk.get_mut(&0)
        .unwrap()
        .taken
        .insert("run-01.mcap.interrupted-1".into());
    let r = j.resume_at(&runs, &disk, j.t());
    let to: Vec<PathBuf> = r.moves.iter().map(|m| m.to.clone()).collect();
    assert_eq!(
        to,
        [
            p("runs/a/s/run-01.mcap.interrupted-2"),
            p("runs/a/s/run-01.mcap.interrupted-3")
        ]
    );
}

#[test]
fn a_done_run_whose_file_is_missing_is_redone_with_a_note() {
    let runs = runs();
    let mut j = J::new();
    j.done(&runs[0]).done(&runs[1]);
    let r = j.resume_at(&runs, &disk_with(&[&runs[1]]), j.t());
    assert_eq!(r.completed, [1]);
    assert_eq!(r.pending[..2], [0, 2]);
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("a/s/run-01") && n.contains("missing")),
        "{:?}",
        r.notes
    );
}

#[test]
fn a_done_run_whose_checksum_changed_is_moved_aside_and_redone() {
    let runs = runs();
    let mut j = J::new();
    j.done(&runs[0]);
    let mut disk = disk_with(&[&runs[0]]);
    disk.get_mut(&0).unwrap().final_sha256 = Some("tampered".into());
    let r = j.resume_at(&runs, &disk, j.t());
    assert!(r.completed.is_empty());
    assert_eq!(r.pending[0], 0);
    assert_eq!(r.moves[0].to, p("runs/a/s/run-01.mcap.corrupt-1"));
    assert!(
        r.notes[0].contains("tampered") && r.notes[0].contains("redone"),
        "{:?}",
        r.notes
    );
}

#[test]
fn a_stray_partial_beside_a_verified_run_is_moved_and_the_run_kept() {
    let runs = runs();
    let mut j = J::new();
    j.done(&runs[0]);
    let mut disk = disk_with(&[&runs[0]]);
    with_partial(&mut disk, &runs[0]);
    let r = j.resume_at(&runs, &disk, j.t());
    assert_eq!(r.completed, [0]);
    assert_eq!(r.moves.len(), 1);
    assert_eq!(r.moves[0].from, p("runs/a/s/run-01.mcap.partial"));
}

#[test]
fn an_interrupted_rest_ends_when_it_was_journaled_to_end() {
    let runs = runs();
    let mut j = J::new();
    j.done(&runs[0]);
    let until = j.t() + 60 * S;
    j.push(Event::RestStarted {
        until,
        rest_s: REST_S,
    });
    let r = j.resume_at(&runs, &disk_with(&[&runs[0]]), j.t() + 20 * S);
    assert_eq!(r.rest_until_ns, Some(until));
    assert_eq!(r.pending[0], 1);
}

#[test]
fn skipped_runs_stay_skipped_and_stopped_ones_are_redone() {
    let runs = runs();
    let mut j = J::new();
    j.failed(&runs[0], FailureAction::Skip)
        .done(&runs[1])
        .failed(&runs[2], FailureAction::Stop);
    j.push(Event::CampaignStopped {
        reason: "trip".into(),
    });
    let r = j.resume_at(&runs, &disk_with(&[&runs[1]]), j.t());
    assert_eq!(r.skipped, [0]);
    assert_eq!(r.completed, [1]);
    assert_eq!(r.pending, (2..8).collect::<Vec<u32>>());
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("skipped") && n.contains("a/s/run-01")),
        "{:?}",
        r.notes
    );
    // Rest from the failed run's end.
    let failed_t = j.entries[j.entries.len() - 2].t_unix_ns;
    assert_eq!(r.rest_until_ns, Some(failed_t + 60 * S));
}

#[test]
fn a_retry_pending_when_killed_is_made_again() {
    let runs = runs();
    let mut j = J::new();
    j.failed(&runs[0], FailureAction::Retry);
    let r = j.resume_at(&runs, &BTreeMap::new(), j.t());
    assert_eq!(r.pending[0], 0);
}

#[test]
fn a_done_campaign_has_nothing_left() {
    let runs = runs();
    let mut j = J::new();
    for run in &runs {
        j.done(run);
    }
    j.push(Event::CampaignDone {
        completed: 8,
        skipped: 0,
    });
    let disk = disk_with(&runs.iter().collect::<Vec<_>>());
    let r = j.resume_at(&runs, &disk, j.t());
    assert!(r.was_done);
    assert!(r.pending.is_empty());
    assert_eq!(r.completed.len(), 8);
    assert_eq!(r.last_variant, Some(1));
}

#[test]
fn a_done_campaign_with_a_lost_file_redoes_only_that_run() {
    let runs = runs();
    let mut j = J::new();
    for run in &runs {
        j.done(run);
    }
    j.push(Event::CampaignDone {
        completed: 8,
        skipped: 0,
    });
    let disk = disk_with(&runs.iter().filter(|r| r.index != 5).collect::<Vec<_>>());
    let r = j.resume_at(&runs, &disk, j.t());
    assert_eq!(r.pending, [5]);
    // A redone corrupt run that then completes is kept on the next resume.
    j.done(&runs[5]);
    let disk = disk_with(&runs.iter().collect::<Vec<_>>());
    let r = j.resume_at(&runs, &disk, j.t());
    assert!(r.pending.is_empty());
}

#[test]
fn other_events_do_not_disturb_the_state() {
    let runs = runs();
    let mut j = J::new();
    j.push(Event::VariantConfirmed {
        variant: "a".into(),
        by: ConfirmedBy::YesFlag,
    });
    j.done(&runs[0]);
    j.push(Event::Operator {
        action: rigd::campaign::OperatorAction::Stop,
    });
    j.push(Event::StoppedByOperator { immediate: false });
    j.push(Event::CampaignResumed {
        clock: ClockKind::Virtual,
        bench: "simulated".into(),
    });
    j.push(Event::Note {
        message: "x".into(),
    });
    let end = j.entries[3].t_unix_ns; // the run_done
    let r = j.resume_at(&runs, &disk_with(&[&runs[0]]), j.t());
    assert_eq!(r.completed, [0]);
    assert_eq!(r.rest_until_ns, Some(end + 60 * S));
}

#[test]
fn a_torn_tail_is_noted() {
    let runs = runs();
    let j = J::new();
    let torn = TornTail {
        offset: 100,
        bytes: b"{\"t\":\"2026-".to_vec(),
    };
    let r = resume(
        &runs,
        &j.entries,
        Some(&torn),
        &BTreeMap::new(),
        REST_S,
        j.t(),
    )
    .unwrap();
    assert!(
        r.notes[0].contains("cut short") && r.notes[0].contains("2026-"),
        "{:?}",
        r.notes
    );
}

#[test]
fn journals_that_do_not_fit_the_plan_are_refused() {
    let runs = runs();
    assert_eq!(
        resume(&runs, &[], None, &BTreeMap::new(), REST_S, 0),
        Err(ResumeError::Empty)
    );

    let note = Entry {
        t_unix_ns: T0,
        event: Event::Note {
            message: "x".into(),
        },
    };
    assert!(matches!(
        resume(&runs, &[note], None, &BTreeMap::new(), REST_S, 0),
        Err(ResumeError::NoStart { found }) if found == "note"
    ));

    let mut j = J::new();
    j.push(Event::RunStarted {
        run: "z/s/run-01".into(),
        attempt: 1,
        file: "runs/z/s/run-01.mcap".into(),
        noise_seed: 0,
    });
    assert_eq!(
        resume(&runs, &j.entries, None, &BTreeMap::new(), REST_S, 0),
        Err(ResumeError::UnknownRun {
            line: 2,
            run: "z/s/run-01".into()
        })
    );

    let mut j = J::new();
    j.push(Event::RunDone {
        run: runs[0].id.clone(),
        file: "elsewhere.mcap".into(),
        sha256: "x".into(),
        metrics: None,
        summary: serde_json::json!(null),
    });
    assert!(matches!(
        resume(&runs, &j.entries, None, &BTreeMap::new(), REST_S, 0),
        Err(ResumeError::FileMismatch { line: 2, .. })
    ));
}

#[test]
fn aside_names_skip_taken_ones() {
    let mut taken = BTreeSet::from(["f.mcap.failed-1".to_string(), "f.mcap.failed-3".to_string()]);
    assert_eq!(
        aside_name("f.mcap", "failed", &mut taken),
        "f.mcap.failed-2"
    );
    assert_eq!(
        aside_name("f.mcap", "failed", &mut taken),
        "f.mcap.failed-4"
    );
    assert_eq!(
        aside_name("f.mcap", "corrupt", &mut taken),
        "f.mcap.corrupt-1"
    );
}
