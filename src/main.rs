//! The `rigd` command line.

use clap::Parser;

/// Runs the hydro-pneumatic suspension test bench over SocketCAN.
#[derive(Parser)]
#[command(version, about)]
struct Cli {}

fn main() {
    let _cli = Cli::parse();
}
