//! The `sim-rig` command line: the subcommands and their dispatch. Each subcommand owns its
//! module (arguments, run function, output).

pub mod exit;
pub mod optimize;
pub mod replay;
pub mod run;
pub mod simulate;
pub mod zdt;

use clap::{Parser, Subcommand};

/// The emulated suspension bench.
#[derive(Debug, Parser)]
#[command(name = "sim-rig", version, about)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The `sim-rig` subcommands, each with its module's arguments.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one run offline and print its RMS and peak figures.
    Simulate(simulate::SimulateArgs),
    /// Run the emulated bench (actuator controller and DAQ) on a SocketCAN interface.
    Run(run::RunArgs),
    /// Optimize the strut's structural parameters on the model (the paper's design method) and
    /// choose a manufacturable design.
    Optimize(optimize::OptimizeArgs),
    /// The ZDT check of the optimizers (the paper's Table 4 and Figure 12): IGD per iteration,
    /// the final IGD table and convergence plots.
    Zdt(zdt::ZdtArgs),
    /// Replay a live run's input trace (`run --trace`) offline; print the frames as a candump log.
    Replay(replay::ReplayArgs),
}
