//! Test-only crash points, so that the kill tests can stop the campaign at exact places and then
//! SIGKILL it, instead of hoping a timer lands mid-run.
//!
//! Set by hidden environment variables that the CLI reads (never set them on a real bench):
//! - `RIGD_TEST_FREEZE_AFTER_EVENT=<n>`: right after the n-th journal line this process appends
//!   is durable, print `RIGD_TEST_FROZEN: ...` on stderr and block the process for ever; the test
//!   then kills it with SIGKILL. `<n>+<s>` freezes `s` seconds of campaign clock after that line
//!   instead (mid-run or mid-rest, depending on what the line was).
//! - `RIGD_TEST_TEAR_EVENT=<n>`: write only the first half of the n-th line (and fsync it), then
//!   freeze: a kill in the middle of a journal write.
//!
//! Freezing blocks the thread, which stops everything because the campaign runs on a
//! current-thread runtime; the recorder's own thread stops with it for lack of messages.

use std::time::Duration;

pub const FREEZE_AFTER_EVENT: &str = "RIGD_TEST_FREEZE_AFTER_EVENT";
pub const TEAR_EVENT: &str = "RIGD_TEST_TEAR_EVENT";
/// What a frozen process prints on stderr.
pub const FROZEN_MARKER: &str = "RIGD_TEST_FROZEN";

/// Where to freeze, if anywhere. The default freezes nowhere.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CrashHooks {
    freeze_after: Option<u32>,
    freeze_delay_s: f64,
    tear_at: Option<u32>,
}

impl CrashHooks {
    /// From the environment variables above; an error names the variable and its bad value.
    pub fn from_env() -> Result<Self, String> {
        let mut hooks = Self::default();
        if let Ok(value) = std::env::var(FREEZE_AFTER_EVENT) {
            let (n, delay) = match value.split_once('+') {
                Some((n, d)) => (
                    n,
                    d.parse::<f64>().ok().filter(|d| d.is_finite() && *d >= 0.0),
                ),
                None => (value.as_str(), Some(0.0)),
            };
            match (n.parse::<u32>(), delay) {
                (Ok(n), Some(d)) if n > 0 => {
                    hooks.freeze_after = Some(n);
                    hooks.freeze_delay_s = d;
                }
                _ => {
                    return Err(format!(
                        "{FREEZE_AFTER_EVENT}={value}: expected <event count>[+<seconds>]"
                    ));
                }
            }
        }
        if let Ok(value) = std::env::var(TEAR_EVENT) {
            match value.parse::<u32>() {
                Ok(n) if n > 0 => hooks.tear_at = Some(n),
                _ => return Err(format!("{TEAR_EVENT}={value}: expected an event count")),
            }
        }
        Ok(hooks)
    }

    /// Whether the n-th appended line is to be torn.
    pub fn tears(&self, n: u32) -> bool {
        self.tear_at == Some(n)
    }

    /// Called when the n-th line is durable: freezes now, or arms a timer, if that is the point.
    pub fn after_append(&self, n: u32) {
        if self.freeze_after != Some(n) {
            return;
        }
        if self.freeze_delay_s == 0.0 {
            self.freeze(&format!("after journal event {n}"));
        }
        let hooks = self.clone();
        let delay = Duration::from_secs_f64(self.freeze_delay_s);
        tokio::spawn(async move {
            tokio::time::sleep(delay).await;
            hooks.freeze(&format!(
                "{} s after journal event {n}",
                hooks.freeze_delay_s
            ));
        });
    }

    /// Blocks this thread for ever, for the test to SIGKILL the process.
    pub fn freeze(&self, why: &str) -> ! {
        eprintln!("{FROZEN_MARKER}: {why}");
        loop {
            std::thread::sleep(Duration::from_secs(3600));
        }
    }
}
