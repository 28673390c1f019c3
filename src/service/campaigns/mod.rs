//! The daemon's campaign backend: [`Campaigns`] implements [`Backend`] over `rigd::campaign`, on
//! the daemon's one bench (the simulated bench in-process with `--sim`, in virtual time with
//! `--virtual-time`; else the rig config's CAN interface).
//!
//! - A posted plan is loaded from its text ([`intake`]: where its relative paths point, and the
//!   check that it names the daemon's rig config; [`disclosure`]: what the client may be told of
//!   a file it cannot read); its campaign folder is created under `<state-dir>/campaigns/`.
//! - Each campaign runs on a thread of its own, made to go by the assembly `rigd campaign run`
//!   uses too ([`crate::campaign::launch::Launch`]), on its own current-thread tokio runtime: a
//!   virtual-time campaign then pauses only its own clock, never the server's, and the test hooks
//!   that freeze a campaign freeze only that thread.
//! - The runner's events (journal lines, status snapshots) are forwarded to the daemon's event
//!   broadcast; the handle maps confirm, pause, resume and abort onto `CampaignControl`; the
//!   report is written when every run is made, then the outcome is published.
//! - [`scan`] finds the unfinished campaign to offer for resume.
//!
//! Confirmations: a variant change is confirmed by the technician (`rigd confirm`); only a plan's
//! `confirm = false` on the simulated bench skips it (the daemon has no `--yes`).

pub mod disclosure;
pub mod intake;
pub mod scan;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use tokio::sync::watch;

use crate::campaign::bench::BenchChoice;
use crate::campaign::hooks::CrashHooks;
use crate::campaign::journal::JournalError;
use crate::campaign::launch::{self, FrontEnd, Launch, LaunchError, Opening};
use crate::campaign::session::{self, SIMULATED_BENCH, Session};
use crate::campaign::{
    CampaignControl, CampaignEvent, CampaignStatus, Inspection, Outcome, Phase, RunnerError,
    SessionError, inspect,
};

use self::intake::{RigIdentity, RigIdentityError, load_posted_plan};
use self::scan::Scanner;
use super::api::{ApiEvent, CampaignOutcome, Interrupted, Lagged, ReportOutcome};
use super::backend::{Backend, CampaignHandle, EventSink, StartError};
use super::peer::Peer;

/// Where campaigns live under the state directory.
pub const CAMPAIGNS_DIR: &str = "campaigns";

/// What the backend is built from.
#[derive(Debug, Clone)]
pub struct CampaignsSetup {
    /// The daemon's rig config (its bench).
    pub rig_config: PathBuf,
    /// [`BenchChoice::Simulated`], or [`BenchChoice::Can`] with the rig config's interface.
    pub bench: BenchChoice,
    /// The daemon's state directory: campaigns live in its `campaigns/`.
    pub state_dir: PathBuf,
    /// Test-only crash points (`RIGD_TEST_*`), passed to every campaign's journal.
    pub hooks: CrashHooks,
}

/// The campaign backend; see the module docs.
pub struct Campaigns {
    bench: BenchChoice,
    /// As journals name it: [`SIMULATED_BENCH`] or the CAN interface.
    bench_label: String,
    rig: RigIdentity,
    campaigns_dir: PathBuf,
    /// `<rig config dir>/campaigns/`: where a posted plan's relative paths point when its source
    /// path cannot be read (see [`intake::plan_base_dir`]).
    fallback_base: PathBuf,
    hooks: CrashHooks,
    scanner: Scanner,
}

impl Campaigns {
    /// The backend for `setup`; fails when the rig config cannot be read (it is identified by
    /// its canonical path and sha256).
    pub fn new(setup: CampaignsSetup) -> Result<Self, RigIdentityError> {
        let rig = RigIdentity::of(&setup.rig_config)?;
        let fallback_base = rig
            .path
            .parent()
            .unwrap_or(Path::new("/"))
            .join(CAMPAIGNS_DIR);
        let bench_label = match &setup.bench {
            BenchChoice::Simulated { .. } => SIMULATED_BENCH.to_string(),
            BenchChoice::Can { interface } => interface.clone().unwrap_or_default(),
        };
        Ok(Self {
            bench: setup.bench,
            bench_label,
            rig,
            campaigns_dir: setup.state_dir.join(CAMPAIGNS_DIR),
            fallback_base,
            hooks: setup.hooks,
            scanner: Scanner::default(),
        })
    }

