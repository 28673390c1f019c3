//! Test support for the run engine's integration tests: a run against an emulated bench on a
//! virtual bus, under paused time, and helpers to read the recording back.
//!
//! `TestBench` is a small stand-in for sim-rig's bench nodes (an actuator controller with a
//! first-order position loop, watchdog, checksum and alive checks, and a DAQ sampling the
//! paper's quarter-car model at 1 kHz), with the sensor and actuator faults the fault tests
//! need; bus-level faults (frame loss, silent nodes) use the virtual bus's own injection.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, SystemTime};

use rig_core::can::{Bus, BusEvent, VirtualBus, VirtualBusConfig};
use rig_core::config::{Rig, SensorRole};
use rig_core::excitation::ExcitationSpec;
use rig_core::protocol::{
    ActuatorState, ActuatorStatus, AliveCheck, AliveMonitor, DaqSample, DaqState, DaqStatus,
    Decoded, FaultCode, Heartbeat, NodeState, Protocol, Reading,
};
use rigd::run::{RunCancel, RunFailure, RunRequest, RunSummary, execute};
use sim_rig::model::{ActuatorInput, Form, QuarterCar, SuspensionParams};
use tokio::time::{Instant, MissedTickBehavior};

pub const RIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/rig-configs/3wpg-3000.toml");
pub const ORIGINAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/rig-configs/suspensions/original.toml"
);

/// A sensor fault from a time on (s since the bench started).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorFault {
    /// The reading repeats its value at `at_s`.
    Frozen,
    /// The DAQ flags the reading invalid (NaN at its input).
    Nan,
    /// The reading jumps to this value, in the sensor's DBC unit.
    Value(f64),
}

#[derive(Debug, Clone, Default)]
pub struct BenchFaults {
    pub sensor: Option<(SensorRole, f64, SensorFault)>,
    /// The actuator faults (HydraulicPressure) at this time.
    pub actuator_fault_at_s: Option<f64>,
    /// The DAQ (samples, status, heartbeat) goes silent at this time.
    pub daq_silent_at_s: Option<f64>,
    /// The actuator controller (status, heartbeat) goes silent at this time; it still obeys.
    pub actuator_silent_at_s: Option<f64>,
}

