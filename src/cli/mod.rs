//! The subcommands of the `rigd` binary, each a thin layer over the library: arguments in, files
//! out.

pub mod export;
pub mod report;
