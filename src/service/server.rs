//! The daemon process from start to exit: bind the control socket (and the TCP listener, only
//! when asked for), say READY to systemd, keep the watchdog fed and `STATUS=` current, and on
//! SIGTERM, SIGHUP or SIGINT stop the current run safely, let the campaign finish its journal,
//! close the listeners, remove the socket file and return (the process then exits 0).
//!
//! The stop signals are the CLI's ([`crate::cli::stop_signals`]): the daemon and a foreground
//! `rigd run` / `rigd campaign run` treat SIGTERM, SIGHUP and SIGINT alike (a safe stop), so that
//! neither a supervisor nor a closed terminal ever leaves the actuator to its watchdog. Signals
//! that come while the daemon stops are caught and ignored: the safe stop is under way (SIGKILL
//! is the way to cut it short).

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use crate::cli::stop_signals::StopSignals;

use super::connections;
use super::daemon::Daemon;
use super::limits::ConnectionCaps;
use super::routes;
use super::socket::{self, GroupOutcome, SocketError};
use super::systemd;

/// How the daemon listens.
#[derive(Debug, Clone)]
pub struct Listen {
    /// The Unix control socket to create.
    pub socket: PathBuf,
    /// Group given the socket (`rig`); `None` keeps the process's group.
    pub socket_group: Option<String>,
    /// A TCP listener with its bearer token, only when asked for.
    pub tcp: Option<(SocketAddr, String)>,
    /// How many connections each listener takes at once ([`ConnectionCaps::for_this_process`]).
    pub caps: ConnectionCaps,
}

