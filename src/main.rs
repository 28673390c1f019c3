//! The `rigd` command line: one subcommand per module of `rigd::cli`; the exit code of each
//! outcome is `rigd::cli::exit`'s.

use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};
use rigd::cli::exit;

/// Runs the hydro-pneumatic suspension test bench over SocketCAN.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a rig config and its DBC, print the message map and the worst-case bus load.
    Check(rigd::cli::check::CheckArgs),
    /// Write an excitation signal as CSV, print its figures, check it against actuator limits.
    Signal(rigd::cli::signal::SignalArgs),
    /// Export a run recording to another format (the raw bus as a candump log).
    Export(rigd::cli::export::ExportArgs),
    /// Do one run of an excitation on the bench (or the emulated bench) and record it.
    Run(rigd::cli::run::RunArgs),
    /// Print the frames on a bus decoded with the DBC's signal names.
    Monitor(rigd::cli::monitor::MonitorArgs),
    /// Run a campaign plan (variants x excitations x repeats with rests), resume one, or show
    /// how far one got.
    Campaign(rigd::cli::campaign::CampaignArgs),
    /// Generate a campaign's report (tables, plots, CSV/JSON) from its recordings.
    Report(rigd::cli::report::ReportArgs),
    /// Run as a daemon: own the bench, run one campaign at a time, serve the control API on a
    /// Unix socket.
    Serve(rigd::cli::serve::ServeArgs),
    #[command(flatten)]
    Client(rigd::cli::client::ClientCommand),
    /// Print the shell completion script for rigd (bash, zsh, fish, elvish, powershell).
    Completions {
        /// The shell to complete for.
        shell: rigd::cli::docs::Shell,
    },
    /// Write rigd's man pages (rigd.1 and one per subcommand) into a folder.
    Man {
        /// The folder to write the pages into (created if missing), e.g. /usr/local/share/man/man1.
        #[arg(long)]
        out_dir: std::path::PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            // The daemon's unit must not restart a command line that can never work.
            let serve = std::env::args_os().nth(1).is_some_and(|a| a == "serve");
            return ExitCode::from(exit::of_usage(&e, serve));
        }
    };
    match cli.command {
        Command::Check(args) => rigd::cli::check::run(&args),
        Command::Signal(args) => signal(&args),
        Command::Export(args) => export(&args),
        Command::Run(args) => rigd::cli::run::run(&args),
        Command::Monitor(args) => rigd::cli::monitor::run(&args),
        Command::Campaign(args) => rigd::cli::campaign::run(&args),
        Command::Report(args) => report(&args),
        Command::Serve(args) => rigd::cli::serve::run(&args),
        Command::Client(cmd) => rigd::cli::client::run(cmd),
        Command::Completions { shell } => {
            let mut out = rig_core::stdout::stdout();
            rigd::cli::docs::write_completions(&mut Cli::command(), "rigd", shell, &mut out);
            ExitCode::SUCCESS
        }
        Command::Man { out_dir } => {
            match rigd::cli::docs::write_man_pages(Cli::command(), &out_dir) {
                Ok(pages) => {
                    eprintln!("rigd man: {} pages in {}", pages.len(), out_dir.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("rigd man: {}: {e}", out_dir.display());
                    ExitCode::from(exit::EXIT_RUNTIME)
                }
            }
        }
    }
}

fn report(args: &rigd::cli::report::ReportArgs) -> ExitCode {
    match rigd::cli::report::run(args) {
        Ok(summary) => {
            let text = rigd::cli::report::describe(&summary);
            let _ = std::io::Write::write_all(&mut rig_core::stdout::stdout(), text.as_bytes());
            if summary.recordings_damaged > 0 {
                eprintln!(
                    "rigd report: {} recording(s) damaged or unusable, left out of the figures \
                     (the report lists them): {}",
                    summary.recordings_damaged,
                    summary.html.display()
                );
            }
            ExitCode::from(exit::of_report(&summary))
        }
        Err(e) => {
            eprintln!("rigd report: {e}");
            ExitCode::from(exit::of_report_error(&e))
        }
    }
}

fn signal(args: &rigd::cli::signal::SignalArgs) -> ExitCode {
    match rigd::cli::signal::run(args, &mut rig_core::stdout::stdout()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rigd signal: {e}");
            ExitCode::from(exit::of_signal_error(&e))
        }
    }
}

fn export(args: &rigd::cli::export::ExportArgs) -> ExitCode {
    match rigd::cli::export::run(args) {
        Ok(summary) => {
            eprintln!("rigd export: {} frames written", summary.frames);
            if let Some(end) = &summary.truncated {
                eprintln!("rigd export: the recording is {end}; the log ends there");
            }
            ExitCode::from(exit::of_export(&summary))
        }
        Err(e) => {
            eprintln!("rigd export: {e}");
            ExitCode::from(exit::of_export_error(&e))
        }
    }
}
