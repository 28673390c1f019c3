//! The campaign runner: executes a [`Resumption`] (a fresh campaign is one with every run
//! pending) with a [`RunExecutor`]: for each run, the variant confirmation when the variant
//! changes, the rest owed, moving aside what is in the run's way, the run itself, and the
//! decision after a failure; every step journaled and broadcast, the operator's requests read
//! between and during steps.
//!
//! Order of the steps before a run: pause (if asked), confirm the variant (first run of a variant
//! in this process), rest (only between runs of the same variant: a variant change means new
//! hardware, whose oil is at rest), clear the way, run. With the plan's `rest_until_oil_c` the
//! rest also waits for the oil ([`super::oil_rest`]), and the oil is read before every run, a
//! variant's first included: a run does not start hot.

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use rig_core::limits::PAUSE_LINES_PER_RUN;
use tokio::sync::watch;

use super::clock::CampaignClock;
use super::control::{CampaignEvent, CampaignStatus, ControlLink, Phase, Requests, StopRequest};
use super::executor::{FailureKind, RunAttempt, RunExecutor, RunFailed, RunState};
use super::folder::{self, FolderError};

use super::journal::{
    ConfirmedBy, Entry, Event, FailureAction, JournalError, JournalWriter, OperatorAction,
};
use super::oil_rest::{OilRest, RestStep, expected_rest_s};
use super::plan::FailurePolicy;
use super::plan_load::Plan;
use super::resume::{Resumption, clear_way, secs_to_ns};
use super::schedule::PlannedRun;

/// How a variant gets confirmed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfirmMode {
    /// Ask the technician (through the control handle) and wait.
    Ask,
    /// Confirmed without asking (simulated bench only), journaled with who decided.
    Skip(ConfirmedBy),
}

/// How a campaign session ended. In JSON (`rigd campaign run --json`) tagged by `result`, as the
/// daemon's `CampaignOutcome`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "result", rename_all = "snake_case")]
pub enum Outcome {
    /// No run left to make.
    Completed {
        /// Runs completed, over the whole campaign.
        completed: u32,
        /// Runs skipped after failing, over the whole campaign.
        skipped: u32,
    },
    /// The operator stopped it; `immediate` if the current run was cut short.
    StoppedByOperator {
        /// The current run was cut short rather than finished.
        immediate: bool,
    },
    /// A run failed and the plan (or the kind of failure) says stop.
    StoppedOnFailure {
        /// The run that failed.
        run: String,
        /// Why, as journaled.
        reason: String,
        /// What kind of failure.
        kind: FailureKind,
    },
}

