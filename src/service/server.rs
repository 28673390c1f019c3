//! The daemon process from start to exit: bind the control socket (and the TCP listener, only
//! when asked for), say READY to systemd, keep the watchdog fed and `STATUS=` current, and on
//! SIGTERM or SIGINT stop the current run safely, let the campaign finish its journal, close the
//! listeners, remove the socket file and return (the process then exits 0).

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use tokio::signal::unix::{SignalKind, signal};

use super::daemon::Daemon;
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
    /// A signal handler cannot be installed.
    #[error("cannot install the {signal} handler: {source}")]
    Signal {
        /// The signal (`SIGTERM`, `SIGINT`).
        signal: &'static str,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The HTTP server failed while serving.
    #[error("the control API server failed: {0}")]
    Server(std::io::Error),
}

/// How often STATUS= is refreshed.
const STATUS_EVERY: Duration = Duration::from_secs(2);

/// Serves `daemon` until SIGTERM/SIGINT, then stops safely (see the module docs).
pub async fn serve(daemon: Daemon, listen: Listen) -> Result<(), ServeError> {
    let mut sigterm = signal(SignalKind::terminate()).map_err(|source| ServeError::Signal {
        signal: "SIGTERM",
        source,
    })?;
    let mut sigint = signal(SignalKind::interrupt()).map_err(|source| ServeError::Signal {
        signal: "SIGINT",
        source,
    })?;
    let signals = async move {
        tokio::select! {
            _ = sigterm.recv() => "SIGTERM",
            _ = sigint.recv() => "SIGINT",
        }
    };
    serve_until(daemon, listen, signals).await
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
            let l = tokio::net::TcpListener::bind(addr)
                .await
                .map_err(|source| ServeError::Tcp {
                    addr: *addr,
                    source,
                })?;
            tracing::warn!(%addr, "TCP listener (bearer token required)");
            Some((l, token.clone()))
        }
        None => None,
    };

    let closing = daemon.closing();
    let shutdown = move || {
        let mut c = closing.clone();
        async move {
            let _ = c.wait_for(|c| *c).await;
        }
    };
    let unix_server =
        axum::serve(unix, routes::router(daemon.clone())).with_graceful_shutdown(shutdown());
    let unix_task = tokio::spawn(async move { unix_server.await });
    let tcp_task = tcp.map(|(l, token)| {
        let server = axum::serve(l, routes::router_with_token(daemon.clone(), token))
            .with_graceful_shutdown(shutdown());
        tokio::spawn(async move { server.await })
    });

    let initial = daemon.status_line();
    systemd::ready(&initial);
    tracing::info!(status = %initial, "ready");

    let watchdog_every = systemd::watchdog_interval();
    let mut watchdog = tokio::time::interval(watchdog_every.unwrap_or(Duration::from_secs(3600)));
    let mut status_tick = tokio::time::interval(STATUS_EVERY);
    let mut last_status = initial;
    tokio::pin!(stop);
    let signal_name = loop {
        tokio::select! {
            name = &mut stop => break name,
            _ = watchdog.tick(), if watchdog_every.is_some() => systemd::watchdog(),
            _ = status_tick.tick() => {
                let line = daemon.status_line();
                if line != last_status {
                    systemd::status(&line);
                    last_status = line;
                }
            }
        }
    };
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
    match served {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(ServeError::Server(e)),
        Err(e) => Err(ServeError::Server(std::io::Error::other(e))),
    }
}
