//! rigd: the daemon that runs the suspension test bench. The binary in `main.rs` is a thin CLI
//! (`cli::app`) over the modules here.

#![deny(missing_docs)]

pub mod acquire;
pub mod actuator;
pub mod campaign;
pub mod cli;
pub mod import;
pub mod record;
pub mod report;
pub mod run;
pub mod safety;
pub mod series;
pub mod service;
