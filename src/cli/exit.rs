//! The exit codes of every rigd command, and the one place that decides them: each command
//! returns what happened, and the functions here map every outcome and error to its code, as
//! ripgrep's `main` does. The library (`run`, `campaign`, `service`, `report`) knows nothing of
//! process exit codes. README ("Campaigns") lists them; `deploy/` relies on [`EXIT_CONFIG`].

use crate::campaign::journal::JournalError;
use crate::campaign::launch::LaunchError;
use crate::campaign::session::SessionError;
use crate::campaign::{FailureKind as CampaignFailure, Outcome};
use crate::cli::export::{ExportError, ExportSummary};
use crate::cli::run::RunCliError;
use crate::cli::serve::ServeSetupError;
use crate::cli::signal::SignalCliError;
use crate::report::{ReportError, ReportSummary};
use crate::run::{FailureKind, RunFailure};
use crate::service::client::ClientError;

/// Done.
pub const EXIT_OK: u8 = 0;
/// A runtime failure: the run or campaign failed, or the bus, the disk or the daemon did.
pub const EXIT_RUNTIME: u8 = 1;
/// Bad input: a file, flag or value refused before anything moved, or an input file found
/// damaged (the command did what it could with the rest: `export` wrote the frames up to the
/// damage, `report` left the recording out).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Stopped by the operator (Ctrl-C, or SIGTERM/SIGHUP to a foreground run or campaign, which stop
/// it safely): 128 + SIGINT, as a shell reports a Ctrl-C.
pub const EXIT_STOPPED: u8 = 130;
/// sysexits.h EX_CONFIG: `rigd serve` with a bad flag or config. The unit's
/// `RestartPreventExitStatus=78` keeps systemd from restarting a daemon that cannot start.
pub const EXIT_CONFIG: u8 = 78;

/// A command line clap refused (`--help` and `--version` are not refusals): bad input, or for
/// `rigd serve` ([`EXIT_CONFIG`]) a configuration systemd must not restart.
pub fn of_usage(e: &clap::Error, serve: bool) -> u8 {
    match (e.exit_code(), serve) {
        (0, _) => EXIT_OK,
        (_, true) => EXIT_CONFIG,
        (_, false) => EXIT_BAD_INPUT,
    }
}

/// `rigd serve` that cannot start: every setup error (flags, the rig config, the state directory)
/// is a configuration systemd must not restart.
pub fn of_serve_setup(_: &ServeSetupError) -> u8 {
    EXIT_CONFIG
}

/// A run that failed: its request was unusable, the operator stopped it, or it failed on the bench.
pub fn of_run_failure(f: &RunFailure) -> u8 {
    match f.kind {
        FailureKind::BadInput => EXIT_BAD_INPUT,
        FailureKind::Cancelled => EXIT_STOPPED,
        FailureKind::PreflightRefused
        | FailureKind::EnableFailed
        | FailureKind::Trip
        | FailureKind::Recording => EXIT_RUNTIME,
    }
}

/// A run that could not even be asked for: a file or flag, or the bus and the runtime.
pub fn of_run_cli(e: &RunCliError) -> u8 {
    match e {
        RunCliError::Config(_) | RunCliError::UnknownExcitation(_) => EXIT_BAD_INPUT,
        RunCliError::Bus(_) | RunCliError::Runtime(_) => EXIT_RUNTIME,
    }
}

/// A campaign that could not be started or resumed: the plan or the folder (bad input, also
/// when another process runs it), or the file system and the disk (runtime).
pub fn of_session(e: &SessionError) -> u8 {
    match e {
        SessionError::Journal(JournalError::Locked { .. }) => EXIT_BAD_INPUT,
        SessionError::Folder(_) | SessionError::Journal(_) | SessionError::Disk(_) => EXIT_RUNTIME,
        SessionError::Plan(_)
        | SessionError::Resume { .. }
        | SessionError::NotACampaign { .. }
        | SessionError::PlanChanged { .. }
        | SessionError::InputChanged { .. } => EXIT_BAD_INPUT,
    }
}

