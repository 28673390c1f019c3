//! The emulated bench on a CAN bus: the servo actuator controller and the DAQ, driving the
//! paper's quarter-car model from the bus clock, framed per the DBC, with fault injection.
//!
//! ```ignore
//! let bench = sim_rig::bench::spawn(bus, &rig.config, protocol, suspension, BenchOptions::default())?;
//! // ... rigd commands the actuator and acquires the sensors over `bus`'s peers ...
//! let report = bench.shutdown().await;
//! ```
//!
//! One tokio task ticks at the DAQ's sample rate, `t_n = n / sample_rate_hz` after the bench
//! started, on `tokio::time` (so it runs in virtual time under `tokio::time::pause()`, and in real
//! time on SocketCAN). A late tick catches up at once (deadlines are absolute), so the model time
//! and the sample counter always match the bus clock: sample `n` is the state at `t0 + n / f_s`.
//! Per tick: the received frames are handled (commands, EStop), the actuator's loop and the model
//! advance over the tick, the sensors are sampled and the DAQ frames sent, then the actuator
//! status (at the control rate, every `round(f_s / f_control)` ticks) and, on their periods
//! (rounded to whole ticks), the heartbeats (the first one `BootUp`, then `Operational`) and the
//! DAQ status.
//!
//! - [`actuator`]: the controller's state machine (enable, watchdog, checksum and alive checks,
//!   stroke and following-error limits, faults, reset).
//! - [`servo`]: its position loop (second order, rate limited) and hydraulic lock.
//! - [`daq`]: sensor zero, noise, quantisation, validity, sensor faults.
//! - [`faults`]: the fault plan.
//! - [`report`]: what the bench returns at shutdown.
//! - [`trace`]: the input trace a run can write (every frame received, the tick that handled it).
//! - [`replay`]: the same bench, offline, driven by a trace: the frames it sends.
//! - `task`: the tick loop and the bus.

pub mod actuator;
pub mod daq;
pub mod faults;
pub mod replay;
pub mod report;
pub mod servo;
mod task;
pub mod trace;

use std::sync::Arc;

use rig_core::can::Bus;
use rig_core::config::RigConfig;
use rig_core::protocol::Protocol;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

use crate::model::{Form, ModelError, SuspensionParams};
pub use daq::{DaqSetupError, SensorNoise};
pub use faults::{Fault, FaultKind, FaultPlan, FaultPlanError, Node};
pub use report::{BenchReport, CommandCounts, FaultRecord, FrameCounts};
pub use servo::ServoParams;

/// How the emulated bench behaves beyond what the rig config says.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// Which equations the model integrates. Default: [`Form::Physical`] (gravity, the full
    /// force laws), what a bench physically is.
    pub form: Form,
    /// Seed of the sensor noise (and of the frame-loss draws): the same seed gives the same frames.
    pub noise_seed: u64,
    /// Noise and quantisation of the emulated sensors.
    pub noise: SensorNoise,
    /// Faults to inject, by node and time.
    pub faults: FaultPlan,
    /// The emulated servo drive's position loop.
    pub servo: ServoParams,
    /// A strut that is not cold: the temperatures it had when it was last on the bench, and
    /// how long it has stood since (thermal model only; ignored without it). `None`: the
    /// suspension file's initial temperature, a strut fitted cold.
    pub warm: Option<WarmStrut>,
}

/// The thermal state a strut comes to the bench with: a campaign's bench keeps its strut from
/// one run to the next, and the strut cools while it stands between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarmStrut {
    /// The oil's and the gas's temperatures when it was last on the bench (a session's end:
    /// [`BenchReport::end_temperatures`]).
    pub temperatures: crate::model::Temperatures,
    /// How long it has stood still since, s: it cools by the model's law at rest
    /// ([`QuarterCar::stand`](crate::model::QuarterCar::stand)) before the session starts.
    pub stood_s: f64,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            form: Form::Physical,
            noise_seed: 0,
            noise: SensorNoise::default(),
            faults: FaultPlan::none(),
            servo: ServoParams::default(),
            warm: None,
        }
    }
}