/// Runs the stand-in bench on `bus` until the returned handle is dropped or aborted.
pub fn spawn_bench(
    bus: Bus,
    protocol: Arc<Protocol>,
    rig: &Rig,
    params: &SuspensionParams,
    faults: BenchFaults,
) -> tokio::task::JoinHandle<()> {
    let mut model =
        QuarterCar::new(params, Form::Physical, QuarterCar::DEFAULT_MAX_STEP_S).unwrap();
    model.reset_at_rest(0.0, ActuatorInput::default()).unwrap();
    let config = rig.config.clone();
    tokio::spawn(async move {
        let (tx, mut rx) = bus.split();
        let dt = 1.0 / config.timing.sample_rate_hz;
        let mut tick = tokio::time::interval(Duration::from_secs_f64(dt));
        tick.set_missed_tick_behavior(MissedTickBehavior::Burst);
        let start = Instant::now();
        let mut state = ActuatorState::Disabled;
        let mut fault = FaultCode::None;
        let mut position_mm = config.actuator.home_position_mm;
        let mut setpoint_mm = position_mm;
        let mut last_valid_cmd: Option<f64> = None;
        let mut alive = AliveMonitor::new(16);
        let mut status_alive = ActuatorStatus::alive_counter(&protocol);
        let mut counter: u32 = 0;
        let mut frozen: Option<[Option<f64>; 4]> = None;
        let mut n: u64 = 0;
        let tau_s = 0.004;
        loop {
            tick.tick().await;
            let t = start.elapsed().as_secs_f64();
            while let Ok(Some(r)) = rx.try_recv() {
                let BusEvent::Frame(f) = r.event else {
                    continue;
                };
                match protocol.decode(&f) {
                    Ok(Decoded::ActuatorCmd(c)) => {
                        if alive.check(c.alive_counter) == AliveCheck::Stale {
                            continue;
                        }
                        last_valid_cmd = Some(t);
                        match state {
                            ActuatorState::Disabled
                                if c.enable
                                    && (c.position_setpoint_mm - position_mm).abs() < 2.0 =>
                            {
                                state = ActuatorState::Enabled;
                                setpoint_mm = c.position_setpoint_mm;
                            }
                            ActuatorState::Enabled if !c.enable => state = ActuatorState::Disabled,
                            ActuatorState::Enabled => setpoint_mm = c.position_setpoint_mm,
                            _ => {}
                        }
                    }
                    Ok(Decoded::EStop(_)) => {
                        state = ActuatorState::Fault;
                        fault = FaultCode::EStop;
                    }
                    _ => {}
                }
            }
            if state == ActuatorState::Enabled
                && last_valid_cmd
                    .is_none_or(|c| t - c > f64::from(config.actuator.command_watchdog_ms) / 1000.0)
            {
                state = ActuatorState::Fault;
                fault = FaultCode::CommandWatchdog;
            }
            if let Some(at) = faults.actuator_fault_at_s
                && t >= at
                && fault == FaultCode::None
            {
                state = ActuatorState::Fault;
                fault = FaultCode::HydraulicPressure;
            }
            let before = position_mm;
            if state == ActuatorState::Enabled {
                position_mm += (setpoint_mm - position_mm) * (1.0 - (-dt / tau_s).exp());
            }
            let w_m = (position_mm - config.actuator.home_position_mm) / 1000.0;
            let w_dot = (position_mm - before) / 1000.0 / dt;
            model.step(dt, w_m, w_dot).unwrap();
            let s = model.sensors();
            let mut values = [
                Some(s.sprung_displacement_m * 1000.0),
                Some(s.body_acceleration_mps2),
                Some(s.suspension_deflection_m * 1000.0),
                Some(s.tire_deflection_m * 1000.0),
            ];
            if let Some((role, at, kind)) = faults.sensor
                && t >= at
            {
                let i = SensorRole::ALL.iter().position(|r| *r == role).unwrap();
                match kind {
                    SensorFault::Frozen => {
                        let f = frozen.get_or_insert(values);
                        values[i] = f[i];
                    }
                    SensorFault::Nan => values[i] = None,
                    SensorFault::Value(v) => values[i] = Some(v),
                }
            }
            // Quantised to the DBC's resolution: the codec refuses nothing in range.
            let q = |v: Option<f64>, step: f64| v.map(|x| (x / step).round() * step);
            let channel = |sensor: usize| {
                let s = &config.sensors[sensor];
                protocol.daq_channel(&s.message, &s.signal).unwrap()
            };
            let daq_up = faults.daq_silent_at_s.is_none_or(|at| t < at);
            let actuator_up = faults.actuator_silent_at_s.is_none_or(|at| t < at);
            for frame in (0..protocol.daq_frames().len()).filter(|_| daq_up) {
                let readings: Vec<Reading> = protocol.daq_frames()[frame]
                    .channels
                    .iter()
                    .map(|&ch| {
                        let sensor = (0..4).find(|&i| channel(i) == ch).unwrap();
                        let role = config.sensors[sensor].role;
                        let i = SensorRole::ALL.iter().position(|r| *r == role).unwrap();
                        let step = if role == SensorRole::BodyAcceleration {
                            0.001
                        } else {
                            0.01
                        };
                        Reading {
                            channel: ch,
                            value: q(values[i], step),
                        }
                    })
                    .collect();
                let f = DaqSample {
                    frame,
                    sample_counter: counter,
                    readings,
                }
                .encode(&protocol)
                .unwrap();
                let _ = tx.send(&f).await;
            }
            counter = (counter + 1) % (1 << 24);
            let status = ActuatorStatus {
                measured_position_mm: position_mm,
                state,
                fault,
                alive_counter: status_alive.next(),
            };
            if actuator_up {
                let _ = tx.send(&status.encode(&protocol).unwrap()).await;
            }
            if n.is_multiple_of(100) {
                let up = [
                    (config.nodes.actuator, actuator_up),
                    (config.nodes.daq, daq_up),
                ];
                for node in up.iter().filter(|(_, up)| *up).map(|(n, _)| *n) {
                    let hb = Heartbeat {
                        node,
                        state: NodeState::Operational,
                    };
                    let _ = tx.send(&hb.encode(&protocol).unwrap()).await;
                }
                let ds = DaqStatus {
                    state: DaqState::Sampling,
                    dropped_samples: 0,
                };
                if daq_up {
                    let _ = tx.send(&ds.encode(&protocol).unwrap()).await;
                }
            }
            n += 1;
        }
    })
}

/// A fresh directory for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn step_spec() -> ExcitationSpec {
    toml::from_str("kind = \"step\"\nheight_m = 0.05\nrise_time_s = 0.1\n").unwrap()
}

pub fn road_spec() -> ExcitationSpec {
    toml::from_str(
        "kind = \"road\"\nclass = \"D\"\nspeed_mps = 3.0\nfade_in_s = 0.5\nfade_out_s = 0.5\n",
    )
    .unwrap()
}

/// A run of `spec` against the stand-in bench on a fresh virtual bus, under paused time.
pub struct Setup {
    pub vbus: VirtualBus,
    pub request: RunRequest,
    pub bench: tokio::task::JoinHandle<()>,
    pub rigd: Bus,
}

pub fn setup(dir: &Path, name: &str, spec: ExcitationSpec, faults: BenchFaults) -> Setup {
    let rig = Rig::load(Path::new(RIG)).unwrap();
    let params = SuspensionParams::load(Path::new(ORIGINAL)).unwrap();
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let bench_bus = vbus.connect("bench").unwrap();
    let rigd = vbus.connect("rigd").unwrap();
    let protocol = Arc::new(rig.protocol.clone());
    let bench = spawn_bench(bench_bus, protocol, &rig, &params, faults);
    let mut request = RunRequest::new(
        &rig,
        ORIGINAL,
        "original",
        name,
        spec,
        dir.join(format!("{name}.mcap")),
    );
    request.record_inline = true;
    request.wall_clock_origin = SystemTime::UNIX_EPOCH + Duration::from_secs(1_700_000_000);
    request.campaign = "test".into();
    Setup {
        vbus,
        request,
        bench,
        rigd,
    }
}

pub async fn run(s: Setup) -> Result<RunSummary, RunFailure> {
    // Let the bench run a while first, as a bench that is switched on before the run.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let result = execute(s.request, s.rigd, RunCancel::never()).await;
    s.bench.abort();
    result
}
