//! Test-only crash and hold points, so that the tests can stop the campaign at exact places (and
//! then SIGKILL it, or send it the operator's request), instead of hoping a timer lands mid-run.
//!
//! Set by hidden environment variables that the CLI and `rigd serve` read only in a build with the
//! cargo feature `test-hooks`, which the test command turns on and no other build does: a stray
//! variable on the bench is ignored (with a warning), it cannot freeze or hold the daemon.
//! - `RIGD_TEST_FREEZE_AFTER_EVENT=<n>`: right after the n-th journal line this process appends
//!   is durable, print `RIGD_TEST_FROZEN: ...` on stderr and block the process for ever; the test
//!   then kills it with SIGKILL. `<n>+<s>` freezes `s` seconds of campaign clock after that line
//!   instead (mid-run or mid-rest, depending on what the line was).
//! - `RIGD_TEST_TEAR_EVENT=<n>`: write only the first half of the n-th line (and fsync it), then
//!   freeze: a kill in the middle of a journal write.
//! - `RIGD_TEST_HOLD_AFTER_EVENT=<n>[:<k>]`: right after the n-th journal line a campaign's
//!   journal writer appends is durable, hold the campaign clock of a virtual-time campaign still,
//!   then print `RIGD_TEST_HELD: ...` on stderr; the hold ends once the operator's `k`-th request
//!   (default 1) from then on is journaled (an `operator` line: pause, resume, stop or abort, i.e.
//!   Ctrl-C, `rigd pause|resume|abort`, SIGTERM to the daemon), or when the campaign's runner
//!   ends. Everything else goes on meanwhile: signals and control requests are served, the
//!   runner journals the request, then the campaign carries on from where it was, as it would
//!   have had the request come at that instant. A test thus waits for the marker, then asks for
//!   what it tests, and the request lands exactly there (mid-run after a `run_started`, mid-rest
//!   after a `rest_started`), however slow the machine. With `k` = 2 a test can send two requests
//!   (Ctrl-C twice) into the same instant: it waits for the first's `operator` line before it
//!   sends the second. One hold per process: only the first time the n-th line comes (the
//!   daemon's later campaigns, a resume, run unheld); a line written outside a campaign's
//!   runtime (`rigd abandon`'s one line) is not held. On the wall clock (`--realtime`, the real
//!   bench) time cannot be held: the run goes on during the hold.
//!
//! Freezing blocks the thread, which stops everything because the campaign runs on a
//! current-thread runtime; the recorder's own thread stops with it for lack of messages.
//!
//! Holding must not block that thread (the signal and the request must still get through): it
//! runs a blocking task ([`tokio::task::spawn_blocking`]) that waits for the end of the hold, and
//! a paused tokio clock does not auto-advance while a blocking task runs (tokio's documented
//! behaviour, see `tokio::time::pause`). The run's timers therefore do not fire: the run waits at
//! its current instant, with its recording open.

use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::Duration;

/// The variable that freezes the process after the n-th journal line (see the module doc).
pub const FREEZE_AFTER_EVENT: &str = "RIGD_TEST_FREEZE_AFTER_EVENT";
/// The variable that tears the n-th journal line and freezes (see the module doc).
pub const TEAR_EVENT: &str = "RIGD_TEST_TEAR_EVENT";
/// The variable that holds the campaign clock after the n-th journal line (see the module doc).
pub const HOLD_AFTER_EVENT: &str = "RIGD_TEST_HOLD_AFTER_EVENT";
/// What a frozen process prints on stderr.
pub const FROZEN_MARKER: &str = "RIGD_TEST_FROZEN";
/// What a held campaign prints on stderr once its clock is held.
pub const HELD_MARKER: &str = "RIGD_TEST_HELD";

/// Where to freeze or hold, if anywhere. The default freezes and holds nowhere.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CrashHooks {
    freeze_after: Option<u32>,
    freeze_delay_s: f64,
    tear_at: Option<u32>,
    hold: Option<HoldPoint>,
}

/// `RIGD_TEST_HOLD_AFTER_EVENT=<after>:<requests>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct HoldPoint {
    after: u32,
    requests: u32,
}

impl HoldPoint {
    fn parse(value: &str) -> Result<Self, String> {
        let (n, k) = value.split_once(':').unwrap_or((value, "1"));
        match (n.parse::<u32>(), k.parse::<u32>()) {
            (Ok(after), Ok(requests)) if after > 0 && requests > 0 => Ok(Self { after, requests }),
            _ => Err(format!(
                "{HOLD_AFTER_EVENT}={value}: expected <event count>[:<operator requests>]"
            )),
        }
    }
}

/// The process's one hold: whether it was taken, and the operator requests it still waits for
/// (0: not holding).
struct HoldState {
    taken: bool,
    requests_left: u32,
}

static HOLD: Mutex<HoldState> = Mutex::new(HoldState {
    taken: false,
    requests_left: 0,
});
/// Signalled when `requests_left` drops to 0.
static HOLD_ENDED: Condvar = Condvar::new();

fn hold_state() -> MutexGuard<'static, HoldState> {
    // Nothing is left half-done under the lock: a poisoned lock is taken over.
    HOLD.lock().unwrap_or_else(|p| p.into_inner())
}

