//! The campaign clock: what the journal's `t` and a rest's `until` are measured on.
//!
//! On the real bench (and `--sim --realtime`) it is the wall clock. In a virtual-time campaign it
//! is the wall-clock time the campaign (or this resume of it) started at, plus tokio's elapsed
//! time, which the paused runtime advances instantly: rests and runs take no wall time, and the
//! journal still reads like a real campaign. A resumed virtual campaign starts its clock at the
//! journal's last `t`, so its times keep increasing.

use std::time::{Duration, SystemTime, UNIX_EPOCH};

use tokio::time::Instant;

use super::journal::ClockKind;

/// The campaign clock: wall-clock time, or virtual time from an origin (see the module doc).
/// Copied freely: every copy reads the same time.
#[derive(Debug, Clone, Copy)]
pub struct CampaignClock {
    kind: ClockKind,
    origin_ns: u64,
    origin: Instant,
}

impl CampaignClock {
    /// The wall clock.
    pub fn wall() -> Self {
        Self {
            kind: ClockKind::Wall,
            origin_ns: wall_now_ns(),
            origin: Instant::now(),
        }
    }

    /// Virtual time starting at `origin_ns` now.
    pub fn virtual_from(origin_ns: u64) -> Self {
        Self {
            kind: ClockKind::Virtual,
            origin_ns,
            origin: Instant::now(),
        }
    }

    /// Which clock this is, as journaled.
    pub fn kind(&self) -> ClockKind {
        self.kind
    }

    /// Now, ns since the Unix epoch.
    pub fn now_ns(&self) -> u64 {
        match self.kind {
            ClockKind::Wall => wall_now_ns(),
            ClockKind::Virtual => {
                let elapsed = u64::try_from(self.origin.elapsed().as_nanos()).unwrap_or(u64::MAX);
                self.origin_ns.saturating_add(elapsed)
            }
        }
    }

    /// Now as a `SystemTime` (the run engine's wall-clock origin for MCAP log times).
    pub fn now_system(&self) -> SystemTime {
        UNIX_EPOCH + Duration::from_nanos(self.now_ns())
    }

    /// How long from now until `until_ns`, zero if it has passed.
    pub fn until(&self, until_ns: u64) -> Duration {
        Duration::from_nanos(until_ns.saturating_sub(self.now_ns()))
    }
}

/// The wall clock, ns since the Unix epoch (0 if the system clock is before 1970).
pub fn wall_now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}
