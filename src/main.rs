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
        None => ExitCode::SUCCESS,
    }
}
