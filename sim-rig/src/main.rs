//! `sim-rig`: the emulated suspension bench, offline or on a CAN bus.

use clap::Parser;
use sim_rig::cli::{Cli, Command};

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Optimize(args) => match sim_rig::cli::optimize::run(args) {
            Ok(report) if report.outcome.stopped_early => std::process::exit(130),
            Ok(_) => Ok(()),
            Err(e) => {
                eprintln!("sim-rig: error: {e}");
                std::process::exit(e.exit_code());
            }
        },
        Command::Simulate(args) => {
            sim_rig::cli::simulate::run(args, &mut rig_core::stdout::stdout())
                .map_err(|e| e.to_string())
        }
        Command::Run(args) => {
            init_logging();
            sim_rig::cli::run::run(args, &mut rig_core::stdout::stdout()).map_err(|e| e.to_string())
        }
        Command::Zdt(args) => sim_rig::cli::zdt::run(args).map_err(|e| e.to_string()),
        Command::Replay(args) => sim_rig::cli::replay::run(args, &mut rig_core::stdout::stdout())
            .map_err(|e| e.to_string()),
    };
    if let Err(e) = result {
        eprintln!("sim-rig: error: {e}");
        std::process::exit(1);
    }
}

/// Log to stderr, `RUST_LOG` filtering (default: info).
fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .init();
}
