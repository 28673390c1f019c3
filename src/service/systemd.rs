//! systemd integration through `sd_notify`: `READY=1` once the socket listens, `WATCHDOG=1` at a
//! third of `WATCHDOG_USEC` (the unit asks for at least every half), `STATUS=` lines as the
//! daemon's state changes, `STOPPING=1` on shutdown. Every call is a no-op without
//! `NOTIFY_SOCKET`, so the daemon runs the same outside systemd.

use std::time::Duration;

use sd_notify::NotifyState;

/// Whether systemd started us (a notify socket is set).
pub fn under_systemd() -> bool {
    std::env::var_os("NOTIFY_SOCKET").is_some()
}

fn notify(states: &[NotifyState<'_>]) {
    if let Err(e) = sd_notify::notify(states) {
        tracing::warn!("sd_notify: {e}");
    }
}

/// Tells systemd the daemon is ready (`READY=1`) with a `STATUS=` line.
pub fn ready(status: &str) {
    notify(&[NotifyState::Ready, NotifyState::Status(status)]);
}

/// Updates the `STATUS=` line systemd shows.
pub fn status(status: &str) {
    notify(&[NotifyState::Status(status)]);
}

/// Tells systemd the daemon is stopping (`STOPPING=1`) with a `STATUS=` line.
pub fn stopping(status: &str) {
    notify(&[NotifyState::Stopping, NotifyState::Status(status)]);
}

/// Feeds systemd's watchdog (`WATCHDOG=1`).
pub fn watchdog() {
    notify(&[NotifyState::Watchdog]);
}

/// How often to send `WATCHDOG=1`, if systemd asked for a watchdog.
pub fn watchdog_interval() -> Option<Duration> {
    sd_notify::watchdog_enabled().map(|period| period / 3)
}