    /// Why this daemon cannot resume an inspected campaign, if it cannot: it ran on another bench,
    /// or with another rig config.
    fn veto(&self, i: &Inspection) -> Option<String> {
        if i.bench != self.bench_label {
            return Some(format!(
                "it ran on the {} bench; this daemon runs the {} bench",
                i.bench, self.bench_label
            ));
        }
        self.rig
            .mismatch(&i.plan.rig_path)
            .map(|why| format!("its frozen rig config differs: {why}"))
    }

    /// Starts the campaign thread, opens the session on it and waits for that to succeed or fail.
    fn launch(
        &self,
        opening: Opening,
        bench: BenchChoice,
        events: EventSink,
    ) -> Result<Box<dyn CampaignHandle>, StartError> {
        let (reply_tx, reply_rx) = std::sync::mpsc::sync_channel(1);
        let outcome = Arc::new(watch::channel(None).0);
        let thread = CampaignThread {
            launch: Launch {
                opening,
                bench,
                // The daemon has no `--yes`: only a plan's `confirm = false` skips confirmations.
                yes: false,
                hooks: self.hooks.clone(),
            },
            events,
            outcome: OutcomeGuard(outcome.clone()),
        };
        std::thread::Builder::new()
            .name("rigd-campaign".into())
            .spawn(move || thread.run(reply_tx))
            .map_err(|e| StartError::Failed(format!("cannot start a campaign thread: {e}")))?;
        match reply_rx.recv() {
            Ok(Ok(opened)) => Ok(Box::new(Running {
                id: folder_name(&opened.dir),
                dir: opened.dir,
                control: opened.control,
                outcome,
            })),
            Ok(Err(e)) => Err(e),
            Err(_) => Err(StartError::Failed(
                "the campaign thread ended before the campaign started".into(),
            )),
        }
    }
}

impl Backend for Campaigns {
    fn bench(&self) -> String {
        self.bench_label.clone()
    }

    fn start(
        &self,
        plan_toml: &str,
        source: &str,
        peer: &Peer,
        events: EventSink,
    ) -> Result<Box<dyn CampaignHandle>, StartError> {
        let plan = load_posted_plan(plan_toml, source, &self.fallback_base, &self.rig, peer)
            .map_err(|e| StartError::Invalid(e.to_string()))?;
        let opening = Opening::Plan {
            plan: Box::new(plan),
            out_root: self.campaigns_dir.clone(),
        };
        self.launch(opening, self.bench.clone(), events)
    }

    fn resume(&self, dir: &Path, events: EventSink) -> Result<Box<dyn CampaignHandle>, StartError> {
        let inspection = inspect(dir).map_err(session_error)?;
        if let Some(why) = self.veto(&inspection) {
            return Err(StartError::Refused(format!(
                "{}: cannot be resumed here: {why}",
                dir.display()
            )));
        }
        // The journal's bench and clock: a campaign resumes on the clock it started with.
        let bench = launch::bench_of(&inspection);
        let opening = Opening::Resume {
            dir: dir.to_path_buf(),
        };
        self.launch(opening, bench, events)
    }

    fn find_interrupted(&self) -> Result<Option<Interrupted>, String> {
        self.scanner
            .find(&self.campaigns_dir, &|i: &Inspection| self.veto(i))
    }

    fn abandon(&self, dir: &Path) -> Result<(), StartError> {
        session::abandon(
            dir,
            "the operator chose not to continue it (rigd abandon)",
            self.hooks.clone(),
        )
        .map_err(session_error)
    }
}

/// What the campaign thread hands back once its session is open.
struct Opened {
    dir: PathBuf,
    control: CampaignControl,
}

type Reply = std::sync::mpsc::SyncSender<Result<Opened, StartError>>;

/// Everything a campaign thread needs.
struct CampaignThread {
    launch: Launch,
    events: EventSink,
    outcome: OutcomeGuard,
}

impl CampaignThread {
    /// Makes the campaign go on this thread ([`Launch::go`]: its own runtime, so that a
    /// virtual-time campaign pauses only its own clock), replies once it is open, then writes
    /// the report if every run is made and publishes the outcome.
    fn run(self, reply: Reply) {
        let CampaignThread {
            launch,
            events,
            outcome,
        } = self;
        let mut forwarder = Forwarder {
            events,
            id: String::new(),
            reply: Some(reply),
        };
        match launch.go(&mut forwarder) {
            Ok(ended) => outcome.set(conclude(&ended.dir, ended.result)),
            Err(e) => {
                if let Some(reply) = forwarder.reply.take() {
                    let _ = reply.send(Err(launch_error(e)));
                }
            }
        }
    }
}

