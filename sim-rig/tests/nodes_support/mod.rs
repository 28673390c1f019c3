//! Test support for the emulated bench: the rig and a suspension loaded from `rig-configs/`, the
//! bench spawned on a virtual bus, and a test-side controller (written here with rig-core's
//! protocol, independent of the bench's code) that sends commands at the control rate and
//! records every frame the bench sends, decoded, with its receive time.

#![allow(dead_code)]

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use rig_core::can::{Bus, CanFrame, VirtualBus, VirtualBusConfig};
use rig_core::config::{Rig, SensorRole};
use rig_core::protocol::{
    ActuatorCmd, ActuatorMode, ActuatorState, ActuatorStatus, AliveCounter, DaqSample, DaqStatus,
    Decoded, FaultCode, Heartbeat, Protocol,
};
use sim_rig::bench::{self, BenchHandle, BenchOptions, BenchReport};
use sim_rig::model::SuspensionParams;
use tokio::time::Instant;

pub const RIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../rig-configs/3wpg-3000.toml");
pub const ORIGINAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../rig-configs/suspensions/original.toml"
);

pub fn rig() -> Rig {
    Rig::load(Path::new(RIG)).expect("the shipped rig config loads")
}

pub fn original() -> SuspensionParams {
    SuspensionParams::load(Path::new(ORIGINAL)).expect("the shipped suspension loads")
}

/// A bench on a fresh virtual bus, and rigd's port on it.
pub struct Harness {
    pub vbus: VirtualBus,
    pub rig: Rig,
    pub protocol: Arc<Protocol>,
    pub bench: BenchHandle,
    pub rigd: Bus,
    /// When the bench started (its t = 0).
    pub t0: Instant,
}

pub fn start(options: BenchOptions) -> Harness {
    start_traced(options, None)
}

/// [`start`], with a fresh test-side controller and nothing observed yet: what a test drives.
pub fn started(options: BenchOptions) -> (Harness, Controller, Observed) {
    started_traced(options, None)
}

/// [`started`], the bench writing its input trace to `trace`.
pub fn started_traced(
    options: BenchOptions,
    trace: Option<bench::trace::TraceWriter>,
) -> (Harness, Controller, Observed) {
    let h = start_traced(options, trace);
    let ctl = Controller::new(h.protocol.clone());
    (h, ctl, Observed::default())
}

/// [`start`], the bench writing its input trace to `trace`.
pub fn start_traced(options: BenchOptions, trace: Option<bench::trace::TraceWriter>) -> Harness {
    let rig = rig();
    let protocol = Arc::new(rig.protocol.clone());
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let rigd = vbus.connect("rigd").unwrap();
    let port = vbus.connect("bench").unwrap();
    let t0 = Instant::now();
    let bench = bench::spawn_session(
        port,
        &rig.config,
        protocol.clone(),
        original(),
        options,
        bench::Session {
            trace,
            stop_after_s: None,
        },
    )
    .unwrap();
    Harness {
        vbus,
        rig,
        protocol,
        bench,
        rigd,
        t0,
    }
}

/// One command as the test's controller means it; `None` from the plan sends nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cmd {
    pub setpoint_mm: f64,
    pub enable: bool,
    pub fault_reset: bool,
    pub mode: ActuatorMode,
}

impl Cmd {
    pub fn enabled(setpoint_mm: f64) -> Self {
        Self {
            setpoint_mm,
            enable: true,
            fault_reset: false,
            mode: ActuatorMode::Position,
        }
    }

    pub fn disabled(setpoint_mm: f64) -> Self {
        Self {
            enable: false,
            ..Self::enabled(setpoint_mm)
        }
    }

    pub fn reset() -> Self {
        Self {
            fault_reset: true,
            ..Self::disabled(0.0)
        }
    }
}

/// What to put on the bus at one control tick.
pub enum Send {
    Nothing,
    Cmd(Cmd),
    /// A command with its checksum byte flipped.
    BadChecksum(Cmd),
    /// A command repeating the previous alive counter.
    StaleAlive(Cmd),
    /// Any frame, as is.
    Raw(CanFrame),
}

