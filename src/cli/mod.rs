//! The subcommands of the `rigd` binary, one module each, each a thin layer over the library:
//! arguments in, files and a process exit code out (0 ok, 1 runtime failure, 2 bad input).

pub mod app;
pub mod campaign;
pub mod check;
pub mod client;
pub mod describe;
pub mod docs;
pub mod exit;
pub mod export;
pub mod import;
pub mod json;
pub mod monitor;
pub mod report;
pub mod run;
pub mod serve;
pub mod signal;
pub mod stop_signals;
