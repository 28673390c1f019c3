//! The `rigd` command line.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Runs the hydro-pneumatic suspension test bench over SocketCAN.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Export a run recording to another format (the raw bus as a candump log).
    Export(rigd::cli::export::ExportArgs),
    /// Generate a campaign's report (tables, plots, CSV/JSON) from its recordings.
    Report(rigd::cli::report::ReportArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Export(args)) => match rigd::cli::export::run(&args) {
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
        },
        Some(Command::Report(args)) => match rigd::cli::report::run(&args) {
            Ok(summary) => {
                print!("{}", rigd::cli::report::describe(&summary));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("rigd report: {e}");
                ExitCode::FAILURE
            }
        },
        None => ExitCode::SUCCESS,
    }
}
