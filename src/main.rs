//! The `rigd` command line: one subcommand per module of `rigd::cli`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Runs the hydro-pneumatic suspension test bench over SocketCAN.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a rig config and its DBC, print the message map and the worst-case bus load.
    Check(rigd::cli::check::CheckArgs),
    /// Write an excitation signal as CSV, print its figures, check it against actuator limits.
    Signal(rigd::cli::signal::SignalArgs),
    /// Export a run recording to another format (the raw bus as a candump log).
    Export(rigd::cli::export::ExportArgs),
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Check(args) => rigd::cli::check::run(&args),
        Command::Signal(args) => signal(&args),
        Command::Export(args) => export(&args),
    }
}

fn signal(args: &rigd::cli::signal::SignalArgs) -> ExitCode {
    use rigd::cli::signal::SignalCliError;
    match rigd::cli::signal::run(args, &mut std::io::stdout()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rigd signal: {e}");
            match e {
                SignalCliError::Write { .. } => ExitCode::FAILURE,
                _ => ExitCode::from(2),
            }
        }
    }
}

fn export(args: &rigd::cli::export::ExportArgs) -> ExitCode {
    match rigd::cli::export::run(args) {
        Ok(summary) => {
            eprintln!("rigd export: {} frames written", summary.frames);
            if let Some(end) = summary.truncated {
                eprintln!("rigd export: the recording is {end}; the log ends there");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("rigd export: {e}");
            ExitCode::FAILURE
        }
    }
}
