//! Runs against an emulated bench in the same process: a fresh [`VirtualBus`], the bench on one
//! port, the run on another. Under `tokio::time::pause()` the whole run goes in virtual time.

use rig_core::can::{Bus, VirtualBus, VirtualBusConfig, VirtualBusError};
use tokio::sync::watch;

use super::request::{FailureKind, RunCancel, RunFailure, RunProgress, RunRequest, RunSummary};

/// Node names on the virtual bus.
pub const BENCH_NODE: &str = "bench";
/// rigd's node name on the virtual bus.
pub const RIGD_NODE: &str = "rigd";

fn bus_failure(e: VirtualBusError) -> RunFailure {
    RunFailure {
        kind: FailureKind::BadInput,
        reason: format!("virtual bus: {e}"),
        recording: None,
        summary: None,
    }
}

/// Connects `bench` (which spawns the emulated bench's tasks on the port it is given and
/// returns a handle on them) and rigd to a new virtual bus with the rig's bitrate, runs
/// `request`, and hands back the result with the bench's handle (to shut it down).
pub async fn run_on_virtual_bus<H, E: std::fmt::Display>(
    request: RunRequest,
    cancel: RunCancel,
    progress: watch::Sender<RunProgress>,
    bench: impl FnOnce(Bus, &VirtualBus) -> Result<H, E>,
) -> (Result<RunSummary, RunFailure>, Option<H>) {
    let vbus = VirtualBus::new(VirtualBusConfig {
        bitrate_bps: request.rig.can.bitrate_bps,
        ..VirtualBusConfig::default()
    });
    let ports = vbus
        .connect(BENCH_NODE)
        .and_then(|b| Ok((b, vbus.connect(RIGD_NODE)?)));
    let (bench_port, rigd_port) = match ports {
        Ok(p) => p,
        Err(e) => return (Err(bus_failure(e)), None),
    };
    let handle = match bench(bench_port, &vbus) {
        Ok(h) => h,
        Err(e) => {
            return (
                Err(RunFailure {
                    kind: FailureKind::BadInput,
                    reason: format!("the emulated bench did not start: {e}"),
                    recording: None,
                    summary: None,
                }),
                None,
            );
        }
    };
    let result = super::execute_observed(request, rigd_port, cancel, progress).await;
    (result, Some(handle))
}

/// A run against sim-rig's emulated bench, and what the bench says it did.
#[derive(Debug)]
pub struct SimRun {
    /// The run's summary, or why it failed.
    pub result: Result<RunSummary, RunFailure>,
    /// The bench's own account (commands accepted and refused, faults raised, frames sent);
    /// `None` when it did not start.
    pub bench: Option<sim_rig::bench::BenchReport>,
}

/// Runs `request` against sim-rig's emulated bench, fitted with the request's suspension file,
/// in-process on a fresh virtual bus. In virtual time when the caller's runtime is paused.
pub async fn run_with_sim(
    request: RunRequest,
    options: sim_rig::bench::BenchOptions,
    cancel: RunCancel,
    progress: watch::Sender<RunProgress>,
) -> SimRun {
    let suspension = match rig_core::config::SuspensionParams::load(&request.suspension_path) {
        Ok(s) => s,
        Err(e) => {
            return SimRun {
                result: Err(RunFailure::bad_input(e.to_string())),
                bench: None,
            };
        }
    };
    let rig = request.rig.clone();
    let protocol = request.protocol.clone();
    let (result, handle) = run_on_virtual_bus(request, cancel, progress, |port, _| {
        sim_rig::bench::spawn(port, &rig, protocol, suspension, options)
    })
    .await;
    let bench = match handle {
        Some(h) => Some(h.shutdown().await),
        None => None,
    };
    SimRun { result, bench }
}

/// A reading of the oil sensor between runs ([`super::oil_reading::read_oil`]) from sim-rig's
/// emulated bench fitted with `suspension`, in-process on a fresh virtual bus: the bench is
/// powered up for as long as the reading takes (its DAQ sends the oil temperature from its first
/// tick), and its account is handed back with the reading, for the strut's temperatures.
pub async fn read_oil_with_sim(
    rig: &rig_core::config::RigConfig,
    protocol: std::sync::Arc<rig_core::protocol::Protocol>,
    suspension: rig_core::config::SuspensionParams,
    options: sim_rig::bench::BenchOptions,
) -> (
    Result<super::oil_reading::OilReading, String>,
    Option<sim_rig::bench::BenchReport>,
) {
    let Some(sensor) = rig.oil_temperature.as_ref() else {
        return (
            Err("the rig config has no [oil_temperature] sensor".into()),
            None,
        );
    };
    let vbus = VirtualBus::new(VirtualBusConfig {
        bitrate_bps: rig.can.bitrate_bps,
        ..VirtualBusConfig::default()
    });
    let ports = vbus
        .connect(BENCH_NODE)
        .and_then(|b| Ok((b, vbus.connect(RIGD_NODE)?)));
    let (bench_port, mut rigd_port) = match ports {
        Ok(p) => p,
        Err(e) => return (Err(format!("virtual bus: {e}")), None),
    };
    let handle = match sim_rig::bench::spawn(bench_port, rig, protocol.clone(), suspension, options)
    {
        Ok(h) => h,
        Err(e) => return (Err(format!("the emulated bench did not start: {e}")), None),
    };
    let reading = super::oil_reading::read_oil(&mut rigd_port, &protocol, sensor).await;
    (reading, Some(handle.shutdown().await))
}
