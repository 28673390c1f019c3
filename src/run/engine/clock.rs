//! The run's time base: seconds since the loop started (tokio's clock, so virtual under a paused
//! runtime), and the MCAP log time of a run time (the campaign's wall-clock origin plus it).

use std::time::Duration;

use tokio::time::Instant;

/// The run time base and the control period.
pub(super) struct RunClock {
    t0: Instant,
    /// Unix time of `t0`, ns.
    origin_ns: u64,
    period: Duration,
}

impl RunClock {
    /// A time base starting now, ticking at `control_rate_hz`.
    pub(super) fn starting_now(origin_ns: u64, control_rate_hz: f64) -> Self {
        Self {
            t0: Instant::now(),
            origin_ns,
            period: Duration::from_secs_f64(1.0 / control_rate_hz),
        }
    }

    pub(super) fn t0(&self) -> Instant {
        self.t0
    }

    /// The control period.
    pub(super) fn period(&self) -> Duration {
        self.period
    }

    /// `t` on the run time base, s.
    pub(super) fn secs(&self, t: Instant) -> f64 {
        t.saturating_duration_since(self.t0).as_secs_f64()
    }

    /// Now on the run time base, s.
    pub(super) fn now_s(&self) -> f64 {
        self.secs(Instant::now())
    }

    /// The index of the control tick whose deadline is `deadline_s` (deadlines are whole periods
    /// after `t0`).
    pub(super) fn tick_of(&self, deadline_s: f64) -> u64 {
        (deadline_s / self.period.as_secs_f64()).round() as u64
    }

    /// The MCAP `log_time` of run time `t_s`, ns since the Unix epoch.
    pub(super) fn log_ns(&self, t_s: f64) -> u64 {
        self.origin_ns
            .saturating_add((t_s.max(0.0) * 1e9).round() as u64)
    }
}
