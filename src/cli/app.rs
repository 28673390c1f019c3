//! The `rigd` command tree (clap's derive): the one definition the binary parses, the man pages and
//! completions are generated from (`rigd::cli::docs`), and the tests walk to cover every
//! subcommand. `main.rs` parses it and calls [`dispatch`].

use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

use crate::cli::exit;

/// Runs the hydro-pneumatic suspension test bench over SocketCAN.
#[derive(Debug, Parser)]
// `--version` says the commit, whether the tree was modified, and the build profile (`build.rs`).
#[command(name = "rigd", version = env!("RIGD_VERSION_LINE"), about)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// `rigd`'s subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Validate a rig config and its DBC, print the message map and the worst-case bus load.
    Check(crate::cli::check::CheckArgs),
    /// Write an excitation signal as CSV, print its figures, check it against actuator limits.
    Signal(crate::cli::signal::SignalArgs),
    /// Export a run recording to another format (the raw bus as a candump log).
    Export(crate::cli::export::ExportArgs),
    /// Import a bus log of a run (candump -L, Vector ASC) to a recording `rigd report` reads.
    Import(crate::cli::import::ImportArgs),
    /// Do one run of an excitation on the bench (or the emulated bench) and record it.
    Run(crate::cli::run::RunArgs),
    /// Print the frames on a bus, or of a bus log, decoded with the DBC's signal names.
    Monitor(crate::cli::monitor::MonitorArgs),
    /// Run a campaign plan (variants x excitations x repeats with rests), resume one, or show
    /// how far one got.
    Campaign(crate::cli::campaign::CampaignArgs),
    /// Generate a campaign's report (tables, plots, CSV/JSON) from its recordings.
    Report(crate::cli::report::ReportArgs),
    /// Run as a daemon: own the bench, run one campaign at a time, serve the control API on a
    /// Unix socket.
    Serve(crate::cli::serve::ServeArgs),
    /// The daemon's client verbs (start, status, watch, ...).
    #[command(flatten)]
    Client(crate::cli::client::ClientCommand),
    /// Print the shell completion script for rigd (bash, zsh, fish, elvish, powershell).
    Completions {
        /// The shell to complete for.
        shell: crate::cli::docs::Shell,
    },
    /// Write rigd's man pages (rigd.1 and one per subcommand) into a folder.
    Man {
        /// The folder to write the pages into (created if missing), e.g. /usr/local/share/man/man1.
        #[arg(long)]
        out_dir: std::path::PathBuf,
    },
}

/// The command tree as clap sees it (for the man pages, the completions and the tests).
pub fn command() -> clap::Command {
    Cli::command()
}

/// Every subcommand's full name at every depth, as the man pages name them (`rigd-campaign-run`),
/// `help` and hidden ones left out; the top (`rigd`) first.
pub fn command_names() -> Vec<String> {
    fn walk(cmd: &clap::Command, name: &str, out: &mut Vec<String>) {
        out.push(name.to_string());
        for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
            if sub.get_name() != "help" {
                walk(sub, &format!("{name}-{}", sub.get_name()), out);
            }
        }
    }
    let mut names = Vec::new();
    walk(&command(), "rigd", &mut names);
    names
}

/// Parses the process's arguments and runs the command: the process's exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            // The daemon's unit must not restart a command line that can never work.
            let serve = std::env::args_os().nth(1).is_some_and(|a| a == "serve");
            return ExitCode::from(exit::of_usage(&e, serve));
        }
    };
    dispatch(cli.command)
}

/// Runs one parsed command.
pub fn dispatch(parsed: Command) -> ExitCode {
    match parsed {
        Command::Check(args) => crate::cli::check::run(&args),
        Command::Signal(args) => crate::cli::signal::main(&args),
        Command::Export(args) => crate::cli::export::main(&args),
        Command::Import(args) => crate::cli::import::main(&args),
        Command::Run(args) => crate::cli::run::run(&args),
        Command::Monitor(args) => crate::cli::monitor::run(&args),
        Command::Campaign(args) => crate::cli::campaign::run(&args),
        Command::Report(args) => crate::cli::report::main(&args),
        Command::Serve(args) => crate::cli::serve::run(&args),
        Command::Client(cmd) => crate::cli::client::run(cmd),
        Command::Completions { shell } => {
            let mut out = rig_core::stdout::stdout();
            crate::cli::docs::write_completions(&mut command(), "rigd", shell, &mut out);
            ExitCode::SUCCESS
        }
        Command::Man { out_dir } => match crate::cli::docs::write_man_pages(command(), &out_dir) {
            Ok(pages) => {
                eprintln!("rigd man: {} pages in {}", pages.len(), out_dir.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("rigd man: {}: {e}", out_dir.display());
                ExitCode::from(exit::EXIT_RUNTIME)
            }
        },
    }
}
