//! The one assembly that makes a campaign go, shared by `rigd campaign run|resume`
//! ([`crate::cli::campaign`]) and the daemon ([`crate::service::campaigns`]). A [`Launch`] says
//! what to open ([`Opening`]) and on which bench; [`Launch::go`] builds the async runtime
//! (current-thread, started paused for virtual time, so that the virtual clock starts on the
//! paused clock), opens the session inside it, builds the campaign runner over the bench with the
//! confirmation mode, hands the front end the operator's handle, runs the campaign while passing
//! every event on to the front end, and returns how it ended. A front end adds only its own I/O
//! (a progress bar and stdin, or the control API) through [`FrontEnd`]. Also here: the bench and
//! clock a resumed campaign takes from its journal, whether the report is due at the end, and
//! where a campaign is as the technician reads it.

use std::path::{Path, PathBuf};

use tokio::sync::broadcast::error::{RecvError, TryRecvError};

use super::bench::{BenchChoice, BenchExecutor};
use super::control::{CampaignControl, CampaignEvent};
use super::hooks::CrashHooks;
use super::journal::{ClockKind, ConfirmedBy, Event};
use super::plan_load::Plan;
use super::runner::{CampaignRunner, ConfirmMode, Outcome, RunnerError};
use super::session::{self, Inspection, SIMULATED_BENCH, Session, SessionError};

/// What a launch opens.
#[derive(Debug)]
pub enum Opening {
    /// A new campaign from the plan file at `plan`, its folder created under `out_root`.
    PlanFile {
        /// The plan file.
        plan: PathBuf,
        /// The folder the campaign folder is created in (`campaigns/`).
        out_root: PathBuf,
    },
    /// A new campaign from a plan already loaded (the daemon loads it from the text a client
    /// sent), its folder created under `out_root`.
    Plan {
        /// The loaded plan.
        plan: Box<Plan>,
        /// The folder the campaign folder is created in.
        out_root: PathBuf,
    },
    /// The unfinished campaign in `dir`; the launch's bench should be the journal's
    /// ([`bench_of`]).
    Resume {
        /// The campaign folder.
        dir: PathBuf,
    },
}

impl Opening {
    /// The session, opened for a campaign on `bench`.
    fn open(self, bench: &BenchChoice, hooks: CrashHooks) -> Result<Session, SessionError> {
        let (clock, label) = (clock_of(bench), bench.label());
        match self {
            Opening::PlanFile { plan, out_root } => {
                session::start(&plan, &out_root, clock, label.as_deref(), hooks)
            }
            Opening::Plan { plan, out_root } => {
                session::start_plan(*plan, &out_root, clock, label.as_deref(), hooks)
            }
            Opening::Resume { dir } => session::resume_session(&dir, hooks),
        }
    }
}

/// A campaign to make go: what to open, on which bench, who confirms.
#[derive(Debug)]
pub struct Launch {
    /// What to open: a new campaign or one to resume.
    pub opening: Opening,
    /// The bench to run on.
    pub bench: BenchChoice,
    /// The CLI's `--yes` (see [`confirm_mode`]); the daemon has none.
    pub yes: bool,
    /// Test-only crash points, passed to the journal.
    pub hooks: CrashHooks,
}

/// A front end's part in a launch: what it shows, and the operator's handle it keeps. Called on
/// the campaign's runtime (a front end may spawn tasks there, which end with the launch).
pub trait FrontEnd {
    /// The campaign is open and about to go (no step made yet).
    fn ready(&mut self, session: &Session, bench: &BenchChoice, control: &CampaignControl);
    /// Every event the runner sends, in order, up to its last (its final status).
    fn event(&mut self, event: CampaignEvent);
    /// This many events were lost: the front end fell behind.
    fn lagged(&mut self, missed: u64);
}

/// How a launched campaign ended.
#[derive(Debug)]
pub struct Ended {
    /// The campaign folder.
    pub dir: PathBuf,
    /// How the runner ended: its outcome, or why it could not go on.
    pub result: Result<Outcome, RunnerError>,
}

/// Why a campaign did not start.
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// The tokio runtime the campaign runs on could not be built.
    #[error("cannot start the campaign's async runtime: {0}")]
    Runtime(std::io::Error),
    /// The plan or the folder is wrong, or the folder cannot be written.
    #[error(transparent)]
    Open(#[from] SessionError),
}

impl Launch {
    /// Makes the campaign go until no run is left, the operator stops it or a failure does;
    /// `front` sees it all. Blocks the calling thread.
    pub fn go(self, front: &mut impl FrontEnd) -> Result<Ended, LaunchError> {
        let runtime = runtime_for(&self.bench).map_err(LaunchError::Runtime)?;
        let ended = runtime.block_on(self.drive(front));
        // A front end's blocking task (a prompt waiting on stdin) must not hold the end up.
        runtime.shutdown_background();
        ended
    }

