//! The control tick's clock. Two sources, one behaviour, tokio's `MissedTickBehavior::Skip`: the
//! first tick at `t0`, then one every period; after a stall the tick returned is the first one
//! missed (so its lateness is the stall's), and the ones after it that are also past are skipped.
//!
//! - [`TickSource::Tokio`]: tokio's interval. The only choice in virtual time (a paused runtime
//!   advances it); in real time tokio's timer wheel rounds every deadline up to its next
//!   millisecond, so a 1 kHz loop ticks up to a whole period late.
//! - [`TickSource::TimerFd`]: a Linux timerfd on `CLOCK_MONOTONIC` armed with absolute deadlines
//!   and polled through tokio's reactor: epoll wakes the loop within microseconds of the
//!   deadline. For real time only (the bench, `--sim --realtime`). Should the timer ever fail,
//!   the ticker says so once and goes on with tokio's interval: a control loop must not stop.

use std::io;
use std::os::fd::OwnedFd;
use std::time::Duration;

use nix::sys::time::TimeSpec;
use nix::sys::timerfd::{ClockId, Expiration, TimerFd, TimerFlags, TimerSetTimeFlags};
use nix::time::{ClockId as Clock, clock_gettime};
use tokio::io::Interest;
use tokio::io::unix::AsyncFd;
use tokio::time::{Instant, Interval, MissedTickBehavior};

/// Which clock drives the control tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TickSource {
    /// tokio's interval: virtual and real time, millisecond granularity in real time.
    #[default]
    Tokio,
    /// A timerfd with absolute deadlines: real time only, microsecond wake-ups.
    TimerFd,
}

/// The control tick; see the module docs.
pub struct Ticker {
    t0: Instant,
    period: Duration,
    clock: Inner,
}

enum Inner {
    Tokio(Interval),
    TimerFd {
        fd: AsyncFd<OwnedFd>,
        /// Expirations read so far: the next tick to serve is number `expired`.
        expired: u64,
    },
}

impl Ticker {
    /// Ticks at `t0`, `t0 + period`, ... from `source`. A timerfd that cannot be set up is
    /// reported and replaced by tokio's interval.
    pub fn new(source: TickSource, t0: Instant, period: Duration) -> Self {
        let clock = match source {
            TickSource::Tokio => tokio_interval(t0, period),
            TickSource::TimerFd => match timerfd(t0, period) {
                Ok(fd) => Inner::TimerFd { fd, expired: 0 },
                Err(e) => {
                    tracing::warn!(
                        "control tick: no timerfd ({e}); ticking on tokio's millisecond timer"
                    );
                    tokio_interval(t0, period)
                }
            },
        };
        Self { t0, period, clock }
    }

    /// Waits for the next tick and returns when it was scheduled.
    pub async fn tick(&mut self) -> Instant {
        match &mut self.clock {
            Inner::Tokio(interval) => interval.tick().await,
            Inner::TimerFd { fd, expired } => match read_expirations(fd).await {
                Ok(n) => {
                    let first_missed = u32::try_from(*expired).unwrap_or(u32::MAX);
                    *expired += n;
                    self.t0 + self.period * first_missed
                }
                Err(e) => {
                    tracing::warn!(
                        "control tick: the timerfd failed ({e}); ticking on tokio's millisecond \
                         timer from now on"
                    );
                    let next = Instant::now() + self.period;
                    self.clock = tokio_interval(next, self.period);
                    Box::pin(self.tick()).await
                }
            },
        }
    }
}

fn tokio_interval(t0: Instant, period: Duration) -> Inner {
    let mut interval = tokio::time::interval_at(t0, period);
    interval.set_missed_tick_behavior(MissedTickBehavior::Skip);
    Inner::Tokio(interval)
}

