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

/// A journal under construction over the plan's [`runs`], one second per line.
struct J {
    runs: Vec<PlannedRun>,
    entries: Vec<Entry>,
}

impl J {
    fn new() -> Self {
        let mut j = J {
            runs: runs(),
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

    /// `t` of line `line` (0 is the start).
    fn t_of(&self, line: usize) -> u64 {
        self.entries[line].t_unix_ns
    }

    fn push(&mut self, event: Event) -> &mut Self {
        let t_unix_ns = self.t();
        self.entries.push(Entry { t_unix_ns, event });
        self
    }

    fn started(&mut self, run: usize) -> &mut Self {
        let run = &self.runs[run];
        let event = Event::RunStarted {
            run: run.id.clone(),
            attempt: 1,
            file: run.file.display().to_string(),
            noise_seed: run.noise_seed,
        };
        self.push(event)
    }

    fn done(&mut self, run: usize) -> &mut Self {
        self.started(run);
        let run = &self.runs[run];
        let event = Event::RunDone {
            run: run.id.clone(),
            file: run.file.display().to_string(),
            sha256: sha(run),
            metrics: None,
            summary: serde_json::json!({}),
            oil_start_c: None,
            oil_end_c: None,
        };
        self.push(event)
    }

    /// Every planned run done, then `campaign_done`.
    fn all_done(&mut self) -> &mut Self {
        for run in 0..self.runs.len() {
            self.done(run);
        }
        self.push(Event::CampaignDone {
            completed: 8,
            skipped: 0,
        })
    }

    fn failed(&mut self, run: usize, then: FailureAction) -> &mut Self {
        self.started(run);
        let event = Event::RunFailed {
            run: self.runs[run].id.clone(),
            attempt: 1,
            reason: "trip".into(),
            file: None,
            then,
        };
        self.push(event)
    }

    /// Disk state: the finished recordings of runs `done`, with their journaled checksums.
    fn disk(&self, done: &[usize]) -> Disk {
        let mut disk = Disk(BTreeMap::new());
        for &run in done {
            let run = &self.runs[run];
            let f = disk.0.entry(run.index).or_default();
            f.final_sha256 = Some(sha(run));
            f.taken.insert(file_name(run));
        }
        disk
    }

    /// A `.partial` of run `run` beside what `disk` has.
    fn with_partial(&self, mut disk: Disk, run: usize) -> Disk {
        let run = &self.runs[run];
        let f = disk.0.entry(run.index).or_default();
        f.partial = true;
        f.taken.insert(format!("{}.partial", file_name(run)));
        disk
    }

    /// `resume` of the plan over this journal (its tail whole) and `disk` at `now_ns`, 60 s rests.
    fn resume_at(&self, disk: &Disk, now_ns: u64) -> Resumption {
        self.resume_with(None, disk, now_ns).unwrap()
    }

    fn resume_with(
        &self,
        torn: Option<&TornTail>,
        disk: &Disk,
        now_ns: u64,
    ) -> Result<Resumption, ResumeError> {
        resume(&self.runs, &self.entries, torn, &disk.0, REST_S, now_ns)
    }
}

/// What is on disk, by run index.
struct Disk(BTreeMap<u32, RunFiles>);

impl Disk {
    fn run(&mut self, index: u32) -> &mut RunFiles {
        self.0.get_mut(&index).unwrap()
    }

    /// The same, run `index`'s recording hashing to `sha256` now.
    fn hashing(mut self, index: u32, sha256: &str) -> Self {
        self.run(index).final_sha256 = Some(sha256.into());
        self
    }
}

/// The checksum the journal records for a run in these tests.
fn sha(run: &PlannedRun) -> String {
    format!("sha-of-{}", run.id)
}

fn file_name(run: &PlannedRun) -> String {
    run.file.file_name().unwrap().to_string_lossy().into_owned()
}

fn p(s: &str) -> PathBuf {
    PathBuf::from(s)
}

/// Whether `note` says every one of `words`.
fn says(note: &str, words: &[&str]) -> bool {
    words.iter().all(|w| note.contains(w))
}

/// The resumption's notes hold one that says every one of `words`.
#[track_caller]
fn assert_noted(r: &Resumption, words: &[&str]) {
    assert!(
        r.notes.iter().any(|n| says(n, words)),
        "no note says {words:?}: {:?}",
        r.notes
    );
}

#[test]
fn fresh_campaign_has_everything_pending_and_no_rest() {
    let j = J::new();
    let r = j.resume_at(&j.disk(&[]), j.t());
    assert_eq!(r.pending, (0..8).collect::<Vec<u32>>());
    assert!(r.completed.is_empty() && r.moves.is_empty() && r.notes.is_empty());
    assert_eq!(r.last_variant, None);
    assert_eq!(r.rest_until_ns, None);
    assert!(!r.was_done);
}

#[test]
fn verified_runs_are_kept_and_the_rest_counts_from_the_last_run_end() {
    let mut j = J::new();
    j.done(0).done(1);
    let end = j.entries.last().unwrap().t_unix_ns;
    let r = j.resume_at(&j.disk(&[0, 1]), j.t() + 5 * S);
    assert_eq!(r.completed, [0, 1]);
    assert_eq!(r.pending, (2..8).collect::<Vec<u32>>());
    assert_eq!(r.last_variant, Some(0));
    assert_eq!(r.rest_until_ns, Some(end + 60 * S));
    assert!(r.moves.is_empty(), "{:?}", r.moves);
    assert!(r.notes.is_empty(), "{:?}", r.notes);
}

#[test]
fn a_run_killed_mid_way_is_redone_and_its_partial_moved_aside() {
    let mut j = J::new();
    j.done(0).started(1);
    let disk = j.with_partial(j.disk(&[0]), 1);
    let now = j.t() + 3 * S;
    let r = j.resume_at(&disk, now);
    assert_eq!(r.completed, [0]);
    assert_eq!(r.pending[0], 1);
    assert_eq!(r.moves.len(), 1);
    assert_eq!(r.moves[0].from, p("runs/a/s/run-02.mcap.partial"));
    assert_eq!(r.moves[0].to, p("runs/a/s/run-02.mcap.interrupted-1"));
    assert_noted(&r, &["a/s/run-02", "interrupted"]);
    // The run's end is unknown: a whole rest from now.
    assert_eq!(r.rest_until_ns, Some(now + 60 * S));
    assert_eq!(r.last_variant, Some(0));
}

#[test]
fn a_finished_file_the_journal_never_heard_of_is_moved_aside() {
    // Killed between the recorder's rename and the journal's run_done.
    let mut j = J::new();
    j.started(0);
    let r = j.resume_at(&j.disk(&[0]).hashing(0, "whatever"), j.t());
    assert_eq!(r.pending[0], 0);
    assert_eq!(r.moves[0].from, p("runs/a/s/run-01.mcap"));
    assert_eq!(r.moves[0].to, p("runs/a/s/run-01.mcap.interrupted-1"));
}

#[test]
fn both_a_final_file_and_a_partial_get_distinct_names() {
    let mut j = J::new();
    j.started(0);
    let mut disk = j.with_partial(j.disk(&[0]), 0);
    disk.run(0).taken.insert("run-01.mcap.interrupted-1".into());
    let r = j.resume_at(&disk, j.t());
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
    let mut j = J::new();
    j.done(0).done(1);
    let r = j.resume_at(&j.disk(&[1]), j.t());
    assert_eq!(r.completed, [1]);
    assert_eq!(r.pending[..2], [0, 2]);
    assert_noted(&r, &["a/s/run-01", "missing"]);
}

#[test]
fn a_done_run_whose_checksum_changed_is_moved_aside_and_redone() {
    let mut j = J::new();
    j.done(0);
    let r = j.resume_at(&j.disk(&[0]).hashing(0, "tampered"), j.t());
    assert!(r.completed.is_empty());
    assert_eq!(r.pending[0], 0);
    assert_eq!(r.moves[0].to, p("runs/a/s/run-01.mcap.corrupt-1"));
    assert!(says(&r.notes[0], &["tampered", "redone"]), "{:?}", r.notes);
}

#[test]
fn a_stray_partial_beside_a_verified_run_is_moved_and_the_run_kept() {
    let mut j = J::new();
    j.done(0);
    let r = j.resume_at(&j.with_partial(j.disk(&[0]), 0), j.t());
    assert_eq!(r.completed, [0]);
    assert_eq!(r.moves.len(), 1);
    assert_eq!(r.moves[0].from, p("runs/a/s/run-01.mcap.partial"));
}

#[test]
fn an_interrupted_rest_ends_when_it_was_journaled_to_end() {
    let mut j = J::new();
    j.done(0);
    let until = j.t() + 60 * S;
    j.push(Event::RestStarted {
        until,
        rest_s: REST_S,
        until_oil_c: None,
        max_until: None,
        oil_c: None,
    });
    let r = j.resume_at(&j.disk(&[0]), j.t() + 20 * S);
    assert_eq!(r.rest_until_ns, Some(until));
    assert_eq!(r.pending[0], 1);
}

#[test]
fn an_interrupted_rest_that_waits_for_the_oil_keeps_both_its_ends_and_the_last_reading() {
    let mut j = J::new();
    j.started(0);
    let run = &j.runs[0];
    let done_t = j.t() + S;
    j.entries.push(Entry {
        t_unix_ns: done_t,
        event: Event::RunDone {
            run: run.id.clone(),
            file: run.file.display().to_string(),
            sha256: sha(run),
            metrics: None,
            summary: serde_json::json!({}),
            oil_start_c: Some(39.5),
            oil_end_c: Some(41.0),
        },
    });
    let until = j.t() + 60 * S;
    let max_until = j.t() + 1800 * S;
    let rest = |until, max_until| Event::RestStarted {
        until,
        rest_s: REST_S,
        until_oil_c: Some(40.0),
        max_until: Some(max_until),
        oil_c: Some(41.0),
    };
    j.push(rest(until, max_until));
    let r = j.resume_at(&j.disk(&[0]), j.t() + 300 * S);
    assert_eq!(r.pending[0], 1);
    assert_eq!(r.rest_until_ns, Some(until));
    assert_eq!(r.rest_max_until_ns, Some(max_until));
    assert_eq!(r.last_oil_end, Some((0, 41.0, done_t)));
    // Resumed and interrupted again: the rest journaled again keeps the first one's latest end
    // (a resume cannot stretch the longest rest).
    j.push(Event::CampaignResumed {
        clock: rigd::campaign::ClockKind::Virtual,
        bench: "simulated".into(),
    });
    j.push(rest(until, max_until + 1000 * S));
    let r = j.resume_at(&j.disk(&[0]), j.t() + 300 * S);
    assert_eq!(r.rest_max_until_ns, Some(max_until));
    // A rest that stopped the campaign with the oil still hot is over: the resumed campaign's
    // rest gets its own latest end (what is owed of rest_s is kept).
    let mut stopped = J::new();
    stopped.entries = j.entries.clone();
    stopped.push(Event::CampaignStopped {
        reason: "the oil reads 41.00 C after the longest rest".into(),
    });
    let r = stopped.resume_at(&stopped.disk(&[0]), stopped.t() + 300 * S);
    assert_eq!(r.rest_max_until_ns, None);
    assert_eq!(r.rest_until_ns, Some(until));
    // A run started since: the rest is over, its ends forgotten; the interrupted run left no
    // reading at its end.
    j.started(1);
    let r = j.resume_at(&j.disk(&[0]), j.t());
    assert_eq!(r.rest_max_until_ns, None);
    assert_eq!(r.last_oil_end, None);
}

#[test]
fn skipped_runs_stay_skipped_and_stopped_ones_are_redone() {
    let mut j = J::new();
    j.failed(0, FailureAction::Skip)
        .done(1)
        .failed(2, FailureAction::Stop)
        .push(Event::CampaignStopped {
            reason: "trip".into(),
        });
    let r = j.resume_at(&j.disk(&[1]), j.t());
    assert_eq!(r.skipped, [0]);
    assert_eq!(r.completed, [1]);
    assert_eq!(r.pending, (2..8).collect::<Vec<u32>>());
    assert_noted(&r, &["skipped", "a/s/run-01"]);
    // Rest from the failed run's end.
    let failed_t = j.t_of(j.entries.len() - 2);
    assert_eq!(r.rest_until_ns, Some(failed_t + 60 * S));
}

#[test]
fn a_retry_pending_when_killed_is_made_again() {
    let mut j = J::new();
    j.failed(0, FailureAction::Retry);
    let r = j.resume_at(&j.disk(&[]), j.t());
    assert_eq!(r.pending[0], 0);
}

#[test]
fn a_done_campaign_has_nothing_left() {
    let mut j = J::new();
    j.all_done();
    let r = j.resume_at(&j.disk(&[0, 1, 2, 3, 4, 5, 6, 7]), j.t());
    assert!(r.was_done);
    assert!(r.pending.is_empty());
    assert_eq!(r.completed.len(), 8);
    assert_eq!(r.last_variant, Some(1));
}

#[test]
fn a_done_campaign_with_a_lost_file_redoes_only_that_run() {
    let mut j = J::new();
    j.all_done();
    let r = j.resume_at(&j.disk(&[0, 1, 2, 3, 4, 6, 7]), j.t());
    assert_eq!(r.pending, [5]);
    // A redone corrupt run that then completes is kept on the next resume.
    j.done(5);
    let r = j.resume_at(&j.disk(&[0, 1, 2, 3, 4, 5, 6, 7]), j.t());
    assert!(r.pending.is_empty());
}

#[test]
fn other_events_do_not_disturb_the_state() {
    let mut j = J::new();
    j.push(Event::VariantConfirmed {
        variant: "a".into(),
        by: ConfirmedBy::YesFlag,
    })
    .done(0)
    .push(Event::Operator {
        action: rigd::campaign::OperatorAction::Stop,
    })
    .push(Event::StoppedByOperator { immediate: false })
    .push(Event::CampaignResumed {
        clock: ClockKind::Virtual,
        bench: "simulated".into(),
    })
    .push(Event::Note {
        message: "x".into(),
    });
    let end = j.t_of(3); // the run_done
    let r = j.resume_at(&j.disk(&[0]), j.t());
    assert_eq!(r.completed, [0]);
    assert_eq!(r.rest_until_ns, Some(end + 60 * S));
}

#[test]
fn a_torn_tail_is_noted() {
    let j = J::new();
    let torn = TornTail {
        offset: 100,
        bytes: b"{\"t\":\"2026-".to_vec(),
    };
    let r = j.resume_with(Some(&torn), &j.disk(&[]), j.t()).unwrap();
    assert!(says(&r.notes[0], &["cut short", "2026-"]), "{:?}", r.notes);
}

#[test]
fn journals_that_do_not_fit_the_plan_are_refused() {
    let mut j = J::new();
    let no_files = j.disk(&[]);
    let first_line = j.entries.clone();
    j.entries.clear();
    assert_eq!(j.resume_with(None, &no_files, 0), Err(ResumeError::Empty));

    j.entries.push(Entry {
        t_unix_ns: T0,
        event: Event::Note {
            message: "x".into(),
        },
    });
    assert!(matches!(
        j.resume_with(None, &no_files, 0),
        Err(ResumeError::NoStart { found }) if found == "note"
    ));

    j.entries = first_line.clone();
    j.push(Event::RunStarted {
        run: "z/s/run-01".into(),
        attempt: 1,
        file: "runs/z/s/run-01.mcap".into(),
        noise_seed: 0,
    });
    assert_eq!(
        j.resume_with(None, &no_files, 0),
        Err(ResumeError::UnknownRun {
            line: 2,
            run: "z/s/run-01".into()
        })
    );

    j.entries = first_line;
    j.push(Event::RunDone {
        run: j.runs[0].id.clone(),
        file: "elsewhere.mcap".into(),
        sha256: "x".into(),
        metrics: None,
        summary: serde_json::json!(null),
        oil_start_c: None,
        oil_end_c: None,
    });
    assert!(matches!(
        j.resume_with(None, &no_files, 0),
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