    async fn drive(self, front: &mut impl FrontEnd) -> Result<Ended, LaunchError> {
        let Launch {
            opening,
            bench,
            yes,
            hooks,
        } = self;
        // Inside the runtime: the virtual campaign clock reads the runtime's clock.
        let session = opening.open(&bench, hooks)?;
        let dir = session.dir.clone();
        let (control, link) = session.control();
        // Subscribed before the runner starts, so that no event (the first prompt) is missed.
        let mut events = control.subscribe();
        front.ready(&session, &bench, &control);
        let executor = BenchExecutor::for_session(&session, &bench);
        let confirm = confirm_mode(&bench, yes, session.plan.confirm);
        let (runner, start) = CampaignRunner::from_session(session, confirm, executor, link);
        let running = runner.run(start);
        tokio::pin!(running);
        let result = loop {
            tokio::select! {
                result = &mut running => break result,
                received = events.recv() => match received {
                    Ok(event) => front.event(event),
                    Err(RecvError::Lagged(n)) => front.lagged(n),
                    Err(RecvError::Closed) => break running.await,
                },
            }
        };
        // What the runner said last (its final status) is still queued.
        loop {
            match events.try_recv() {
                Ok(event) => front.event(event),
                Err(TryRecvError::Lagged(n)) => front.lagged(n),
                Err(_) => break,
            }
        }
        Ok(Ended { dir, result })
    }
}

/// The clock a campaign on `bench` runs on: virtual only for the simulated bench in virtual time.
pub fn clock_of(bench: &BenchChoice) -> ClockKind {
    match bench {
        BenchChoice::Simulated { virtual_time: true } => ClockKind::Virtual,
        _ => ClockKind::Wall,
    }
}

/// The runtime a campaign on `bench` runs on: current-thread (the test hooks freeze it whole),
/// started paused in virtual time (rests and runs then take no wall time). The session must be
/// opened inside it, since the virtual campaign clock reads the runtime's clock.
fn runtime_for(bench: &BenchChoice) -> std::io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .start_paused(clock_of(bench) == ClockKind::Virtual)
        .build()
}

/// The bench and clock a campaign resumes on: the ones its journal names (a campaign resumes
/// where it was started).
pub fn bench_of(inspection: &Inspection) -> BenchChoice {
    if inspection.bench == SIMULATED_BENCH {
        BenchChoice::Simulated {
            virtual_time: inspection.clock == ClockKind::Virtual,
        }
    } else {
        BenchChoice::Can {
            interface: Some(inspection.bench.clone()),
        }
    }
}

/// Who confirms a variant change. On the real bench it is a hardware swap: always the technician.
/// On the simulated bench `yes` (the CLI's `--yes`) or the plan's `confirm = false` skip it.
pub fn confirm_mode(bench: &BenchChoice, yes: bool, plan_confirm: bool) -> ConfirmMode {
    match (bench, yes, plan_confirm) {
        (BenchChoice::Simulated { .. }, true, _) => ConfirmMode::Skip(ConfirmedBy::YesFlag),
        (BenchChoice::Simulated { .. }, false, false) => ConfirmMode::Skip(ConfirmedBy::Plan),
        _ => ConfirmMode::Ask,
    }
}

/// Whether the report is written at the end: once every run has been made (or skipped).
pub fn report_due(outcome: &Outcome) -> bool {
    matches!(outcome, Outcome::Completed { .. })
}

/// Writes the campaign's report (`rigd report`'s work) into `dir/report/`.
pub fn write_report(
    dir: &Path,
) -> Result<crate::report::ReportSummary, crate::report::ReportError> {
    crate::report::generate(dir)
}

/// Where an inspected campaign is, for people, from the journal's last line that is not a note.
pub fn state_of(i: &Inspection) -> &'static str {
    let last = i
        .parsed
        .entries
        .iter()
        .rev()
        .map(|e| &e.event)
        .find(|e| !matches!(e, Event::Note { .. } | Event::FileMovedAside { .. }));
    match last {
        _ if i.running_elsewhere => "running (another rigd process holds its journal)",
        _ if i.resumption.pending.is_empty() => "done",
        _ if i.abandoned => {
            "abandoned by the operator (`rigd campaign resume` can still continue it)"
        }
        Some(Event::StoppedByOperator { .. }) => "stopped by the operator",
        Some(Event::CampaignStopped { .. }) => "stopped after a failed run",
        Some(Event::CampaignDone { .. }) => "done, but runs need redoing",
        _ => "interrupted (killed): resume it",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confirmations_are_skipped_on_the_simulated_bench_only() {
        let sim = BenchChoice::Simulated { virtual_time: true };
        let can = BenchChoice::Can { interface: None };
        assert_eq!(
            confirm_mode(&sim, true, true),
            ConfirmMode::Skip(ConfirmedBy::YesFlag)
        );
        assert_eq!(
            confirm_mode(&sim, false, false),
            ConfirmMode::Skip(ConfirmedBy::Plan)
        );
        assert_eq!(confirm_mode(&sim, false, true), ConfirmMode::Ask);
        assert_eq!(confirm_mode(&can, true, false), ConfirmMode::Ask);
        assert_eq!(confirm_mode(&can, false, false), ConfirmMode::Ask);
    }

    #[test]
    fn only_the_virtual_simulated_bench_runs_in_virtual_time() {
        assert_eq!(
            clock_of(&BenchChoice::Simulated { virtual_time: true }),
            ClockKind::Virtual
        );
        assert_eq!(
            clock_of(&BenchChoice::Simulated {
                virtual_time: false
            }),
            ClockKind::Wall
        );
        assert_eq!(
            clock_of(&BenchChoice::Can { interface: None }),
            ClockKind::Wall
        );
    }
}