/// The daemon's front end to a campaign: the start is replied to the request that asked for it,
/// the campaign's events are forwarded to the daemon's subscribers.
struct Forwarder {
    events: EventSink,
    /// The campaign's id, once it is open.
    id: String,
    /// Taken when the campaign is open (or failed to open).
    reply: Option<Reply>,
}

impl FrontEnd for Forwarder {
    fn ready(&mut self, session: &Session, _bench: &BenchChoice, control: &CampaignControl) {
        self.id = folder_name(&session.dir);
        if let Some(reply) = self.reply.take() {
            let _ = reply.send(Ok(Opened {
                dir: session.dir.clone(),
                control: control.clone(),
            }));
        }
    }

    fn event(&mut self, event: CampaignEvent) {
        forward(&self.events, &self.id, event);
    }

    fn lagged(&mut self, missed: u64) {
        lagged(&self.events, missed);
    }
}

/// A campaign's id: its folder's name.
fn folder_name(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Sends a runner event to the daemon's subscribers; journal lines are logged too (their kind and
/// run: the journal itself has the rest).
fn forward(events: &EventSink, id: &str, event: CampaignEvent) {
    let event = match event {
        CampaignEvent::Journal(entry) => {
            tracing::info!(
                campaign = id,
                run = entry.event.run().unwrap_or(""),
                "journal: {}",
                entry.event.name()
            );
            ApiEvent::Journal(Box::new(entry))
        }
        CampaignEvent::Status(status) => ApiEvent::Status(Box::new(status)),
    };
    // No subscriber is not an error.
    let _ = events.send(event);
}

fn lagged(events: &EventSink, missed: u64) {
    let _ = events.send(ApiEvent::Lagged(Lagged { missed }));
}

/// The outcome as the API tells it, after writing the report when it is due (every run made).
fn conclude(dir: &Path, result: Result<Outcome, RunnerError>) -> CampaignOutcome {
    match result {
        Ok(Outcome::Completed { completed, skipped }) => CampaignOutcome::Completed {
            completed,
            skipped,
            report: report(dir),
        },
        Ok(Outcome::StoppedByOperator { immediate }) => {
            CampaignOutcome::StoppedByOperator { immediate }
        }
        Ok(Outcome::StoppedOnFailure { run, reason, kind }) => {
            CampaignOutcome::StoppedOnFailure { run, reason, kind }
        }
        Err(e) => {
            tracing::error!(dir = %dir.display(), "campaign runner failed: {e}");
            CampaignOutcome::Error {
                error: e.to_string(),
            }
        }
    }
}

/// Writes the report of the complete campaign in `dir`.
fn report(dir: &Path) -> ReportOutcome {
    match launch::write_report(dir) {
        Ok(summary) => ReportOutcome::Written {
            html: summary.html,
            dir: summary.report_dir,
        },
        Err(e) => {
            tracing::error!(dir = %dir.display(), "the campaign is complete but its report failed: {e}");
            ReportOutcome::Failed {
                error: e.to_string(),
            }
        }
    }
}

/// A launch that failed before the campaign was open, as the API answers it.
fn launch_error(e: LaunchError) -> StartError {
    match e {
        LaunchError::Runtime(_) => StartError::Failed(e.to_string()),
        LaunchError::Open(e) => session_error(e),
    }
}

/// A session error as the API answers it: a folder another process runs is a conflict, a file
/// system failure is the daemon's, anything else is the plan's or the folder's content.
fn session_error(e: SessionError) -> StartError {
    match e {
        // Not possible now: another process runs it, or the disk has no room for its recordings.
        SessionError::Journal(JournalError::Locked { .. }) | SessionError::Disk(_) => {
            StartError::Refused(e.to_string())
        }
        SessionError::Folder(_) | SessionError::Journal(_) => StartError::Failed(e.to_string()),
        _ => StartError::Invalid(e.to_string()),
    }
}

/// The outcome's sender; if the thread ends without an outcome (a panic), it says so, so that the
/// daemon never waits for ever on a campaign that is gone.
struct OutcomeGuard(Arc<watch::Sender<Option<CampaignOutcome>>>);

impl OutcomeGuard {
    fn set(&self, outcome: CampaignOutcome) {
        self.0.send_replace(Some(outcome));
    }
}

impl Drop for OutcomeGuard {
    fn drop(&mut self) {
        if self.0.borrow().is_none() {
            self.0.send_replace(Some(CampaignOutcome::Error {
                error: "the campaign thread ended without an outcome (see the daemon's log)".into(),
            }));
        }
    }
}

/// The handle on a campaign this daemon runs.
struct Running {
    id: String,
    dir: PathBuf,
    control: CampaignControl,
    outcome: Arc<watch::Sender<Option<CampaignOutcome>>>,
}

impl CampaignHandle for Running {
    fn id(&self) -> String {
        self.id.clone()
    }

    fn dir(&self) -> PathBuf {
        self.dir.clone()
    }

    fn status(&self) -> CampaignStatus {
        self.control.status()
    }

    fn confirm(&self, variant: Option<&str>) -> Result<String, String> {
        let variant = match variant {
            Some(v) => v.to_string(),
            None => match self.control.status().phase {
                Phase::AwaitingConfirmation { variant, .. } => variant,
                _ => return Err("the campaign is not waiting for a variant to be confirmed".into()),
            },
        };
        self.control
            .confirm(&variant)
            .map(|()| variant)
            .map_err(|e| e.to_string())
    }

    fn pause(&self) {
        self.control.pause();
    }

    fn resume(&self) {
        self.control.resume();
    }

    fn abort(&self) {
        self.control.abort();
    }

    fn outcome(&self) -> watch::Receiver<Option<CampaignOutcome>> {
        self.outcome.subscribe()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::ClockKind;

    use crate::service::test_dirs::repo;

    fn scratch(name: &str) -> PathBuf {
        crate::service::test_dirs::scratch("backend", name)
    }

    fn backend(state: &Path, rig: &Path, bench: BenchChoice) -> Campaigns {
        Campaigns::new(CampaignsSetup {
            rig_config: rig.to_path_buf(),
            bench,
            state_dir: state.to_path_buf(),
            hooks: CrashHooks::default(),
        })
        .unwrap()
    }

    const SIM: BenchChoice = BenchChoice::Simulated { virtual_time: true };

    /// A campaign folder as a killed daemon leaves it right after the start: no run made.
    fn started(state: &Path) -> session::Session {
        let plan =
            crate::campaign::load_plan(&repo().join("rig-configs/campaigns/paper-protocol.toml"))
                .unwrap();
        session::start_plan(
            plan,
            &state.join(CAMPAIGNS_DIR),
            ClockKind::Wall,
            Some(SIMULATED_BENCH),
            CrashHooks::default(),
        )
        .unwrap()
    }

    #[test]
    fn an_unfinished_campaign_is_offered_only_where_it_can_resume() {
        let dir = scratch("offer");
        let state = dir.join("state");
        let rig = repo().join("rig-configs/3wpg-3000.toml");
        let sim = backend(&state, &rig, SIM);
        assert_eq!(
            sim.find_interrupted().unwrap(),
            None,
            "no campaigns folder yet"
        );

        let session = started(&state);
        let campaign = session.dir.clone();
        // While its journal is held (another process would hold it so), it is not resumable.
        let held = sim.find_interrupted().unwrap().unwrap();
        assert!(
            !held.resumable && held.detail.contains("holds its journal's lock"),
            "{held:?}"
        );
        drop(session);

        let found = sim.find_interrupted().unwrap().unwrap();
        assert_eq!(found.dir, campaign);
        assert!(found.resumable, "{found:?}");
        assert_eq!((found.completed_runs, found.total_runs), (0, 80));
        assert!(
            found
                .detail
                .starts_with("interrupted (killed): resume it: 0 of 80 runs done")
                && found.detail.contains("next original/step-0.05m/run-01"),
            "{}",
            found.detail
        );
        // Asked again (the findings are kept): the same answer.
        assert_eq!(sim.find_interrupted().unwrap().as_ref(), Some(&found));

        // A daemon on the real bench does not take a simulated campaign over...
        let can = backend(
            &state,
            &rig,
            BenchChoice::Can {
                interface: Some("can0".into()),
            },
        );
        let other = can.find_interrupted().unwrap().unwrap();
        assert!(!other.resumable);
        assert!(
            other
                .detail
                .contains("it ran on the simulated bench; this daemon runs the can0 bench"),
            "{}",
            other.detail
        );
        assert!(matches!(
            can.resume(&campaign, broadcast_sink()),
            Err(StartError::Refused(m)) if m.contains("can0")
        ));

        // ...nor does one whose rig config is another.
        let rigs = dir.join("rigs");
        std::fs::create_dir_all(&rigs).unwrap();
        let text = std::fs::read_to_string(&rig).unwrap();
        std::fs::write(rigs.join("edited.toml"), format!("# edited\n{text}")).unwrap();
        let edited = backend(&state, &rigs.join("edited.toml"), SIM);
        let other = edited.find_interrupted().unwrap().unwrap();
        assert!(!other.resumable);
        assert!(
            other.detail.contains("its frozen rig config differs"),
            "{}",
            other.detail
        );

        // A folder that cannot be read is reported, not resumable, and a resumable one is preferred.
        let broken = state.join(CAMPAIGNS_DIR).join("zz-broken");
        std::fs::create_dir_all(&broken).unwrap();
        std::fs::write(broken.join("journal.jsonl"), "not json\n").unwrap();
        assert_eq!(sim.find_interrupted().unwrap().unwrap().dir, campaign);
        std::fs::remove_dir_all(&campaign).unwrap();
        let left = sim.find_interrupted().unwrap().unwrap();
        assert_eq!(left.dir, broken);
        assert!(
            !left.resumable && left.detail.contains("cannot be read"),
            "{left:?}"
        );
    }

    #[test]
    fn a_failure_of_the_system_is_not_kept_as_the_campaigns_state() {
        use std::sync::atomic::{AtomicU32, Ordering::SeqCst};
        let dir = scratch("transient");
        let state = dir.join("state");
        let campaign = started(&state).dir;
        let root = state.join(CAMPAIGNS_DIR);
        // The first inspection fails as it does when the process has no descriptor left (EMFILE),
        // later ones read the folder.
        let failures = Arc::new(AtomicU32::new(1));
        let left = failures.clone();
        let scanner = Scanner::with_inspect(Box::new(move |dir: &Path| {
            if left
                .fetch_update(SeqCst, SeqCst, |n| n.checked_sub(1))
                .is_ok()
            {
                return Err(SessionError::Folder(
                    crate::campaign::folder::FolderError::Io {
                        path: dir.join("runs"),
                        action: "list",
                        source: std::io::Error::from_raw_os_error(nix::libc::EMFILE),
                    },
                ));
            }
            inspect(dir)
        }));
        let no_veto = |_: &Inspection| None;
        let first = scanner.find(&root, &no_veto).unwrap().unwrap();
        assert!(
            !first.resumable && first.detail.contains("Too many open files"),
            "{first:?}"
        );
        // The journal has not changed, but the failure was the system's: looked at again.
        let second = scanner.find(&root, &no_veto).unwrap().unwrap();
        assert_eq!(second.dir, campaign);
        assert!(second.resumable, "{second:?}");
        assert_eq!(failures.load(SeqCst), 0);
    }

    fn broadcast_sink() -> EventSink {
        tokio::sync::broadcast::channel(4).0
    }

    #[test]
    fn a_posted_plan_must_name_the_daemons_rig() {
        let dir = scratch("post");
        let rig = repo().join("rig-configs/3wpg-3000.toml");
        let sim = backend(&dir.join("state"), &rig, SIM);
        // Posted without a readable path: relative to the rig config's `campaigns/` folder.
        let paper =
            std::fs::read_to_string(repo().join("rig-configs/campaigns/paper-protocol.toml"))
                .unwrap();
        let line = paper.lines().position(|l| l.starts_with("rig = ")).unwrap() + 1;
        let text = paper.replace("rig = \"../3wpg-3000.toml\"", "rig = \"../nowhere.toml\"");
        let Err(StartError::Invalid(m)) =
            sim.start(&text, "posted plan", &Peer::Unknown, broadcast_sink())
        else {
            panic!("a plan naming a missing rig config is accepted")
        };
        let at = format!("posted plan:{line}:1: campaign.rig: cannot load");
        assert!(m.starts_with(&at), "{m}");
        assert!(m.contains("rig-configs/campaigns/../nowhere.toml"), "{m}");
    }
}
