//! The `rigd` command line: the command tree and its dispatch are `rigd::cli::app`'s; one
//! subcommand per module of `rigd::cli`; the exit code of each outcome is `rigd::cli::exit`'s.

fn main() -> std::process::ExitCode {
    rigd::cli::app::main()
}
