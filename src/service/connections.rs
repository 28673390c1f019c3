//! Serving the control API on one listener with bounded resources:
//! - at most `max` connections at once ([`super::limits`] sizes it): a permit is taken *before*
//!   `accept`, so a connection beyond the cap is never accepted and costs the daemon no
//!   descriptor; it waits in the kernel's listen backlog until a connection closes;
//! - a request's headers must all arrive within [`HEADER_TIMEOUT`] of the connection being ready
//!   for them (a client that connects and sends nothing, or dribbles, is dropped), and fit in
//!   [`MAX_HEADER_BYTES`];
//! - each connection's [`Peer`] (the Unix socket's credentials; nothing over TCP) goes with its
//!   requests as an extension;
//! - an `accept` that fails for want of descriptors or memory (anything but the client having gone
//!   away) is retried after [`ACCEPT_BACKOFF`], never ends the server;
//! - on close, no new connection is taken and those open are drained (an idle one is closed at
//!   once, a request under way finishes).

use std::io;
use std::sync::Arc;
use std::time::Duration;

use axum::{Extension, Router};
use hyper::server::conn::http1;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncRead, AsyncWrite};
use tokio::sync::{Semaphore, watch};

use super::daemon::ConnectionSlots;
use super::peer::Peer;

/// How long a connection may take to send a request's headers (each request's, on a kept-alive
/// connection): a `rigd` command sends them at once; 10 s is ample on a loaded machine.
pub const HEADER_TIMEOUT: Duration = Duration::from_secs(10);

/// The most a request's headers may take, bytes (hyper's read buffer; its smallest allowed is
/// 8 KiB). A bearer token and the few headers the API reads are far less.
pub const MAX_HEADER_BYTES: usize = 16 * 1024;

/// The wait before accepting again after `accept` failed for want of a resource.
pub const ACCEPT_BACKOFF: Duration = Duration::from_millis(100);

/// A listener the control API is served on.
pub trait Listener: Send + 'static {
    /// A connection's stream.
    type Stream: AsyncRead + AsyncWrite + Unpin + Send + 'static;
    /// The next connection and who is at its other end.
    fn next_connection(&self) -> impl Future<Output = io::Result<(Self::Stream, Peer)>> + Send;
}

impl Listener for tokio::net::UnixListener {
    type Stream = tokio::net::UnixStream;
    async fn next_connection(&self) -> io::Result<(Self::Stream, Peer)> {
        let (stream, _) = self.accept().await?;
        let peer = Peer::of_unix(&stream);
        Ok((stream, peer))
    }
}

impl Listener for tokio::net::TcpListener {
    type Stream = tokio::net::TcpStream;
    async fn next_connection(&self) -> io::Result<(Self::Stream, Peer)> {
        let (stream, _) = self.accept().await?;
        Ok((stream, Peer::Unknown))
    }
}

/// Slots for `max` connections.
pub fn slots(max: usize) -> ConnectionSlots {
    ConnectionSlots {
        free: Arc::new(Semaphore::new(max)),
        max,
    }
}

/// Serves `router` on `listener` with `slots` until `closing` turns `true`, then drains (see the
/// module docs). `name` names the listener in the log.
pub async fn serve(
    name: &'static str,
    listener: impl Listener,
    router: Router,
    slots: ConnectionSlots,
    mut closing: watch::Receiver<bool>,
) {
    let drain = GracefulShutdown::new();
    let mut full_logged = false;
    loop {
        let permit = match slots.free.clone().try_acquire_owned() {
            Ok(p) => p,
            Err(_) => {
                if !full_logged {
                    tracing::warn!(
                        listener = name,
                        max = slots.max,
                        "every control connection slot is taken: new connections wait"
                    );
                    full_logged = true;
                }
                tokio::select! {
                    p = slots.free.clone().acquire_owned() => p.expect("the slots are never closed"),
                    _ = closing.wait_for(|c| *c) => break,
                }
            }
        };
        let accepted = tokio::select! {
            a = listener.next_connection() => a,
            _ = closing.wait_for(|c| *c) => break,
        };
        let (stream, peer) = match accepted {
            Ok(a) => a,
            Err(e) => {
                drop(permit);
                // The client went away before it was accepted: that connection's affair only.
                // Anything else (no descriptor or memory left) passes: wait a little.
                if !connection_gone(&e) {
                    tracing::warn!(listener = name, "cannot accept a connection: {e}");
                    tokio::select! {
                        _ = tokio::time::sleep(ACCEPT_BACKOFF) => {}
                        _ = closing.wait_for(|c| *c) => break,
                    }
                }
                continue;
            }
        };
        if slots.free.available_permits() > 0 {
            full_logged = false;
        }
        let service = TowerToHyperService::new(router.clone().layer(Extension(peer)));
        let connection = http1::Builder::new()
            .timer(TokioTimer::new())
            .header_read_timeout(HEADER_TIMEOUT)
            .max_buf_size(MAX_HEADER_BYTES)
            .serve_connection(TokioIo::new(stream), service);
        let connection = drain.watch(connection);
        tokio::spawn(async move {
            if let Err(e) = connection.await {
                tracing::debug!(listener = name, "control connection ended: {e}");
            }
            drop(permit);
        });
    }
    drain.shutdown().await;
}

/// Whether `accept` failed because of the one connection (reset or aborted before it was
/// accepted) rather than for want of a resource of the process or the system.
fn connection_gone(e: &io::Error) -> bool {
    use io::ErrorKind::{ConnectionAborted, ConnectionRefused, ConnectionReset};
    matches!(
        e.kind(),
        ConnectionAborted | ConnectionRefused | ConnectionReset
    )
}
