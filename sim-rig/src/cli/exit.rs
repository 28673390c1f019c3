//! The exit codes of every sim-rig subcommand, and the one place that decides them: 0 done,
//! 1 runtime failure (the bus, the simulation, writing the output), 2 bad input (a file or flag
//! refused), 130 stopped by the operator (`optimize` on Ctrl-C), as rigd's (`rigd::cli::exit`).

use super::optimize::OptimizeError;
use super::replay::ReplayCliError;
use super::run::RunError;
use super::simulate::SimulateError;
use crate::model::ModelError;

/// Done.
pub const EXIT_OK: i32 = 0;
/// A runtime failure.
pub const EXIT_RUNTIME: i32 = 1;
/// Bad input: a file or flag refused.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Stopped by the operator (Ctrl-C: 128 + SIGINT).
pub const EXIT_STOPPED: i32 = 130;

/// `sim-rig simulate`: the suspension file, the flags and the excitation they make are input; a
/// model that fails while it runs, and the output, are not.
pub fn of_simulate(e: &SimulateError) -> i32 {
    match e {
        SimulateError::Suspension(_)
        | SimulateError::Option(_)
        | SimulateError::Excitation(_)
        | SimulateError::ExcitationOptions(_) => EXIT_BAD_INPUT,
        SimulateError::Model(ModelError::InvalidMaxStep { .. }) => EXIT_BAD_INPUT,
        SimulateError::Model(_) | SimulateError::Write { .. } | SimulateError::Output(_) => {
            EXIT_RUNTIME
        }
    }
}

/// `sim-rig run`: the files and flags are input; the bus, the tasks and the output are not.
pub fn of_run(e: &RunError) -> i32 {
    match e {
        RunError::Config(_)
        | RunError::FaultFlag { .. }
        | RunError::Duration(_)
        | RunError::Bench(_) => EXIT_BAD_INPUT,
        RunError::Bus(_)
        | RunError::VirtualBus(_)
        | RunError::Observer(_)
        | RunError::Runtime(_)
        | RunError::Trace { .. }
        | RunError::Output(_) => EXIT_RUNTIME,
    }
}

/// `sim-rig replay`: the trace and the files it names are input; writing the log is not.
pub fn of_replay(e: &ReplayCliError) -> i32 {
    match e {
        ReplayCliError::Output(_) => EXIT_RUNTIME,
        _ => EXIT_BAD_INPUT,
    }
}

/// `sim-rig optimize`: the base file and the flags are input; writing the results is not.
pub fn of_optimize(e: &OptimizeError) -> i32 {
    match e {
        OptimizeError::Write { .. } => EXIT_RUNTIME,
        _ => EXIT_BAD_INPUT,
    }
}
