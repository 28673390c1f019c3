//! The bench replayed offline: the same bench as a live run (`task::Bench`), fed the frames of a
//! [`Trace`] at the ticks and arrival times the live bench recorded, with its output collected
//! instead of sent. Same code path, same noise seed, same arithmetic: a replay of a live run gives
//! its frames bit for bit, so comparing the two checks the live bench against its model whatever
//! the timing of the run was.

use std::sync::Arc;

use rig_core::can::{BusError, CanFrame};
use rig_core::config::RigConfig;
use rig_core::protocol::Protocol;

use super::task::{Bench, Outbox};
use super::trace::Trace;
use super::{BenchError, BenchOptions, BenchReport};
use crate::model::SuspensionParams;

/// What a replay gives: every frame the bench sent, with its tick time, and its report.
#[derive(Debug, Clone, PartialEq)]
pub struct Replayed {
    /// (tick time s, frame), in the order sent.
    pub frames: Vec<(f64, CanFrame)>,
    /// What the replayed bench reports at its end.
    pub report: BenchReport,
}

/// Why a trace cannot be replayed on this bench.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The bench could not be built from the trace's files.
    #[error(transparent)]
    Bench(#[from] BenchError),
    /// The trace's tick rate differs from the rig config's sample rate.
    #[error(
        "the trace was written at {trace_hz} Hz, the rig config samples at {rig_hz} Hz: replay it \
         with the rig config it was written with"
    )]
    Rate {
        /// The trace's `sample_rate_hz`.
        trace_hz: f64,
        /// The rig config's `timing.sample_rate_hz`.
        rig_hz: f64,
    },
}

struct Collect(Vec<(f64, CanFrame)>);

impl Outbox for Collect {
    async fn put(&mut self, t_s: f64, frame: &CanFrame) -> Result<(), BusError> {
        self.0.push((t_s, *frame));
        Ok(())
    }
}

/// Replays `trace` on the bench that `rig`, `suspension` and `options` build (the trace's own
/// `start` line says which options the live bench had: the caller builds them from it).
pub fn replay(
    rig: &RigConfig,
    protocol: Arc<Protocol>,
    suspension: &SuspensionParams,
    options: BenchOptions,
    trace: &Trace,
) -> Result<Replayed, ReplayError> {
    let mut bench = Bench::new(rig, protocol, suspension, options)?;
    let rate_hz = bench.sample_rate_hz();
    if trace.start.sample_rate_hz != rate_hz {
        return Err(ReplayError::Rate {
            trace_hz: trace.start.sample_rate_hz,
            rig_hz: rate_hz,
        });
    }
    let mut out = Collect(Vec::new());
    let mut received = trace.frames.iter().peekable();
    // As the live loop computes it, so that the tick times agree to the bit.
    let dt_s = 1.0 / rate_hz;
    for n in 0..trace.ticks {
        let t_s = n as f64 * dt_s;
        while let Some(f) = received.next_if(|f| f.tick == n) {
            bench.on_frame(f.t_s, &f.frame);
        }
        let sent = bench.finish_tick(&mut out, n, t_s);
        // `Collect` never waits, so the tick's future is ready the first time it is polled.
        if let Err(e) = poll_ready(sent) {
            unreachable!("collecting frames cannot fail: {e}");
        }
    }
    Ok(Replayed {
        frames: out.0,
        report: bench.into_report(),
    })
}

/// Runs a future that never waits (nothing in it awaits I/O or time) to its end.
fn poll_ready<T>(future: impl std::future::Future<Output = T>) -> T {
    let mut future = std::pin::pin!(future);
    let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
    match future.as_mut().poll(&mut cx) {
        std::task::Poll::Ready(v) => v,
        std::task::Poll::Pending => unreachable!("a replay tick waited on something"),
    }
}
