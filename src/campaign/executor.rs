//! What the campaign asks of the run engine: make one run of the plan, writing its recording
//! where told, and stop it safely if asked. [`RunExecutor`] is that contract; the adapters to
//! `rigd::run` (the simulated bench in-process, the real bench over SocketCAN) implement it, and
//! tests can drive the runner with their own.

use std::future::Future;
use std::path::PathBuf;
use std::time::SystemTime;

use tokio::sync::watch;

use super::control::StopRequest;
use super::schedule::PlannedRun;

/// One attempt at a planned run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunAttempt {
    /// The run, as planned.
    pub run: PlannedRun,
    /// 1 for the first attempt in this process.
    pub attempt: u32,
    /// Absolute path of the recording (`<out_path>.partial` while it is written).
    pub out_path: PathBuf,
    /// Campaign-clock time at the start of the run: the recording's log times count from it.
    pub wall_clock_origin: SystemTime,
}

/// A run that completed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSuccess {
    /// The finished recording; must be the job's `out_path`.
    pub recording: PathBuf,
    /// The run's metrics from its samples (`None` if it gave none).
    pub metrics: Option<rig_core::metrics::RunMetrics>,
    /// The run engine's summary, as JSON (journaled as is).
    pub summary: serde_json::Value,
}

/// Why a run did not complete (`bad_input`, `runtime`, `stopped` in the daemon's outcome).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// A trip, a fault, a bus error: the bench may do better next time.
    Runtime,
    /// The run cannot be made as planned (an excitation the actuator cannot follow, a config the
    /// run engine refuses): retrying cannot help, the campaign stops.
    BadInput,
    /// Stopped on the operator's request (abort).
    Stopped,
}

/// A run that did not complete, and what kind of failure it was (which decides retry, skip
/// or stop).
#[derive(Debug, Clone, PartialEq)]
pub struct RunFailed {
    /// What kind of failure: decides what the failure policy can do about it.
    pub kind: FailureKind,
    /// Why, as text for the technician (journaled).
    pub reason: String,
    /// The closed recording the run left, if any (the runner moves it aside either way).
    pub recording: Option<PathBuf>,
}

/// Where a run is, as the executor reports it while the run goes.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunState {
    /// The run's phase (`preflight`, `excitation`, `ramp-home`, ...); empty before it starts.
    pub step: String,
    /// Time since the run started and its scheduled total, s.
    pub t_s: f64,
    /// The run's scheduled total, s (0 while unknown).
    pub total_s: f64,
}

/// Makes runs. `stop` carries the operator's stop request: on [`StopRequest::Now`] the run is
/// to be stopped safely at once (ramp home if the actuator is healthy) and reported as
/// [`FailureKind::Stopped`]; [`StopRequest::AfterRun`] does not concern the run. `state` is
/// for the executor to say how far the run is (it may say nothing).
pub trait RunExecutor {
    /// Makes the attempt `job`: its recording at `job.out_path`, stopping safely on
    /// [`StopRequest::Now`] from `stop` and reporting progress on `state` as it goes.
    fn execute(
        &self,
        job: &RunAttempt,
        stop: watch::Receiver<StopRequest>,
        state: watch::Sender<RunState>,
    ) -> impl Future<Output = Result<RunSuccess, RunFailed>>;

    /// Reads the oil temperature of the bench fitted with the plan's variant `variant` (index),
    /// between runs (a rest that waits for the oil): the DAQ's next `DaqOilTemperature`. An
    /// error says why there is no reading (no message, the bus cannot be opened); the default
    /// is a bench without the sensor.
    fn read_oil(
        &self,
        variant: usize,
    ) -> impl Future<Output = Result<crate::run::oil_reading::OilReading, String>> {
        let _ = variant;
        async { Err("this bench has no oil-temperature sensor".to_string()) }
    }
}

/// A borrowed executor makes runs too (the runner can then be given `&executor`).
impl<E: RunExecutor> RunExecutor for &E {
    fn execute(
        &self,
        job: &RunAttempt,
        stop: watch::Receiver<StopRequest>,
        state: watch::Sender<RunState>,
    ) -> impl Future<Output = Result<RunSuccess, RunFailed>> {
        (**self).execute(job, stop, state)
    }

    fn read_oil(
        &self,
        variant: usize,
    ) -> impl Future<Output = Result<crate::run::oil_reading::OilReading, String>> {
        (**self).read_oil(variant)
    }
}