/// A campaign's launch that failed before its outcome.
pub fn of_launch(e: &LaunchError) -> u8 {
    match e {
        LaunchError::Open(e) => of_session(e),
        LaunchError::Runtime(_) => EXIT_RUNTIME,
    }
}

/// How a campaign ended: every run made (runs skipped are a failure), stopped by the operator, or
/// on a failed run (bad input when the run's request was unusable).
pub fn of_campaign(outcome: &Outcome) -> u8 {
    match outcome {
        Outcome::Completed { skipped: 0, .. } => EXIT_OK,
        Outcome::Completed { .. } => EXIT_RUNTIME,
        Outcome::StoppedByOperator { .. } => EXIT_STOPPED,
        Outcome::StoppedOnFailure { kind, .. } if *kind == CampaignFailure::BadInput => {
            EXIT_BAD_INPUT
        }
        Outcome::StoppedOnFailure { .. } => EXIT_RUNTIME,
    }
}

/// A report that was written: bad input when a recording the campaign made is damaged or
/// unusable (left out of the figures), else done.
pub fn of_report(summary: &ReportSummary) -> u8 {
    if summary.recordings_damaged > 0 {
        EXIT_BAD_INPUT
    } else {
        EXIT_OK
    }
}

/// A report that could not be written: not a campaign folder, or the file system.
pub fn of_report_error(e: &ReportError) -> u8 {
    match e {
        ReportError::NotACampaign { .. } => EXIT_BAD_INPUT,
        ReportError::Io { .. } | ReportError::Json(_) => EXIT_RUNTIME,
    }
}

/// An export that was written: bad input when the recording was cut short or damaged (the log
/// ends there), else done.
pub fn of_export(summary: &ExportSummary) -> u8 {
    if summary.truncated.is_some() {
        EXIT_BAD_INPUT
    } else {
        EXIT_OK
    }
}

/// An export that failed: the recording or a flag (bad input), or writing the log.
pub fn of_export_error(e: &ExportError) -> u8 {
    match e {
        ExportError::Read(_) | ExportError::BadIface(_) | ExportError::BadFrame { .. } => {
            EXIT_BAD_INPUT
        }
        ExportError::Write { .. } | ExportError::Output(_) => EXIT_RUNTIME,
    }
}

/// `rigd signal` that failed: the spec or a flag, or writing the output.
pub fn of_signal_error(e: &SignalCliError) -> u8 {
    match e {
        SignalCliError::Write { .. } => EXIT_RUNTIME,
        _ => EXIT_BAD_INPUT,
    }
}

/// A client verb that failed: a plan file that cannot be read or a request the daemon refused as
/// bad input (a 4xx other than a conflict), else runtime (no daemon, a conflict, the exchange).
pub fn of_client(e: &ClientError) -> u8 {
    match e {
        ClientError::ReadPlan { .. } => EXIT_BAD_INPUT,
        ClientError::Refused { status, .. }
            if status.is_client_error() && *status != hyper::StatusCode::CONFLICT =>
        {
            EXIT_BAD_INPUT
        }
        ClientError::Refused { .. }
        | ClientError::PermissionDenied { .. }
        | ClientError::NotRunning { .. }
        | ClientError::Connect { .. }
        | ClientError::Http(_)
        | ClientError::BadAnswer(_) => EXIT_RUNTIME,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Flags {
        #[arg(long, requires = "b")]
        a: Option<u8>,
        #[arg(long)]
        b: Option<u8>,
    }

    #[test]
    fn a_refused_command_line_is_bad_input_and_for_the_daemon_bad_configuration() {
        let missing = Flags::try_parse_from(["x", "--a", "1"]).unwrap_err();
        assert_eq!(of_usage(&missing, false), EXIT_BAD_INPUT);
        assert_eq!(of_usage(&missing, true), EXIT_CONFIG);
        let help = Flags::try_parse_from(["x", "--help"]).unwrap_err();
        assert_eq!(of_usage(&help, true), EXIT_OK);
    }
}