/// Every frame the bench sent, decoded, with the receive time in s since the bench started.
#[derive(Debug, Default)]
pub struct Observed {
    pub status: Vec<(f64, ActuatorStatus)>,
    pub samples: Vec<(f64, DaqSample)>,
    pub daq_status: Vec<(f64, DaqStatus)>,
    pub heartbeats: Vec<(f64, Heartbeat)>,
    /// Raw sample frames, for bit-level checks.
    pub sample_frames: Vec<(f64, CanFrame)>,
    /// Every frame, as received, in order.
    pub frames: Vec<CanFrame>,
    pub undecodable: usize,
    /// `DaqOilTemperature` readings, with their receive times.
    pub oil: Vec<(f64, rig_core::protocol::OilTemperature)>,
}

impl Observed {
    /// The last status at or before `t_s`.
    pub fn status_at(&self, t_s: f64) -> &ActuatorStatus {
        &self
            .status
            .iter()
            .rev()
            .find(|(t, _)| *t <= t_s + 1e-9)
            .expect("a status before that time")
            .1
    }

    /// When the actuator first reported a fault, and which; panics if it never did.
    pub fn fault(&self) -> (f64, FaultCode) {
        self.first(ActuatorState::Fault).expect("a fault")
    }

    /// Whether every status so far shows the rod at home.
    pub fn stayed_home(&self) -> bool {
        self.status
            .iter()
            .all(|(_, s)| s.measured_position_mm.abs() < 1e-9)
    }

    /// The first time the status shows `state`.
    pub fn first(&self, state: ActuatorState) -> Option<(f64, FaultCode)> {
        self.status
            .iter()
            .find(|(_, s)| s.state == state)
            .map(|(t, s)| (*t, s.fault))
    }

    /// The value of channel `channel` in each sample that carries it, with its counter.
    pub fn channel(&self, protocol: &Protocol, channel: usize) -> Vec<(f64, u32, Option<f64>)> {
        let frame = protocol.daq_channels()[channel].frame;
        self.samples
            .iter()
            .filter(|(_, s)| s.frame == frame)
            .map(|(t, s)| {
                let r = s.readings.iter().find(|r| r.channel == channel).unwrap();
                (*t, s.sample_counter, r.value)
            })
            .collect()
    }
}

/// The test's controller: an alive counter and the DBC.
pub struct Controller {
    pub protocol: Arc<Protocol>,
    alive: AliveCounter,
    last_alive: u8,
}

impl Controller {
    pub fn new(protocol: Arc<Protocol>) -> Self {
        Self {
            alive: ActuatorCmd::alive_counter(&protocol),
            protocol,
            last_alive: 0,
        }
    }

    pub fn frame(&mut self, send: &Send) -> Option<CanFrame> {
        let encode = |c: &Cmd, alive: u8, p: &Protocol| {
            ActuatorCmd {
                position_setpoint_mm: c.setpoint_mm,
                enable: c.enable,
                fault_reset: c.fault_reset,
                mode: c.mode,
                alive_counter: alive,
            }
            .encode(p)
            .unwrap()
        };
        match send {
            Send::Nothing => None,
            Send::Cmd(c) => {
                self.last_alive = self.alive.next();
                Some(encode(c, self.last_alive, &self.protocol))
            }
            Send::BadChecksum(c) => {
                self.last_alive = self.alive.next();
                let f = encode(c, self.last_alive, &self.protocol);
                let mut data = f.data().to_vec();
                // Checksum is byte 4 of ActuatorCmd (start bit 39, Motorola).
                data[4] ^= 0x5A;
                Some(CanFrame::new(f.id(), f.is_extended(), &data).unwrap())
            }
            Send::StaleAlive(c) => Some(encode(c, self.last_alive, &self.protocol)),
            Send::Raw(f) => Some(*f),
        }
    }
}

