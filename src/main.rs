//! The `rigd` command line.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Runs the hydro-pneumatic suspension test bench over SocketCAN.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write an excitation signal as CSV, print its figures, check it against actuator limits
    Signal(rigd::cli::signal::SignalArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Signal(args) => rigd::cli::signal::run(args, &mut std::io::stdout()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rigd: {e}");
            ExitCode::FAILURE
        }
    }
}