/// Why the runner could not go on: the campaign folder itself is in trouble.
#[derive(Debug, thiserror::Error)]
pub enum RunnerError {
    /// The journal could not be appended to.
    #[error(transparent)]
    Journal(#[from] JournalError),
    /// A file in the campaign folder could not be read, hashed or moved aside.
    #[error(transparent)]
    Folder(#[from] FolderError),
    /// The executor reported a recording at another path than the attempt's: a bug, refused
    /// rather than journaled wrongly.
    #[error("run {run}: the run engine reported its recording at {got}, not at {expected}")]
    RecordingElsewhere {
        /// The run's id.
        run: String,
        /// The path the attempt gave.
        expected: PathBuf,
        /// The path the executor reported.
        got: PathBuf,
    },
}

/// Journal lines, written and then broadcast.
struct Log {
    journal: JournalWriter,
    clock: CampaignClock,
    link_events: tokio::sync::broadcast::Sender<CampaignEvent>,
    /// The pause state the journal last recorded.
    pause_journaled: bool,
    /// Pause and resume lines written since the current run started.
    pause_lines: u32,
}

impl Log {
    /// Journals a pause (`true`) or its lifting, when it differs from what the journal last says.
    /// Past [`PAUSE_LINES_PER_RUN`] lines in a run a request is journaled only when it takes
    /// effect (`taking_effect`: the campaign waits, or goes on, or a run starts), so a client
    /// toggling pause cannot grow the journal (one fsync'd line each) without end.
    fn journal_pause(&mut self, pause: bool, taking_effect: bool) -> Result<(), JournalError> {
        if pause == self.pause_journaled
            || (!taking_effect && f64::from(self.pause_lines) >= PAUSE_LINES_PER_RUN.max)
        {
            return Ok(());
        }
        let action = if pause {
            OperatorAction::Pause
        } else {
            OperatorAction::Resume
        };
        self.write(Event::Operator { action })?;
        super::hooks::operator_request();
        self.pause_journaled = pause;
        self.pause_lines += 1;
        Ok(())
    }

    fn write(&mut self, event: Event) -> Result<(), JournalError> {
        let entry = Entry {
            t_unix_ns: self.clock.now_ns(),
            event,
        };
        self.journal.append(&entry)?;
        // No observer is not an error.
        let _ = self.link_events.send(CampaignEvent::Journal(entry));
        Ok(())
    }
}

/// One process's run of a campaign.
pub struct CampaignRunner<E> {
    dir: PathBuf,
    plan: Arc<Plan>,
    runs: Vec<PlannedRun>,
    log: Log,
    clock: CampaignClock,
    confirm: ConfirmMode,
    executor: E,
    requests: watch::Receiver<Requests>,
    requests_tx: Arc<watch::Sender<Requests>>,
    status: watch::Sender<CampaignStatus>,
    /// The requests as last journaled.
    seen: Requests,
    queue: VecDeque<u32>,
    completed: BTreeSet<u32>,
    skipped: BTreeSet<u32>,
    /// Campaign-clock durations of the runs made in this process, for the time left.
    run_durations_s: Vec<f64>,
    /// Campaign-clock durations of the rests that waited for the oil in this process, for the
    /// time left.
    oil_rests_s: Vec<f64>,
}

/// How a rest that waits for the oil ended.
enum OilWait {
    /// The run may start.
    Go,
    /// The operator stopped the campaign.
    Stopped,
    /// The oil was still hot (or unknown) at the rest's latest end: why, for the journal.
    TooHot(String),
}

/// What one attempt came to.
enum Attempt {
    Done,
    Failed(RunFailed),
}

impl<E: RunExecutor> CampaignRunner<E> {
    /// A runner for the campaign in `dir` (its `plan`, its open `journal`), timing on `clock`,
    /// confirming variants as `confirm` says, making runs with `executor`, reading requests from
    /// and publishing status on `link`.
    pub fn new(
        dir: PathBuf,
        plan: Arc<Plan>,
        journal: JournalWriter,
        clock: CampaignClock,
        confirm: ConfirmMode,
        executor: E,
        link: ControlLink,
    ) -> Self {
        let runs = plan.runs();
        let seen = link.requests.borrow().clone();
        Self {
            dir,
            runs,
            plan,
            log: Log {
                journal,
                clock,
                link_events: link.events.clone(),
                pause_journaled: seen.pause,
                pause_lines: 0,
            },
            clock,
            confirm,
            executor,
            requests: link.requests,
            requests_tx: link.requests_tx,
            status: link.status,
            seen,
            queue: VecDeque::new(),
            completed: BTreeSet::new(),
            skipped: BTreeSet::new(),
            run_durations_s: Vec::new(),
            oil_rests_s: Vec::new(),
        }
    }

    /// A runner for a started or resumed session.
    pub fn from_session(
        session: super::session::Session,
        confirm: ConfirmMode,
        executor: E,
        link: ControlLink,
    ) -> (Self, Resumption) {
        let runner = Self::new(
            session.dir,
            session.plan,
            session.journal,
            session.clock,
            confirm,
            executor,
            link,
        );
        (runner, session.resumption)
    }

    /// Runs the campaign from `start` until no run is left, the operator stops it or a failure
    /// does.
    pub async fn run(self, start: Resumption) -> Result<Outcome, RunnerError> {
        let outcome = self.run_to_end(start).await;
        // A test hold nothing ended (see `hooks`) must not outlive the runner.
        super::hooks::end_hold();
        outcome
    }

    async fn run_to_end(mut self, start: Resumption) -> Result<Outcome, RunnerError> {
        for note in &start.notes {
            self.log.write(Event::Note {
                message: note.clone(),
            })?;
        }
        for m in &start.moves {
            folder::move_aside(&self.dir, m)?;
            self.log.write(Event::FileMovedAside {
                from: folder::rel_string(&m.from),
                to: folder::rel_string(&m.to),
                why: m.why.clone(),
            })?;
        }
        self.completed = start.completed.iter().copied().collect();
        self.skipped = start.skipped.iter().copied().collect();
        self.queue = start.pending.iter().copied().collect();
        let mut last_variant = start.last_variant;
        let mut rest_until = start.rest_until_ns;
        let mut rest_max_until = start.rest_max_until_ns;
        let mut confirmed: Option<usize> = None;
        let mut failures: BTreeMap<u32, u32> = BTreeMap::new();
        let rest_ns = secs_to_ns(self.plan.rest_s);

        while let Some(&index) = self.queue.front() {
            self.note_requests()?;
            if self.seen.stop != StopRequest::None {
                return self.stopped(false);
            }
            if self.seen.pause && !self.wait_paused().await? {
                return self.stopped(false);
            }
            let run = self.runs[index as usize].clone();
            if confirmed != Some(run.variant) {
                if !self.confirm_variant(&run).await? {
                    return self.stopped(false);
                }
                confirmed = Some(run.variant);
            }
            let owed = rest_until.filter(|_| last_variant == Some(run.variant));
            if let Some(limit_c) = self.plan.rest_until_oil_c {
                // Before every run, a variant's first included: a run does not start hot.
                let max_until = rest_max_until.take();
                match self.rest_for_oil(&run, owed, max_until, limit_c).await? {
                    OilWait::Go => {}
                    OilWait::Stopped => return self.stopped(false),
                    OilWait::TooHot(reason) => {
                        self.log.write(Event::CampaignStopped {
                            reason: reason.clone(),
                        })?;
                        self.publish(Phase::Finished {
                            outcome: format!("stopped: {reason}"),
                        });
                        return Ok(Outcome::StoppedOnFailure {
                            run: run.id,
                            reason,
                            kind: FailureKind::Runtime,
                        });
                    }
                }
            } else if let Some(until) = owed
                && !self.rest(until).await?
            {
                return self.stopped(false);
            }
            let attempt = failures.get(&index).copied().unwrap_or(0) + 1;
            let started_ns = self.clock.now_ns();
            let result = self.attempt(&run, attempt).await?;
            let ended_ns = self.clock.now_ns();
            self.run_durations_s
                .push((ended_ns.saturating_sub(started_ns)) as f64 * 1e-9);
            last_variant = Some(run.variant);
            rest_until = Some(ended_ns.saturating_add(rest_ns));
            match result {
                // The next step (rest, confirmation, run, end) publishes the new count.
                Attempt::Done => {
                    self.queue.pop_front();
                    self.completed.insert(index);
                }
                Attempt::Failed(failed) => {
                    let count = failures.entry(index).or_default();
                    *count += 1;
                    let then = decide(
                        self.plan.on_failure,
                        failed.kind,
                        *count,
                        self.plan.max_retries,
                    );
                    let file = self.set_aside_failed(&run, failed.kind)?;
                    self.log.write(Event::RunFailed {
                        run: run.id.clone(),
                        attempt,
                        reason: failed.reason.clone(),
                        file,
                        then,
                    })?;
                    match then {
                        FailureAction::Retry => {}
                        FailureAction::Skip => {
                            self.queue.pop_front();
                            self.skipped.insert(index);
                        }
                        FailureAction::Stop if failed.kind == FailureKind::Stopped => {
                            return self.stopped(true);
                        }
                        FailureAction::Stop => {
                            let reason = match (failed.kind, self.plan.on_failure) {
                                (FailureKind::BadInput, _) => format!(
                                    "{} cannot be made as planned: {}",
                                    run.id, failed.reason
                                ),
                                (_, FailurePolicy::Retry) => format!(
                                    "{} failed {} times, the last: {}",
                                    run.id, count, failed.reason
                                ),
                                _ => format!("{} failed: {}", run.id, failed.reason),
                            };
                            self.log.write(Event::CampaignStopped {
                                reason: reason.clone(),
                            })?;
                            self.publish(Phase::Finished {
                                outcome: format!("stopped: {reason}"),
                            });
                            return Ok(Outcome::StoppedOnFailure {
                                run: run.id,
                                reason: failed.reason,
                                kind: failed.kind,
                            });
                        }
                    }
                }
            }
        }
        let (completed, skipped) = (self.completed.len() as u32, self.skipped.len() as u32);
        self.log.write(Event::CampaignDone { completed, skipped })?;
        self.publish(Phase::Finished {
            outcome: format!("done: {completed} runs completed, {skipped} skipped"),
        });
        Ok(Outcome::Completed { completed, skipped })
    }

    fn stopped(&mut self, immediate: bool) -> Result<Outcome, RunnerError> {
        self.log.write(Event::StoppedByOperator { immediate })?;
        self.publish(Phase::Finished {
            outcome: "stopped by the operator".into(),
        });
        Ok(Outcome::StoppedByOperator { immediate })
    }

    /// One attempt: clear the way, journal the start, run with the operator's stop forwarded,
    /// journal the result.
    async fn attempt(&mut self, run: &PlannedRun, attempt: u32) -> Result<Attempt, RunnerError> {
        folder::create_run_dir(&self.dir, run)?;
        let mut files = folder::run_files(&self.dir, run)?;
        for m in clear_way(run, &mut files, "interrupted") {
            folder::move_aside(&self.dir, &m)?;
            self.log.write(Event::FileMovedAside {
                from: folder::rel_string(&m.from),
                to: folder::rel_string(&m.to),
                why: m.why.clone(),
            })?;
        }
        let file = folder::rel_string(&run.file);
        // A change the cap left unjournaled in the last run: the journal says what this one starts in.
        self.log.journal_pause(self.seen.pause, true)?;
        self.log.write(Event::RunStarted {
            run: run.id.clone(),
            attempt,
            file: file.clone(),
            noise_seed: run.noise_seed,
        })?;
        self.log.pause_lines = 0;
        self.publish(Phase::Running {
            run: run.id.clone(),
            attempt,
            index: run.index,
            state: RunState::default(),
        });
        let out_path = self.dir.join(&run.file);
        let job = RunAttempt {
            run: run.clone(),
            attempt,
            out_path: out_path.clone(),
            wall_clock_origin: self.clock.now_system(),
        };
        let (stop_tx, stop_rx) = watch::channel(self.seen.stop);
        let (state_tx, mut state_rx) = watch::channel(RunState::default());
        let mut shown = RunState::default();
        let mut state_open = true;
        // The time left with the current run counted at the mean, to swap in what it has left.
        let (eta_s, mean_run_s) = (self.eta_s(&Phase::Starting), self.mean_run_s());
        let result = {
            let Self {
                executor,
                requests,
                log,
                seen,
                status,
                ..
            } = self;
            let execution = executor.execute(&job, stop_rx, state_tx);
            tokio::pin!(execution);
            loop {
                tokio::select! {
                    result = &mut execution => break result,
                    changed = state_rx.changed(), if state_open => {
                        if changed.is_err() {
                            // The executor dropped its end: it will say no more.
                            state_open = false;
                            continue;
                        }
                        let state = state_rx.borrow_and_update().clone();
                        // A new step, or another whole second into the run: enough for a display.
                        if state.step != shown.step || state.t_s.floor() != shown.t_s.floor() {
                            shown = state.clone();
                            status.send_modify(|s| {
                                if let Phase::Running { state: current, .. } = &mut s.phase {
                                    if state.total_s > 0.0 {
                                        let left_s = (state.total_s - state.t_s).max(0.0);
                                        s.eta_s = (eta_s - mean_run_s + left_s).max(0.0);
                                    }
                                    *current = state.clone();
                                }
                            });
                            let _ = log.link_events.send(CampaignEvent::Status(status.borrow().clone()));
                        }
                    }
                    changed = requests.changed() => {
                        if changed.is_err() {
                            // The handle is gone: nobody can ask for anything any more.
                            break execution.await;
                        }
                        let now = requests.borrow_and_update().clone();
                        journal_requests(log, seen, &now)?;
                        status.send_modify(|s| {
                            s.pause_requested = now.pause;
                            s.stop_requested = now.stop;
                        });
                        let _ = stop_tx.send(now.stop);
                    }
                }
            }
        };
        match result {
            Ok(success) => {
                if success.recording != out_path {
                    return Err(RunnerError::RecordingElsewhere {
                        run: run.id.clone(),
                        expected: out_path,
                        got: success.recording,
                    });
                }
                let sha256 = folder::sha256_file(&out_path)?;
                let oil = |key: &str| success.summary.get(key).and_then(|v| v.as_f64());
                let (oil_start_c, oil_end_c) = (oil("oil_start_c"), oil("oil_end_c"));
                self.log.write(Event::RunDone {
                    run: run.id.clone(),
                    file,
                    sha256,
                    metrics: success.metrics.map(Box::new),
                    summary: success.summary,
                    oil_start_c,
                    oil_end_c,
                })?;
                Ok(Attempt::Done)
            }
            Err(failed) => Ok(Attempt::Failed(failed)),
        }
    }

    /// Moves what a failed (or stopped) run left out of the way of the next attempt; returns
    /// where its recording went.
    fn set_aside_failed(
        &mut self,
        run: &PlannedRun,
        kind: FailureKind,
    ) -> Result<Option<String>, RunnerError> {
        let why = if kind == FailureKind::Stopped {
            "stopped"
        } else {
            "failed"
        };
        let mut files = folder::run_files(&self.dir, run)?;
        let moves = clear_way(run, &mut files, why);
        for m in &moves {
            folder::move_aside(&self.dir, m)?;
        }
        // The finished file comes first in `clear_way`'s moves, then the `.partial`.
        Ok(moves.first().map(|m| folder::rel_string(&m.to)))
    }

    async fn confirm_variant(&mut self, run: &PlannedRun) -> Result<bool, RunnerError> {
        let variant = &self.plan.variants[run.variant];
        let by = match self.confirm {
            ConfirmMode::Skip(by) => by,
            ConfirmMode::Ask => {
                let name = variant.name.clone();
                self.requests_tx.send_modify(|r| {
                    r.awaiting = Some(name.clone());
                    r.confirmed = None;
                });
                self.publish(Phase::AwaitingConfirmation {
                    variant: name.clone(),
                    suspension: variant.suspension_path.display().to_string(),
                });
                loop {
                    let now = self.requests.borrow_and_update().clone();
                    journal_requests(&mut self.log, &mut self.seen, &now)?;
                    if now.stop != StopRequest::None {
                        self.requests_tx.send_modify(|r| r.awaiting = None);
                        return Ok(false);
                    }
                    if now.confirmed.as_deref() == Some(name.as_str()) {
                        break;
                    }
                    if self.requests.changed().await.is_err() {
                        return Ok(false);
                    }
                }
                self.requests_tx.send_modify(|r| {
                    r.awaiting = None;
                    r.confirmed = None;
                });
                ConfirmedBy::Operator
            }
        };
        self.log.write(Event::VariantConfirmed {
            variant: variant.name.clone(),
            by,
        })?;
        Ok(true)
    }

    /// Rests until `until_ns` (at most `rest_s` from now); false if the operator stopped it.
    async fn rest(&mut self, until_ns: u64) -> Result<bool, RunnerError> {
        let rest_s = self.plan.rest_s;
        let left = self
            .clock
            .until(until_ns)
            .min(Duration::from_secs_f64(rest_s));
        if left.is_zero() {
            return Ok(true);
        }
        let until = self
            .clock
            .now_ns()
            .saturating_add(u64::try_from(left.as_nanos()).unwrap_or(u64::MAX));
        self.log.write(Event::RestStarted {
            until,
            rest_s,
            until_oil_c: None,
            max_until: None,
            oil_c: None,
        })?;
        loop {
            let left = self.clock.until(until);
            self.publish(Phase::Resting {
                remaining_s: left.as_secs_f64(),
                rest_s,
                oil_c: None,
                until_oil_c: None,
            });
            if left.is_zero() {
                return Ok(true);
            }
            tokio::select! {
                () = tokio::time::sleep(left.min(Duration::from_secs(1))) => {}
                changed = self.requests.changed() => {
                    if changed.is_err() {
                        continue;
                    }
                    self.note_requests()?;
                    if self.seen.stop != StopRequest::None {
                        return Ok(false);
                    }
                }
            }
        }
    }

    /// The rest before `run` with the plan's `rest_until_oil_c` (`limit_c`): at least what is
    /// `owed` of the plan's rest (none for a variant's first run), and until the oil reads below
    /// the limit, at most until `max_until` (an interrupted rest's, or `rest_max_s` from now).
    /// The decisions are [`OilRest::next`]'s; the oil is read through the executor. A run that
    /// owes no rest and finds the oil cool starts at once, with nothing journaled.
    async fn rest_for_oil(
        &mut self,
        run: &PlannedRun,
        owed: Option<u64>,
        max_until: Option<u64>,
        limit_c: f64,
    ) -> Result<OilWait, RunnerError> {
        let rest_s = self.plan.rest_s;
        let started_ns = self.clock.now_ns();
        // What is left of the owed rest, at most a whole rest_s (as `rest`).
        let min_until_ns = owed.map_or(started_ns, |until| {
            until.clamp(started_ns, started_ns.saturating_add(secs_to_ns(rest_s)))
        });
        let rest = OilRest {
            min_until_ns,
            max_until_ns: max_until
                .unwrap_or_else(|| started_ns.saturating_add(secs_to_ns(self.plan.rest_max_s))),
            limit_c,
        };
        let (mut oil_c, mut why_unknown) = self.read_oil(run.variant).await;
        if rest.next(started_ns, oil_c) == RestStep::Done {
            return Ok(OilWait::Go);
        }
        self.log.write(Event::RestStarted {
            until: rest.min_until_ns,
            rest_s,
            until_oil_c: Some(limit_c),
            max_until: Some(rest.max_until_ns),
            oil_c,
        })?;
        loop {
            let now = self.clock.now_ns();
            let read_at = match rest.next(now, oil_c) {
                RestStep::Done => {
                    let rested_s = now.saturating_sub(started_ns) as f64 * 1e-9;
                    self.oil_rests_s.push(rested_s);
                    self.log.write(Event::RestEnded {
                        rested_s,
                        // `Done` only on a reading.
                        oil_c: oil_c.unwrap_or(f64::NAN),
                    })?;
                    return Ok(OilWait::Go);
                }
                RestStep::TooHot => {
                    let reason = rest.too_hot_reason(oil_c, self.plan.rest_max_s, &why_unknown);
                    return Ok(OilWait::TooHot(reason));
                }
                RestStep::ReadAt(at) => at,
            };
            // The countdown, about once a second, until the next reading.
            loop {
                let left = self.clock.until(read_at);
                let elapsed_s = self.clock.now_ns().saturating_sub(started_ns) as f64 * 1e-9;
                let expected_s = expected_rest_s(&self.oil_rests_s, rest_s, self.plan.rest_max_s);
                let to_min_s = self.clock.until(rest.min_until_ns).as_secs_f64();
                self.publish(Phase::Resting {
                    remaining_s: to_min_s.max(expected_s - elapsed_s).max(0.0),
                    rest_s,
                    oil_c,
                    until_oil_c: Some(limit_c),
                });
                if left.is_zero() {
                    break;
                }
                tokio::select! {
                    () = tokio::time::sleep(left.min(Duration::from_secs(1))) => {}
                    changed = self.requests.changed() => {
                        if changed.is_err() {
                            continue;
                        }
                        self.note_requests()?;
                        if self.seen.stop != StopRequest::None {
                            return Ok(OilWait::Stopped);
                        }
                    }
                }
            }
            (oil_c, why_unknown) = self.read_oil(run.variant).await;
        }
    }

    /// The oil's temperature now, degC, and if unknown, why (empty when the sensor said so).
    async fn read_oil(&self, variant: usize) -> (Option<f64>, String) {
        match self.executor.read_oil(variant).await {
            Ok(reading) => (reading.oil_c(), String::new()),
            Err(e) => (None, e),
        }
    }

    /// Waits while paused; false if the operator stopped the campaign meanwhile.
    async fn wait_paused(&mut self) -> Result<bool, RunnerError> {
        self.log.journal_pause(true, true)?;
        self.publish(Phase::Paused);
        loop {
            self.note_requests()?;
            if self.seen.stop != StopRequest::None {
                return Ok(false);
            }
            if !self.seen.pause {
                self.log.journal_pause(false, true)?;
                return Ok(true);
            }
            if self.requests.changed().await.is_err() {
                return Ok(true);
            }
        }
    }

    /// Journals operator requests made since last time.
    fn note_requests(&mut self) -> Result<(), RunnerError> {
        let now = self.requests.borrow_and_update().clone();
        journal_requests(&mut self.log, &mut self.seen, &now)?;
        self.status.send_modify(|s| {
            s.pause_requested = now.pause;
            s.stop_requested = now.stop;
        });
        Ok(())
    }

    fn publish(&self, phase: Phase) {
        let status = CampaignStatus {
            campaign: self.plan.name.clone(),
            total_runs: self.runs.len() as u32,
            completed: self.completed.len() as u32,
            skipped: self.skipped.len() as u32,
            eta_s: self.eta_s(&phase),
            phase,
            pause_requested: self.seen.pause,
            stop_requested: self.seen.stop,
        };
        self.status.send_replace(status.clone());
        let _ = self.log.link_events.send(CampaignEvent::Status(status));
    }

    /// Mean campaign-clock duration of a run: of the runs made in this process, or before the
    /// first, of the excitations' runs as the run engine schedules them.
    fn mean_run_s(&self) -> f64 {
        if self.run_durations_s.is_empty() {
            let n = self.plan.excitations.len().max(1) as f64;
            self.plan
                .excitations
                .iter()
                .map(|e| e.scheduled_run_s)
                .sum::<f64>()
                / n
        } else {
            self.run_durations_s.iter().sum::<f64>() / self.run_durations_s.len() as f64
        }
    }

    /// Time left: the runs in the queue at the mean duration, the rests between them, and what
    /// is left of the current rest (or of the current run, instead of a mean run).
    fn eta_s(&self, phase: &Phase) -> f64 {
        let mean_run_s = self.mean_run_s();
        let queue: Vec<&PlannedRun> = self.queue.iter().map(|&i| &self.runs[i as usize]).collect();
        let rests = queue
            .windows(2)
            .filter(|w| w[0].variant == w[1].variant)
            .count();
        let now = match phase {
            Phase::Resting { remaining_s, .. } => *remaining_s,
            Phase::Running { state, .. } if state.total_s > 0.0 => {
                (state.total_s - state.t_s).max(0.0) - mean_run_s
            }
            _ => 0.0,
        };
        let rest_s = match self.plan.rest_until_oil_c {
            Some(_) => expected_rest_s(&self.oil_rests_s, self.plan.rest_s, self.plan.rest_max_s),
            None => self.plan.rest_s,
        };
        (queue.len() as f64 * mean_run_s + rests as f64 * rest_s + now).max(0.0)
    }
}

/// Journals the operator requests that changed between `seen` and `now` (pause and resume up to
/// their count a run, [`Log::journal_pause`]), and remembers them. Each one journaled counts
/// towards the end of a test hold (`RIGD_TEST_HOLD_AFTER_EVENT`).
fn journal_requests(
    log: &mut Log,
    seen: &mut Requests,
    now: &Requests,
) -> Result<(), JournalError> {
    if now.pause != seen.pause {
        log.journal_pause(now.pause, false)?;
    }
    if now.stop != seen.stop {
        let action = match now.stop {
            StopRequest::Now => Some(OperatorAction::Abort),
            StopRequest::AfterRun => Some(OperatorAction::Stop),
            StopRequest::None => None,
        };
        if let Some(action) = action {
            log.write(Event::Operator { action })?;
            super::hooks::operator_request();
        }
    }
    *seen = now.clone();
    Ok(())
}

/// What to do after the `failures`-th failure of a run.
pub fn decide(
    policy: FailurePolicy,
    kind: FailureKind,
    failures: u32,
    max_retries: u32,
) -> FailureAction {
    match (kind, policy) {
        (FailureKind::BadInput | FailureKind::Stopped, _) => FailureAction::Stop,
        (FailureKind::Runtime, FailurePolicy::Retry) if failures <= max_retries => {
            FailureAction::Retry
        }
        (FailureKind::Runtime, FailurePolicy::Retry | FailurePolicy::Stop) => FailureAction::Stop,
        (FailureKind::Runtime, FailurePolicy::Skip) => FailureAction::Skip,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failure_decisions() {
        use FailureAction as A;
        use FailureKind as K;
        use FailurePolicy as P;
        assert_eq!(decide(P::Retry, K::Runtime, 1, 2), A::Retry);
        assert_eq!(decide(P::Retry, K::Runtime, 2, 2), A::Retry);
        assert_eq!(decide(P::Retry, K::Runtime, 3, 2), A::Stop);
        assert_eq!(decide(P::Skip, K::Runtime, 1, 0), A::Skip);
        assert_eq!(decide(P::Stop, K::Runtime, 1, 5), A::Stop);
        assert_eq!(decide(P::Retry, K::BadInput, 1, 5), A::Stop);
        assert_eq!(decide(P::Skip, K::BadInput, 1, 5), A::Stop);
        assert_eq!(decide(P::Skip, K::Stopped, 1, 5), A::Stop);
    }
}
