//! The `rigd` subcommands, one module each: argument structs (clap) and a `run` function.

pub mod signal;
