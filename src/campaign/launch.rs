//! What the one-shot `rigd campaign run|resume` and the daemon (`rigd serve`) share to make a
//! campaign go, written once: the async runtime a campaign runs on (current-thread, started
//! paused for virtual time, so that the virtual clock starts on the paused clock), the bench and
//! clock a resumed campaign takes from its journal, who confirms variant changes, the runner over
//! the bench built from a session, whether the report is due at the end, and where a campaign is
//! as the technician reads it. Each front end adds only its own I/O (a progress bar and stdin, or
//! the control API).

use std::path::Path;

use super::bench::{BenchChoice, BenchExecutor};
use super::control::CampaignControl;
use super::journal::{ClockKind, ConfirmedBy, Event};
use super::resume::Resumption;
use super::runner::{ConfirmMode, Outcome, Runner, RunnerError};
use super::session::{Inspection, SIMULATED_BENCH, Session};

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
pub fn runtime_for(bench: &BenchChoice) -> std::io::Result<tokio::runtime::Runtime> {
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

/// A campaign ready to run on its bench: the operator's handle, and the runner.
pub struct Prepared {
    pub control: CampaignControl,
    runner: Runner<BenchExecutor>,
    start: Resumption,
}

/// Builds the runner of `session` on `bench` (see [`confirm_mode`] for `yes`). Subscribe to
/// `control` before [`Prepared::run`] to see every event (the first prompt included).
pub fn prepare(session: Session, bench: &BenchChoice, yes: bool) -> Prepared {
    let executor = BenchExecutor::new(session.plan.clone(), bench);
    let confirm = confirm_mode(bench, yes, session.plan.confirm);
    let (control, link) = session.control();
    let (runner, start) = Runner::from_session(session, confirm, executor, link);
    Prepared {
        control,
        runner,
        start,
    }
}

impl Prepared {
    /// Runs the campaign until no run is left, the operator stops it or a failure does.
    pub async fn run(self) -> Result<Outcome, RunnerError> {
        self.runner.run(self.start).await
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
