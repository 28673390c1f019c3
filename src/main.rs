//! The `rigd` command line.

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
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Check(args) => rigd::cli::check::run(&args),
    }
}
