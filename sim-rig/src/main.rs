//! `sim-rig`: the emulated suspension bench, offline or on a CAN bus.

use clap::Parser;
use sim_rig::cli::{Cli, Command};

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Simulate(args) => sim_rig::cli::simulate::run(args, &mut std::io::stdout().lock()),
    };
    if let Err(e) = result {
        eprintln!("sim-rig: error: {e}");
        std::process::exit(1);
    }
}