/// The runner journaled an operator request (an `operator` line): the hold, if one is in
/// effect, waits for one request fewer. No effect without a hold.
pub fn operator_request() {
    let mut state = hold_state();
    if state.requests_left > 0 {
        state.requests_left -= 1;
        if state.requests_left == 0 {
            HOLD_ENDED.notify_all();
        }
    }
}

/// The runner is done: a hold still in effect ends (nothing would end it any more). No effect
/// without a hold.
pub fn end_hold() {
    let mut state = hold_state();
    if state.requests_left > 0 {
        state.requests_left = 0;
        HOLD_ENDED.notify_all();
    }
}

/// Whether this build reads the hooks (the cargo feature `test-hooks`).
pub const ENABLED: bool = cfg!(feature = "test-hooks");

impl CrashHooks {
    /// From the environment variables above in a `test-hooks` build; an error names the variable
    /// and its bad value. In any other build the variables are ignored, and one that is set is
    /// named in a warning on stderr.
    pub fn from_env() -> Result<Self, String> {
        Self::from_vars(|name| std::env::var(name).ok(), ENABLED)
    }

    /// [`CrashHooks::from_env`] over any source of variables, with the hooks `enabled` or not.
    pub fn from_vars(var: impl Fn(&str) -> Option<String>, enabled: bool) -> Result<Self, String> {
        if !enabled {
            for name in [FREEZE_AFTER_EVENT, TEAR_EVENT, HOLD_AFTER_EVENT] {
                if var(name).is_some() {
                    eprintln!(
                        "rigd: {name} is set, but this build has no test hooks (cargo feature \
                         `test-hooks`): ignored"
                    );
                }
            }
            return Ok(Self::default());
        }
        let mut hooks = Self::default();
        if let Some(value) = var(FREEZE_AFTER_EVENT) {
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
        if let Some(value) = var(TEAR_EVENT) {
            match value.parse::<u32>() {
                Ok(n) if n > 0 => hooks.tear_at = Some(n),
                _ => return Err(format!("{TEAR_EVENT}={value}: expected an event count")),
            }
        }
        if let Some(value) = var(HOLD_AFTER_EVENT) {
            hooks.hold = Some(HoldPoint::parse(&value)?);
        }
        Ok(hooks)
    }

    /// Whether the n-th appended line is to be torn.
    pub fn tears(&self, n: u32) -> bool {
        self.tear_at == Some(n)
    }

    /// Called when the n-th line is durable: holds, freezes now, or arms a timer, if that is the
    /// point.
    pub fn after_append(&self, n: u32) {
        if let Some(hold) = self.hold.filter(|h| h.after == n) {
            hold_campaign(hold);
        }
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

/// Starts the hold (see the module docs), unless the process's one hold was taken already.
fn hold_campaign(hold: HoldPoint) {
    // A campaign runs on a current-thread runtime of its own; any other line (`rigd abandon`'s,
    // written on the daemon's multi-thread server runtime) has no clock to hold and no runner
    // to end the hold.
    let runtime = tokio::runtime::Handle::try_current()
        .ok()
        .filter(|r| r.runtime_flavor() == tokio::runtime::RuntimeFlavor::CurrentThread);
    let Some(runtime) = runtime else {
        eprintln!(
            "rigd: {HOLD_AFTER_EVENT}: journal event {} was not written by a campaign's runner; \
             not held",
            hold.after
        );
        return;
    };
    {
        let mut state = hold_state();
        if state.taken {
            return;
        }
        state.taken = true;
        state.requests_left = hold.requests;
    }
    // The clock stands still from here, while the blocking task runs (until the hold ends).
    drop(runtime.spawn_blocking(|| {
        let mut state = hold_state();
        while state.requests_left > 0 {
            state = HOLD_ENDED.wait(state).unwrap_or_else(|p| p.into_inner());
        }
    }));
    eprintln!(
        "{HELD_MARKER}: after journal event {}, until {} operator request(s)",
        hold.after, hold.requests
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hold_points_parse() {
        assert_eq!(
            HoldPoint::parse("6"),
            Ok(HoldPoint {
                after: 6,
                requests: 1
            })
        );
        assert_eq!(
            HoldPoint::parse("6:2"),
            Ok(HoldPoint {
                after: 6,
                requests: 2
            })
        );
        for bad in ["", "0", "6:0", "6:", "x", "6+1", "-1"] {
            let err = HoldPoint::parse(bad).unwrap_err();
            assert!(err.contains(HOLD_AFTER_EVENT), "{err}");
        }
    }

    #[test]
    fn the_variables_are_read_only_when_the_hooks_are_built_in() {
        let set = |name: &str| (name == HOLD_AFTER_EVENT).then(|| "6:2".to_string());
        let off = CrashHooks::from_vars(set, false).unwrap();
        assert_eq!(off, CrashHooks::default());
        let on = CrashHooks::from_vars(set, true).unwrap();
        assert_eq!(
            on.hold,
            Some(HoldPoint {
                after: 6,
                requests: 2
            })
        );
        let bad = |name: &str| (name == TEAR_EVENT).then(|| "x".to_string());
        assert!(CrashHooks::from_vars(bad, true).is_err());
        assert!(CrashHooks::from_vars(bad, false).is_ok());
    }
}
