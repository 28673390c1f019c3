//! Command-line subcommands of `rigd`, one module each.

pub mod check;
