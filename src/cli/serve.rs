//! `rigd serve`: the daemon. Loads and checks the rig config (exit 78, EX_CONFIG, when it is
//! invalid, so systemd does not restart it), sets up logging, builds the campaign backend for
//! the bench (`--sim`: the emulated bench in-process) and serves the control API until SIGTERM.
//! Exit codes: 0 stopped cleanly, 1 runtime failure, 78 bad config or flags (a flag clap refuses,
//! such as `--listen` without `--token-file`, too: `cli::exit::of_usage`).

pub use super::exit::EXIT_CONFIG;
use super::exit::EXIT_RUNTIME;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;

use crate::campaign::bench::BenchChoice;
use crate::campaign::hooks::CrashHooks;
use crate::service::campaigns::{Campaigns, CampaignsSetup};
use crate::service::limits::ConnectionCaps;
use crate::service::logging::{self, LogFormat};
use crate::service::server::{Listen, serve};
use crate::service::{Backend, Daemon};

/// The daemon runtime's blocking threads at most (see `deploy/rigd.service`, `TasksMax=`).
pub const MAX_BLOCKING_THREADS: usize = 16;

/// Options of `rigd serve`.
#[derive(Debug, Clone, clap::Args)]
pub struct ServeArgs {
    /// The rig config (TOML); its DBC is named relative to it.
    #[arg(long)]
    pub config: PathBuf,
    /// Where campaigns live (`<state-dir>/campaigns/<name>-<time>/`).
    #[arg(long, default_value = "/var/lib/rigd")]
    pub state_dir: PathBuf,
    /// The control socket to create.
    #[arg(long, default_value = "/run/rigd/rigd.sock")]
    pub socket: PathBuf,
    /// Group given the socket (mode 0660); left as is when the group does not exist.
    #[arg(long, default_value = "rig")]
    pub socket_group: String,
    /// Run the emulated bench (sim-rig) in-process instead of the CAN bus.
    #[arg(long)]
    pub sim: bool,
    /// With --sim: campaigns run in virtual time (tests, demos).
    #[arg(long, requires = "sim")]
    pub virtual_time: bool,
    /// Also listen on TCP at this address (loopback only unless --allow-remote); requires
    /// --token-file.
    #[arg(long, requires = "token_file")]
    pub listen: Option<SocketAddr>,
    /// The bearer token for --listen (the file's first line).
    #[arg(long)]
    pub token_file: Option<PathBuf>,
    /// Allow --listen on a non-loopback address.
    #[arg(long)]
    pub allow_remote: bool,
    /// Log format [default: journald under systemd, else text].
    #[arg(long, value_enum)]
    pub log_format: Option<LogFormat>,
}

/// Bad flags or config: what and where.
#[derive(Debug, thiserror::Error)]
pub enum ServeSetupError {
    /// `--listen` names an address that is not loopback, without `--allow-remote`.
    #[error("--listen {0}: not a loopback address; add --allow-remote to listen on it")]
    NotLoopback(SocketAddr),
    /// The `--token-file` cannot be read, or its token is shorter than 16 characters.
    #[error("--token-file {}: {why}", path.display())]
    Token {
        /// The token file.
        path: PathBuf,
        /// Why it is refused.
        why: String,
    },
    /// The rig config does not load, or a test hook variable is malformed: the message.
    #[error("{0}")]
    Config(String),
    /// The descriptor limit leaves too few control connections beside the campaign's reserve.
    #[error("{0}")]
    Descriptors(String),
    /// The `--state-dir` (or its `campaigns/` folder) cannot be made or used.
    #[error("--state-dir {}: {why}", path.display())]
    StateDir {
        /// The state directory.
        path: PathBuf,
        /// The operating system's error.
        why: String,
    },
}

/// The TCP listener's address and token, checked.
pub fn tcp_listen(args: &ServeArgs) -> Result<Option<(SocketAddr, String)>, ServeSetupError> {
    let Some(addr) = args.listen else {
        return Ok(None);
    };
    if !addr.ip().is_loopback() && !args.allow_remote {
        return Err(ServeSetupError::NotLoopback(addr));
    }
    let path = args.token_file.clone().unwrap_or_default();
    let max_bytes = rig_core::input_file::CONFIG_MAX_BYTES;
    let text = rig_core::input_file::read_to_string(&path, max_bytes).map_err(|e| {
        ServeSetupError::Token {
            path: path.clone(),
            why: e.to_string(),
        }
    })?;
    let token = text.lines().next().unwrap_or("").trim().to_string();
    if token.len() < 16 {
        return Err(ServeSetupError::Token {
            path,
            why: format!(
                "the token is {} characters; at least 16 are required",
                token.len()
            ),
        });
    }
    Ok(Some((addr, token)))
}

/// Runs the daemon with the backend `make_backend` builds from the checked arguments.
pub fn run_with(
    args: &ServeArgs,
    make_backend: impl FnOnce(&ServeArgs) -> Result<Box<dyn Backend>, ServeSetupError>,
) -> ExitCode {
    let note = logging::init(args.log_format.unwrap_or_else(LogFormat::default_for_env));
    if let Some(note) = note {
        tracing::warn!("{note}");
    }
    let setup = || -> Result<_, ServeSetupError> {
        let tcp = tcp_listen(args)?;
        std::fs::create_dir_all(args.state_dir.join("campaigns")).map_err(|e| {
            ServeSetupError::StateDir {
                path: args.state_dir.clone(),
                why: e.to_string(),
            }
        })?;
        let caps = ConnectionCaps::for_this_process(tcp.is_some())
            .map_err(ServeSetupError::Descriptors)?;
        Ok((tcp, caps, make_backend(args)?))
    };
    let (tcp, caps, backend) = match setup() {
        Ok(v) => v,
        Err(e) => {
            tracing::error!("{e}");
            eprintln!("rigd serve: {e}");
            return ExitCode::from(super::exit::of_serve_setup(&e));
        }
    };
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        // The control requests that read files (a plan's load, the status's look at the state
        // directory) run on these; more wait their turn. Bounded so that the process's threads
        // are (the unit's TasksMax=).
        .max_blocking_threads(MAX_BLOCKING_THREADS)
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("rigd serve: cannot start the async runtime: {e}");
            return ExitCode::from(EXIT_RUNTIME);
        }
    };
    let listen = Listen {
        socket: args.socket.clone(),
        socket_group: Some(args.socket_group.clone()),
        tcp,
        caps,
    };
    let daemon = Daemon::new(backend, args.state_dir.clone());
    match runtime.block_on(serve(daemon, listen)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("{e}");
            eprintln!("rigd serve: {e}");
            ExitCode::from(EXIT_RUNTIME)
        }
    }
}

/// `rigd serve`: checks the rig config, then serves with the campaign backend on its bench.
pub fn run(args: &ServeArgs) -> ExitCode {
    run_with(args, |args| {
        let rig = rig_core::config::Rig::load(&args.config)
            .map_err(|e| ServeSetupError::Config(e.to_string()))?;
        let bench = if args.sim {
            BenchChoice::Simulated {
                virtual_time: args.virtual_time,
            }
        } else {
            BenchChoice::Can {
                interface: Some(rig.config.can.interface.clone()),
            }
        };
        let hooks = CrashHooks::from_env().map_err(ServeSetupError::Config)?;
        let backend = Campaigns::new(CampaignsSetup {
            rig_config: args.config.clone(),
            bench,
            state_dir: args.state_dir.clone(),
            hooks,
        })
        .map_err(|e| ServeSetupError::Config(e.to_string()))?;
        Ok(Box::new(backend))
    })
}