/// Why the bench could not start.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The rig config has a value the emulated bench cannot run with (e.g. a control rate above the
    /// sample rate).
    #[error("rig config: {field} = {value}: {reason}")]
    Rig {
        /// The config key, e.g. `timing.control_rate_hz`.
        field: &'static str,
        /// Its value, as written.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// The suspension file and the rig config give different tire stiffnesses; the bench's tire
    /// spring is the rig's, so they must agree.
    #[error(
        "the suspension file's tire stiffness {suspension_n_per_m} N/m differs from the rig's \
         tire.stiffness_n_per_m {rig_n_per_m} N/m: the bench's tire spring is the rig's; make \
         them agree"
    )]
    TireMismatch {
        /// The suspension file's `tire.stiffness_n_per_m`, N/m.
        suspension_n_per_m: f64,
        /// The rig config's `tire.stiffness_n_per_m`, N/m.
        rig_n_per_m: f64,
    },
    /// The DBC has no heartbeat message for an emulated node.
    #[error("the DBC has no heartbeat message for the {node} node (id {id}, heartbeat 0x{:x})", 0x700 + u32::from(*id))]
    NoHeartbeat {
        /// Which node: `actuator` or `daq`.
        node: &'static str,
        /// Its node id from the rig config.
        id: u8,
    },
    /// A servo parameter is out of its domain.
    #[error("servo parameter {field}: {reason}")]
    Servo {
        /// The parameter's name in [`ServoParams`].
        field: &'static str,
        /// Why it is refused.
        reason: String,
    },
    /// The DAQ's sensor setup failed.
    #[error("DAQ: {0}")]
    Daq(#[from] DaqSetupError),
    /// The fault plan is invalid.
    #[error("fault plan: {0}")]
    Faults(#[from] FaultPlanError),
    /// The quarter-car model could not be built.
    #[error("model: {0}")]
    Model(#[from] ModelError),
}

/// A running bench. Dropping it stops the task too; [`BenchHandle::shutdown`] stops it and
/// returns its report.
#[derive(Debug)]
pub struct BenchHandle {
    stop: Option<oneshot::Sender<()>>,
    /// Resolves (with an error: its sender is dropped) when the task's loop has ended.
    ended: oneshot::Receiver<()>,
    task: JoinHandle<BenchReport>,
}

/// How one session of the bench is run, beyond how the bench is built ([`BenchOptions`]).
#[derive(Debug, Default)]
pub struct Session {
    /// Write every frame the bench receives here (see [`trace`]); the report's `trace_error`
    /// says if it could not be written.
    pub trace: Option<trace::TraceWriter>,
    /// Stop by itself after the tick at this bench time, s ([`BenchHandle::ended`] then
    /// resolves). Bench time, not wall time: on a loaded machine the bench still runs every tick
    /// up to it. `None`: until [`BenchHandle::shutdown`].
    pub stop_after_s: Option<f64>,
}

impl BenchHandle {
    /// Stops the bench after its current tick and returns what it did.
    pub async fn shutdown(mut self) -> BenchReport {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        match (&mut self.task).await {
            Ok(report) => report,
            Err(e) if e.is_panic() => std::panic::resume_unwind(e.into_panic()),
            Err(e) => panic!("the bench task was cancelled from outside its handle: {e}"),
        }
    }

    /// True once the task has ended (a fatal bus error ends it; see the report's `bus_error`).
    pub fn is_finished(&self) -> bool {
        self.task.is_finished()
    }

    /// Waits until the bench has stopped by itself: at [`Session::stop_after_s`], or on a fatal
    /// bus error. Then [`BenchHandle::shutdown`] returns its report at once.
    pub async fn ended(&mut self) {
        let _ = (&mut self.ended).await;
    }
}

/// Starts the emulated actuator and DAQ on `bus` (a connected port: a virtual-bus node or an open
/// SocketCAN interface). Must be called inside a tokio runtime. The model starts at rest with the
/// actuator at home, disabled.
pub fn spawn(
    bus: Bus,
    rig: &RigConfig,
    protocol: Arc<Protocol>,
    suspension: SuspensionParams,
    options: BenchOptions,
) -> Result<BenchHandle, BenchError> {
    spawn_session(bus, rig, protocol, suspension, options, Session::default())
}

/// [`spawn`], run as `session` says (a trace, a stop time).
pub fn spawn_session(
    bus: Bus,
    rig: &RigConfig,
    protocol: Arc<Protocol>,
    suspension: SuspensionParams,
    options: BenchOptions,
    session: Session,
) -> Result<BenchHandle, BenchError> {
    let bench = task::Bench::new(rig, protocol, &suspension, options)?;
    let (stop_tx, stop_rx) = oneshot::channel();
    let (ended_tx, ended) = oneshot::channel::<()>();
    let task = tokio::spawn(async move {
        let report = bench.run(bus, stop_rx, session).await;
        drop(ended_tx);
        report
    });
    Ok(BenchHandle {
        stop: Some(stop_tx),
        ended,
        task,
    })
}