/// A non-blocking timerfd whose first expiry is `t0` (on `CLOCK_MONOTONIC`, the clock of
/// `std::time::Instant` and of tokio's unpaused clock) and then every `period`.
fn timerfd(t0: Instant, period: Duration) -> io::Result<AsyncFd<OwnedFd>> {
    let fd = TimerFd::new(
        ClockId::CLOCK_MONOTONIC,
        TimerFlags::TFD_NONBLOCK | TimerFlags::TFD_CLOEXEC,
    )?;
    let now_mono = clock_gettime(Clock::CLOCK_MONOTONIC)?;
    let now = Instant::now();
    let first = now_mono + TimeSpec::from_duration(t0.saturating_duration_since(now))
        - TimeSpec::from_duration(now.saturating_duration_since(t0));
    fd.set(
        Expiration::IntervalDelayed(first, TimeSpec::from_duration(period)),
        TimerSetTimeFlags::TFD_TIMER_ABSTIME,
    )?;
    // SAFETY: an `OwnedFd` is an open descriptor for as long as it lives, and its `as_raw_fd`
    // always returns that descriptor; the `AsyncFd` owns it until it is dropped.
    let fd = unsafe { AsyncFd::register_with_interest(OwnedFd::from(fd), Interest::READABLE) }?;
    Ok(fd)
}

/// How many periods have expired since the last read (at least one).
async fn read_expirations(fd: &AsyncFd<OwnedFd>) -> io::Result<u64> {
    loop {
        let mut guard = fd.readable().await?;
        let read = guard.try_io(|fd| {
            let mut count = [0u8; 8];
            nix::unistd::read(fd.get_ref(), &mut count)?;
            Ok(u64::from_ne_bytes(count))
        });
        match read {
            Ok(result) => return result,
            // Spurious readiness: wait again.
            Err(_would_block) => continue,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In virtual time the schedule is exact: t0, t0 + p, then after a stall the first tick missed
    /// and the first deadline after the present.
    #[tokio::test(start_paused = true)]
    async fn the_schedule_in_virtual_time_is_exact() {
        let period = Duration::from_millis(2);
        let t0 = Instant::now() + Duration::from_millis(5);
        let mut ticker = Ticker::new(TickSource::Tokio, t0, period);
        assert_eq!(ticker.tick().await, t0);
        assert_eq!(ticker.tick().await, t0 + period);
        tokio::time::advance(period * 5).await;
        assert_eq!(ticker.tick().await, t0 + period * 2);
        assert_eq!(ticker.tick().await, t0 + period * 7);
    }

    /// Both sources keep to the grid in real time and skip what a stall made them miss. Only what
    /// no load can change is asserted (a busy machine may wake the loop late at any tick): the
    /// first tick is t0, every tick is on the grid and later than the one before, the tick served
    /// after a stall is one the stall covered, and the next one lies after the stall.
    #[tokio::test]
    async fn both_sources_keep_the_grid_and_skip_what_they_missed() {
        for source in [TickSource::Tokio, TickSource::TimerFd] {
            let period = Duration::from_millis(2);
            let t0 = Instant::now() + Duration::from_millis(5);
            let mut ticker = Ticker::new(source, t0, period);
            let on_grid = |t: Instant| (t - t0).as_nanos().is_multiple_of(period.as_nanos());
            let mut last = ticker.tick().await;
            assert_eq!(last, t0, "{source:?}");
            for _ in 0..3 {
                let t = ticker.tick().await;
                assert!(
                    on_grid(t) && t > last,
                    "{source:?}: {:?} after {:?}",
                    t - t0,
                    last - t0
                );
                last = t;
            }
            std::thread::sleep(period * 5);
            let stall_end = Instant::now();
            let served = ticker.tick().await;
            assert!(
                on_grid(served) && served > last,
                "{source:?}: {:?}",
                served - t0
            );
            assert!(
                served < stall_end,
                "{source:?}: the tick served after a stall is a missed one"
            );
            let next = ticker.tick().await;
            assert!(on_grid(next), "{source:?}: {:?}", next - t0);
            assert!(
                next > stall_end,
                "{source:?}: the backlog is skipped: {:?}",
                next - t0
            );
        }
    }
}
