//! Daemon mode (`rigd serve`): a long-running process that owns the bench and runs one campaign at
//! a time, steered over an HTTP/JSON control API on a Unix socket (docs/api.md).
//!
//! - [`api`]: the wire types and [`api::ApiError`] (status codes, `{"error": ...}` bodies).
//! - [`backend`]: what the daemon needs of the campaign runner, as traits.
//! - [`campaigns`]: the backend over `rigd::campaign` that `rigd serve` runs campaigns with.
//! - [`daemon`]: the daemon's state and what each request does to it.
//! - [`routes`]: the HTTP routes, strict request parsing, size limits, SSE, bearer tokens.
//! - [`connections`]: serving a listener with a connection cap, a header timeout and each
//!   connection's [`peer`] (who the client is, and which files it could read itself).
//! - [`limits`]: the connection caps, sized from the descriptor limit with a reserve for the
//!   campaign.
//! - [`socket`]: the control socket on disk (stale file, 0660, the `rig` group).
//! - [`server`]: the process lifecycle (listen, READY, watchdog, SIGTERM/SIGHUP/SIGINT -> safe
//!   stop).
//! - [`systemd`]: `sd_notify`; [`logging`]: tracing to text, JSON or the journal.
//! - [`client`]: the client side, used by `rigd start|status|watch|...`.

pub mod api;
pub mod backend;
pub mod campaigns;
pub mod client;
pub mod connections;
pub mod daemon;
pub mod limits;
pub mod logging;
pub mod peer;
pub mod routes;
pub mod server;
pub mod socket;
pub mod systemd;
#[cfg(test)]
mod test_dirs;

pub use api::ApiError;
pub use backend::{Backend, CampaignHandle, EventSink, StartError};
pub use client::Client;
pub use daemon::Daemon;
pub use server::{Listen, serve};
