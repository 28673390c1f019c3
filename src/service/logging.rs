//! Where the daemon's `tracing` output goes: human-readable text or JSON lines on stderr, or the
//! systemd journal (the default under systemd, with a fallback to text on stderr when the
//! journal socket is missing). Filtered by `RUST_LOG` (default `info`). Text has ANSI colours only
//! when stderr is a terminal.

use tracing_subscriber::EnvFilter;
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;

/// Where and how the daemon logs (`--log-format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    /// Human-readable lines on stderr
    Text,
    /// JSON lines on stderr, one object per event
    Json,
    /// The systemd journal (falls back to text on stderr when its socket is missing)
    Journald,
}

impl LogFormat {
    /// journald when systemd connected our stderr to the journal (`JOURNAL_STREAM`), else text.
    pub fn default_for_env() -> Self {
        if std::env::var_os("JOURNAL_STREAM").is_some() {
            LogFormat::Journald
        } else {
            LogFormat::Text
        }
    }
}

/// Installs the global subscriber. Returns a note to log once it is up (the journald fallback),
/// since nothing can be logged before.
pub fn init(format: LogFormat) -> Option<String> {
    let filter = || EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    // Colours only for a person at a terminal: a pipe, a file or a CI log gets plain text.
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let stderr_text = || {
        tracing_subscriber::fmt::layer()
            .with_ansi(ansi)
            .with_writer(std::io::stderr)
    };
    let mut note = None;
    let installed = match format {
        LogFormat::Text => tracing_subscriber::registry()
            .with(filter())
            .with(stderr_text())
            .try_init(),
        LogFormat::Json => tracing_subscriber::registry()
            .with(filter())
            .with(
                tracing_subscriber::fmt::layer()
                    .json()
                    .with_writer(std::io::stderr),
            )
            .try_init(),
        LogFormat::Journald => match tracing_journald::layer() {
            Ok(layer) => tracing_subscriber::registry()
                .with(filter())
                .with(layer.with_syslog_identifier("rigd".into()))
                .try_init(),
            Err(e) => {
                note = Some(format!("no journal ({e}): logging to stderr instead"));
                tracing_subscriber::registry()
                    .with(filter())
                    .with(stderr_text())
                    .try_init()
            }
        },
    };
    // Already installed (a test harness did): keep that one.
    let _ = installed;
    note
}
