//! `sim-rig`: the emulated suspension bench, offline or on a CAN bus.

use clap::Parser;
use sim_rig::cli::{Cli, Command, exit};

fn main() {
    let cli = Cli::parse();
    let out = &mut rig_core::stdout::stdout();
    // Each subcommand's error, with its exit code from `exit`, the one place that decides them.
    let failed: Option<(String, i32)> = match &cli.command {
        Command::Optimize(args) => match sim_rig::cli::optimize::run(args) {
            Ok(report) if report.outcome.stopped_early => std::process::exit(exit::EXIT_STOPPED),
            Ok(_) => None,
            Err(e) => Some((e.to_string(), exit::of_optimize(&e))),
        },
        Command::Simulate(args) => sim_rig::cli::simulate::run(args, out)
            .err()
            .map(|e| (e.to_string(), exit::of_simulate(&e))),
        Command::Run(args) => {
            init_logging();
            sim_rig::cli::run::run(args, out)
                .err()
                .map(|e| (e.to_string(), exit::of_run(&e)))
        }
        // Its flags are clap's; what can fail is writing the results.
        Command::Zdt(args) => sim_rig::cli::zdt::run(args)
            .err()
            .map(|e| (e.to_string(), exit::EXIT_RUNTIME)),
        Command::Replay(args) => sim_rig::cli::replay::run(args, out)
            .err()
            .map(|e| (e.to_string(), exit::of_replay(&e))),
    };
    if let Some((message, code)) = failed {
        eprintln!("sim-rig: error: {message}");
        std::process::exit(code);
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