/// Why the daemon could not serve.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The control socket cannot be set up.
    #[error(transparent)]
    Socket(#[from] SocketError),
    /// The TCP listener cannot bind.
    #[error("--listen {addr}: {source}")]
    Tcp {
        /// The `--listen` address.
        addr: SocketAddr,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The stop signals' handlers cannot be installed.
    #[error("cannot install the SIGTERM/SIGHUP/SIGINT handlers: {0}")]
    Signal(std::io::Error),
    /// A listener's task failed while serving.
    #[error("the control API server failed: {0}")]
    Server(std::io::Error),
}

/// How often STATUS= is refreshed.
const STATUS_EVERY: Duration = Duration::from_secs(2);

/// Serves `daemon` until SIGTERM, SIGHUP or SIGINT, then stops safely (see the module docs).
pub async fn serve(daemon: Daemon, listen: Listen) -> Result<(), ServeError> {
    let mut signals = StopSignals::install().map_err(ServeError::Signal)?;
    // Once installed, tokio's handlers stay for the life of the process (dropping the streams
    // does not restore the default action): a second signal cannot kill the safe stop.
    let first = async move {
        match signals.next().await {
            Some(s) => s.name(),
            None => "the signal streams' end",
        }
    };
    serve_until(daemon, listen, first).await
}

/// [`serve`], stopping when `stop` resolves (to the name of what stopped it, for the log)
/// instead of on a signal: for tests and embedding.
pub async fn serve_until(
    daemon: Daemon,
    listen: Listen,
    stop: impl std::future::Future<Output = &'static str>,
) -> Result<(), ServeError> {
    let (unix, group) = socket::bind(&listen.socket, listen.socket_group.as_deref())?;
    match (group, &listen.socket_group) {
        (Some(GroupOutcome::Set { gid }), Some(name)) => {
            tracing::info!(socket = %listen.socket.display(), group = %name, gid, "control socket 0660")
        }
        (Some(GroupOutcome::Missing), Some(name)) => tracing::warn!(
            socket = %listen.socket.display(),
            "group `{name}` does not exist: the socket (0660) keeps the daemon's group"
        ),
        (Some(GroupOutcome::NotPermitted { gid }), Some(name)) => tracing::warn!(
            socket = %listen.socket.display(),
            "not permitted to give the socket to group `{name}` ({gid}): it keeps the daemon's group"
        ),
        _ => tracing::info!(socket = %listen.socket.display(), "control socket 0660"),
    }
    let tcp = match &listen.tcp {
        Some((addr, token)) => {
            let l = bind_tcp(*addr).map_err(|source| ServeError::Tcp {
                addr: *addr,
                source,
            })?;
            let bound = l.local_addr().unwrap_or(*addr);
            tracing::warn!(addr = %bound, "TCP listener (bearer token required)");
            Some((l, token.clone()))
        }
        None => None,
    };

    let caps = listen.caps;
    tracing::info!(
        unix = caps.unix,
        tcp = caps.tcp,
        "control connections at most (the rest wait in the listen backlog)"
    );
    let unix_slots = connections::slots(caps.unix);
    let mut counted = vec![("unix", unix_slots.clone())];
    let unix_task = tokio::spawn(connections::serve(
        "unix",
        unix,
        routes::router(daemon.clone()),
        unix_slots,
        daemon.closing(),
    ));
    let tcp_task = tcp.map(|(l, token)| {
        let slots = connections::slots(caps.tcp);
        counted.push(("tcp", slots.clone()));
        tokio::spawn(connections::serve(
            "tcp",
            l,
            routes::router_with_token(daemon.clone(), token),
            slots,
            daemon.closing(),
        ))
    });
    daemon.count_connections(counted);

    let initial = status_line(&daemon).await;
    systemd::ready(&initial);
    tracing::info!(status = %initial, "ready");
    // STATUS= is kept current by a task of its own: its look at the state directory must never
    // hold up the watchdog.
    let status_task = tokio::spawn(refresh_status(daemon.clone(), initial));

    let watchdog_every = systemd::watchdog_interval();
    let mut watchdog = tokio::time::interval(watchdog_every.unwrap_or(Duration::from_secs(3600)));
    tokio::pin!(stop);
    let signal_name = loop {
        tokio::select! {
            name = &mut stop => break name,
            _ = watchdog.tick(), if watchdog_every.is_some() => systemd::watchdog(),
        }
    };
    status_task.abort();
    tracing::info!("{signal_name}: stopping safely");
    systemd::stopping("stopping: safe stop of the current run");
    // Keep feeding the watchdog while the run ramps home.
    let feeder = watchdog_every.map(|every| {
        tokio::spawn(async move {
            let mut t = tokio::time::interval(every);
            loop {
                t.tick().await;
                systemd::watchdog();
            }
        })
    });
    daemon.shut_down().await;
    daemon.close();
    let served = unix_task.await;
    if let Some(t) = tcp_task {
        let _ = t.await;
    }
    if let Some(f) = feeder {
        f.abort();
    }
    if let Err(e) = std::fs::remove_file(&listen.socket) {
        tracing::warn!("removing {}: {e}", listen.socket.display());
    }
    tracing::info!("stopped");
    served.map_err(|e| ServeError::Server(std::io::Error::other(e)))
}

/// The TCP listener's backlog: connections beyond its cap wait there (the kernel holds them, the
/// daemon spends nothing on them). tokio's own `bind` asks for 128, beyond which a client's
/// connect is dropped and retried for seconds; the Unix socket gets the system's maximum.
pub const TCP_BACKLOG: u32 = 1024;

/// Binds the TCP listener with [`TCP_BACKLOG`] (and `SO_REUSEADDR`, as tokio's `bind` does).
fn bind_tcp(addr: SocketAddr) -> std::io::Result<tokio::net::TcpListener> {
    let socket = match addr {
        SocketAddr::V4(_) => tokio::net::TcpSocket::new_v4()?,
        SocketAddr::V6(_) => tokio::net::TcpSocket::new_v6()?,
    };
    socket.set_reuseaddr(true)?;
    socket.bind(addr)?;
    socket.listen(TCP_BACKLOG)
}

/// The daemon's `STATUS=` line, worked out off the runtime (it reads the state directory).
async fn status_line(daemon: &Daemon) -> String {
    let d = daemon.clone();
    super::daemon::off_the_runtime(move || Ok(d.status_line()))
        .await
        .unwrap_or_else(|e| format!("status unknown: {e}"))
}

/// Sends `STATUS=` every [`STATUS_EVERY`] when it has changed since `last`.
async fn refresh_status(daemon: Daemon, mut last: String) {
    let mut tick = tokio::time::interval(STATUS_EVERY);
    loop {
        tick.tick().await;
        let line = status_line(&daemon).await;
        if line != last {
            systemd::status(&line);
            last = line;
        }
    }
}
