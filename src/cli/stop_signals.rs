//! The signals that stop a foreground run or campaign (`rigd run`, `rigd campaign run|resume`):
//! SIGINT (Ctrl-C), SIGTERM (`kill`, a supervisor) and SIGHUP (the terminal closed). All three are
//! caught, so that the actuator is stopped safely (ramped home), the recording closed and the
//! journal written, as the daemon does on SIGTERM; left to their default, SIGTERM and SIGHUP would
//! end the process at once and leave the actuator to its command watchdog.

use tokio::signal::unix::{Signal, SignalKind, signal};

/// A stop signal received.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopSignal {
    /// SIGINT: Ctrl-C at the terminal. A campaign escalates on a second one.
    Interrupt,
    /// SIGTERM: asked to end (by `kill` or a supervisor): stop the current run safely now.
    Terminate,
    /// SIGHUP: the controlling terminal went away: stop the current run safely now.
    Hangup,
}

impl StopSignal {
    /// The signal's name, for messages.
    pub fn name(self) -> &'static str {
        match self {
            StopSignal::Interrupt => "Ctrl-C",
            StopSignal::Terminate => "SIGTERM",
            StopSignal::Hangup => "SIGHUP",
        }
    }
}

/// The three signal streams, installed once for the whole run or campaign (a stream installed
/// per wait would leave moments in which a signal is not listened for).
pub struct StopSignals {
    interrupt: Signal,
    terminate: Signal,
    hangup: Signal,
}

impl StopSignals {
    /// Installs the handlers; from then on the signals no longer end the process.
    pub fn install() -> std::io::Result<Self> {
        Ok(Self {
            interrupt: signal(SignalKind::interrupt())?,
            terminate: signal(SignalKind::terminate())?,
            hangup: signal(SignalKind::hangup())?,
        })
    }

    /// The next stop signal; `None` if the streams ended (the runtime is shutting down).
    pub async fn next(&mut self) -> Option<StopSignal> {
        tokio::select! {
            s = self.interrupt.recv() => s.map(|()| StopSignal::Interrupt),
            s = self.terminate.recv() => s.map(|()| StopSignal::Terminate),
            s = self.hangup.recv() => s.map(|()| StopSignal::Hangup),
        }
    }
}