/// Runs the controller at 1 kHz from the bench's t = `from_s` to `to_s` (ticks at whole
/// milliseconds since the bench started), sending what `plan(t_s)` says, and records what the
/// bench sends meanwhile into `seen`.
pub async fn drive(
    h: &mut Harness,
    ctl: &mut Controller,
    seen: &mut Observed,
    from_s: f64,
    to_s: f64,
    mut plan: impl FnMut(f64) -> Send,
) {
    let first = (from_s * 1000.0).round() as u64;
    let last = (to_s * 1000.0).round() as u64;
    for k in first..last {
        let t_s = k as f64 * 1e-3;
        tokio::time::sleep_until(h.t0 + Duration::from_millis(k)).await;
        collect(h, seen);
        if let Some(f) = ctl.frame(&plan(t_s)) {
            h.rigd.send(&f).await.unwrap();
        }
    }
    tokio::time::sleep_until(h.t0 + Duration::from_millis(last)).await;
    // Let the bench's tick of this same instant run first, so its frames are seen.
    for _ in 0..4 {
        tokio::task::yield_now().await;
    }
    collect(h, seen);
}

/// [`drive`] sending the same command `cmd` at every tick.
pub async fn hold(
    h: &mut Harness,
    ctl: &mut Controller,
    seen: &mut Observed,
    from_s: f64,
    to_s: f64,
    cmd: Cmd,
) {
    drive(h, ctl, seen, from_s, to_s, |_| Send::Cmd(cmd)).await;
}

/// Decodes everything that has arrived for rigd.
pub fn collect(h: &mut Harness, seen: &mut Observed) {
    while let Some(r) = h.rigd.try_recv().unwrap() {
        let Some(f) = r.event.frame() else { continue };
        let t = r.rx.saturating_duration_since(h.t0).as_secs_f64();
        seen.frames.push(*f);
        match h.protocol.decode(f) {
            Ok(Decoded::ActuatorStatus(s)) => seen.status.push((t, s)),
            Ok(Decoded::DaqSample(s)) => {
                seen.samples.push((t, s));
                seen.sample_frames.push((t, *f));
            }
            Ok(Decoded::DaqStatus(s)) => seen.daq_status.push((t, s)),
            Ok(Decoded::Heartbeat(hb)) => seen.heartbeats.push((t, hb)),
            Ok(Decoded::OilTemperature(o)) => seen.oil.push((t, o)),
            Ok(_) | Err(_) => seen.undecodable += 1,
        }
    }
}

/// Enables the actuator at home: disabled commands for 50 ms, then enabled ones; returns when
/// the status shows Enabled (panics after 100 ms).
pub async fn enable(
    h: &mut Harness,
    ctl: &mut Controller,
    seen: &mut Observed,
    from_s: f64,
) -> f64 {
    let home = h.rig.config.actuator.home_position_mm;
    hold(h, ctl, seen, from_s, from_s + 0.05, Cmd::disabled(home)).await;
    hold(
        h,
        ctl,
        seen,
        from_s + 0.05,
        from_s + 0.06,
        Cmd::enabled(home),
    )
    .await;
    let (t, _) = seen
        .first(ActuatorState::Enabled)
        .expect("the actuator enables within 10 ms");
    assert!(
        t >= from_s + 0.05,
        "enabled at {t} s before the enable command"
    );
    from_s + 0.06
}

/// The bench started with the default options and the actuator enabled at home ([`enable`] from
/// t = 0): the harness, the controller, what was seen, and when the enable took, s.
pub async fn enabled_at_home() -> (Harness, Controller, Observed, f64) {
    let (mut h, mut ctl, mut seen) = started(BenchOptions::default());
    let t1 = enable(&mut h, &mut ctl, &mut seen, 0.0).await;
    (h, ctl, seen, t1)
}

/// The DAQ channel (index in the DAQ's frames) of the sensor of `role` in the rig config.
pub fn channel_of(h: &Harness, role: SensorRole) -> usize {
    let s = h
        .rig
        .config
        .sensors
        .iter()
        .find(|s| s.role == role)
        .unwrap();
    h.protocol.daq_channel(&s.message, &s.signal).unwrap()
}

pub async fn finish(h: Harness) -> BenchReport {
    h.bench.shutdown().await
}

/// The first fault the report lists says `words` in its detail.
#[track_caller]
pub fn assert_first_fault_says(report: &BenchReport, words: &str) {
    assert!(
        report.faults[0].detail.contains(words),
        "{:?}",
        report.faults
    );
}
