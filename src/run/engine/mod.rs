//! The run loop: one task, one `tokio::select!` over the cancel channel, the bus and the control
//! tick, in that order of priority (`biased`, so a run is deterministic under paused time).
//! Each branch hands what it got to the plain state machines (session, assembler, monitor) and
//! does what they return: send a command, record a message, act on a trip. No state is shared
//! with any other task.
//!
//! Trips found while handling one event are queued and acted on at the end of that event, in
//! order: a stop-run ramps home if the actuator is healthy, an e-stop (or a stop-run with an
//! unhealthy actuator) sends the EStop frame at once, and the session then disables.
//!
//! The loop's parts, one concern each:
//! - this file: the loop, the control tick (preflight, command, heartbeat, diagnostics,
//!   progress) and the end of the run;
//! - `receive`: frames from the bus to the assembler, the monitor and the recording;
//! - `transmit`: commands, heartbeats and the EStop frame to the bus, each recorded;
//! - `trips`: the trip queue and what each trip makes the actuator do;
//! - `clock`: the run time base and MCAP log times.

mod clock;
mod receive;
mod transmit;
mod trips;

use std::path::PathBuf;

use rig_core::can::{BusReceiver, BusSender};
use rig_core::config::{Action, RigConfig};
use rig_core::metrics::TireLoad;
use rig_core::protocol::{ActuatorCmd, ActuatorStatus, AliveCounter, AliveMonitor, Protocol};
use rig_core::sample::SensorSample;
use tokio::sync::watch;
use tokio::time::Instant;

use self::clock::RunClock;
use self::receive::BenchState;
use self::trips::TripQueue;
use super::request::{CancelRequest, RunCancel, RunCounters, RunProgress};
use super::sink::Sink;
use super::ticker::{TickSource, Ticker};
use crate::acquire::{AcquireStats, Assembler, ChannelMap, StaleTracker};
use crate::actuator::{ActuatorSession, RunPhase, TickStats};
use crate::record::{DiagnosticsMsg, EventKind, EventMsg, RecordItem, Severity};
use crate::safety::{
    PreflightProblem, PreflightView, SafetyMonitor, Trip, TripKind, disk, preflight,
};

/// `/diagnostics` period, s.
const DIAGNOSTICS_PERIOD_S: f64 = 1.0;

/// What the loop hands back.
pub struct LoopResult {
    /// The actuator session at the end, with its outcome.
    pub session: ActuatorSession,
    /// Every sample acquired, as recorded.
    pub samples: Vec<SensorSample>,
    /// The safety trips acted on, in order.
    pub trips: Vec<Trip>,
    /// What preflight refused the start for (empty when it passed).
    pub preflight: Vec<PreflightProblem>,
    /// Bus and loop figures.
    pub counters: RunCounters,
    /// What acquisition counted.
    pub acquisition: AcquireStats,
    /// Run time at the end of the loop, s on the run time base.
    pub duration_s: f64,
    /// The recorder sink, still open: the caller finishes the recording.
    pub sink: Sink,
    /// The first and last valid oil temperatures the DAQ sent, degC (`None`: none valid).
    pub oil_first_last_c: Option<(f64, f64)>,
}

/// When the periodic outputs of the tick last went out.
struct Cadence {
    ticks: TickStats,
    last_diagnostics_s: f64,
    last_heartbeat_s: Option<f64>,
    last_phase: Option<RunPhase>,
}

/// The bus side of the run: the sender, the command's alive counter and the status's monitor.
struct Link {
    tx: BusSender,
    alive: AliveCounter,
    status_alive: AliveMonitor,
    /// The sender's receive-drop count when the run started (drops before are not the run's).
    drops_at_start: u64,
}

/// One run's loop state.
pub struct Engine<'a> {
    rig: &'a RigConfig,
    protocol: &'a Protocol,
    map: ChannelMap,
    out_dir: PathBuf,
    clock: RunClock,
    tick_source: TickSource,
    session: ActuatorSession,
    assembler: Assembler,
    stale: StaleTracker,
    monitor: SafetyMonitor,
    bench: BenchState,
    samples: Vec<SensorSample>,
    trips: TripQueue,
    preflight: Vec<PreflightProblem>,
    counters: RunCounters,
    cadence: Cadence,
    link: Link,
    sink: Sink,
    progress: watch::Sender<RunProgress>,
}

/// Everything the loop needs, from `prepare`.
pub struct EngineParts<'a> {
    /// The rig config.
    pub rig: &'a RigConfig,
    /// The rig config's DBC.
    pub protocol: &'a Protocol,
    /// The sensors resolved in the DBC.
    pub map: ChannelMap,
    /// The actuator session, in preflight.
    pub session: ActuatorSession,
    /// The recording's folder: its free space is checked before the start.
    pub out_dir: PathBuf,
    /// Unix time of the run time base's origin, ns: MCAP log times are this plus the run time.
    pub origin_ns: u64,
    /// Where the loop records to.
    pub sink: Sink,
    /// The bus the loop sends on (its receiver is given to `run` itself).
    pub tx: BusSender,
    /// Where the loop publishes progress.
    pub progress: watch::Sender<RunProgress>,
    /// The control tick's clock.
    pub tick_source: TickSource,
    /// The fitted variant's tire load: the monitor warns when the tire leaves the ground.
    pub tire: TireLoad,
}

impl<'a> Engine<'a> {
    /// A loop whose run time base starts now.
    pub fn new(parts: EngineParts<'a>) -> Self {
        let rig = parts.rig;
        let rate = rig.timing.control_rate_hz;
        Self {
            rig,
            protocol: parts.protocol,
            monitor: SafetyMonitor::new(rig, &parts.map).with_lift_off(parts.tire),
            assembler: Assembler::new(parts.map.clone(), rig.timing.sample_rate_hz),
            map: parts.map,
            out_dir: parts.out_dir,
            clock: RunClock::starting_now(parts.origin_ns, rate),
            tick_source: parts.tick_source,
            session: parts.session,
            stale: StaleTracker::default(),
            bench: BenchState::default(),
            samples: Vec::new(),
            trips: TripQueue::default(),
            preflight: Vec::new(),
            counters: RunCounters::default(),
            cadence: Cadence {
                ticks: TickStats::new(rate),
                last_diagnostics_s: 0.0,
                last_heartbeat_s: None,
                last_phase: None,
            },
            link: Link {
                alive: ActuatorCmd::alive_counter(parts.protocol),
                status_alive: AliveMonitor::new(
                    ActuatorStatus::alive_counter(parts.protocol).modulus(),
                ),
                tx: parts.tx,
                drops_at_start: 0,
            },
            sink: parts.sink,
            progress: parts.progress,
        }
    }

    /// Runs until the session is done, then returns everything for the summary.
    pub async fn run(mut self, mut rx: BusReceiver, mut cancel: RunCancel) -> LoopResult {
        // What arrived before the run started is not the run's: the bus may have been connected
        // long before (a campaign's rest), with its receive queue overflowing meanwhile.
        while let Ok(Some(_)) = rx.try_recv() {
            self.counters.before_start += 1;
        }
        self.link.drops_at_start = self.link.tx.stats().drops_rx;
        let mut ticker = Ticker::new(self.tick_source, self.clock.t0(), self.clock.period());
        let mut rx_open = true;
        let mut cancel_open = true;
        self.event(
            0.0,
            EventKind::StateChange,
            Severity::Info,
            "run started",
            Some("preflight"),
        )
        .await;
        if cancel.current() == CancelRequest::StopNow {
            self.trips.operator_stop(0.0);
        }
        while !self.session.is_done() {
            tokio::select! {
                biased;
                open = cancel.changed(), if cancel_open => {
                    cancel_open = open;
                    if open && cancel.current() == CancelRequest::StopNow {
                        self.trips.operator_stop(self.clock.now_s());
                    }
                }
                // Frames before the tick: after a stall, the tick judges timeouts on what has
                // arrived, not on what was waiting in the queue.
                received = rx.recv(), if rx_open => match received {
                    Ok(r) => self.on_received(r),
                    Err(e) => {
                        rx_open = false;
                        self.trips.pending.push(Trip::new(
                            self.clock.now_s(),
                            TripKind::SendFailed,
                            Action::EStop,
                            format!("receiving from the bus failed: {e}"),
                        ));
                    }
                },
                scheduled = ticker.tick() => self.on_tick(scheduled).await,
            }
            self.process_trips(self.clock.now_s()).await;
        }
        self.finish(rx).await
    }

    async fn finish(mut self, mut rx: BusReceiver) -> LoopResult {
        let t = self.clock.now_s();
        // Frames already delivered belong to the run.
        while let Ok(Some(r)) = rx.try_recv() {
            self.on_received(r);
        }
        if let Some(s) = self.assembler.flush() {
            self.on_sample(s);
        }
        self.diagnostics(t);
        let outcome = self
            .session
            .outcome()
            .map(ToString::to_string)
            .unwrap_or_else(|| "no outcome".into());
        let confirmed = if self.session.disable_confirmed() {
            "the actuator confirmed it is disabled"
        } else {
            "the actuator never confirmed it is disabled"
        };
        self.event(
            t,
            EventKind::StateChange,
            Severity::Info,
            format!("run ended: {outcome}; {confirmed}"),
            Some("done"),
        )
        .await;
        let ticks = &self.cadence.ticks;
        self.counters.recorder_dropped = self.sink.dropped();
        self.counters.control_ticks = ticks.ticks;
        self.counters.late_ticks = ticks.late_ticks;
        self.counters.max_tick_jitter_us = ticks.max_jitter_us;
        self.counters.rx_dropped = self.link.tx.stats().drops_rx - self.link.drops_at_start;
        LoopResult {
            acquisition: self.assembler.stats(),
            session: self.session,
            samples: self.samples,
            trips: self.trips.acted,
            preflight: self.preflight,
            counters: self.counters,
            duration_s: t,
            sink: self.sink,
            oil_first_last_c: self.bench.oil_first_last_c,
        }
    }

    /// Records an event; events are never dropped.
    async fn event(
        &mut self,
        t: f64,
        kind: EventKind,
        severity: Severity,
        text: impl Into<String>,
        state: Option<&str>,
    ) {
        let mut msg = EventMsg::new(t, kind, severity, text);
        msg.state = state.map(str::to_string);
        let at = self.clock.log_ns(t);
        self.sink.record_reliably(RecordItem::Event(at, msg)).await;
    }

    async fn on_tick(&mut self, scheduled: Instant) {
        let t = self.clock.now_s();
        let deadline_s = self.clock.secs(scheduled);
        self.cadence.ticks.record(deadline_s, t);
        if self.session.preflight_due(t) {
            self.run_preflight(t).await;
        }
        self.monitor
            .on_tick(t, &self.stale, &mut self.trips.pending);
        // Act on trips before this tick's command, so it already is the safe one.
        self.process_trips(t).await;

        let status = self.bench.latest_status.as_ref().map(|(ts, s)| (*ts, s));
        if let Some(cmd) = self.session.tick(t, status) {
            let tick = self.clock.tick_of(deadline_s);
            self.send_command(t, tick, cmd).await;
            self.monitor.on_setpoint(t, cmd.setpoint_mm / 1000.0);
        }
        self.monitor.check_following(self.session.following());
        let phase = self.session.phase();
        if self.cadence.last_phase != Some(phase) {
            self.cadence.last_phase = Some(phase);
            self.event(
                t,
                EventKind::StateChange,
                Severity::Info,
                format!("phase {}", phase.as_str()),
                Some(phase.as_str()),
            )
            .await;
        }
        let heartbeat_period_s = f64::from(self.rig.timing.heartbeat_period_ms) / 1000.0;
        if self
            .cadence
            .last_heartbeat_s
            .is_none_or(|last| t - last >= heartbeat_period_s - 1e-9)
        {
            self.cadence.last_heartbeat_s = Some(t);
            self.send_heartbeat(t).await;
        }
        if t - self.cadence.last_diagnostics_s >= DIAGNOSTICS_PERIOD_S - 1e-9 {
            self.cadence.last_diagnostics_s = t;
            self.diagnostics(t);
        }
        self.progress.send_replace(RunProgress {
            phase: Some(phase),
            t_s: t,
            total_s: self.session.plan().times().disable_s,
            samples: self.assembler.stats().samples,
            trips: self.trips.acted.len(),
        });
    }

    async fn run_preflight(&mut self, t: f64) {
        let view = PreflightView {
            now_s: t,
            heartbeats: &self.bench.heartbeats,
            status: self.bench.latest_status,
            daq_state: self.bench.daq_state,
            sample: self.bench.latest_sample.as_ref(),
            free_disk_mb: disk::free_space_mb(&self.out_dir),
        };
        let problems = preflight(self.rig, &self.map, &view);
        if problems.is_empty() {
            self.session.preflight_passed();
            self.monitor.arm(t);
            self.event(
                t,
                EventKind::StateChange,
                Severity::Info,
                "preflight passed",
                None,
            )
            .await;
        } else {
            for p in &problems {
                self.event(
                    t,
                    EventKind::Error,
                    Severity::Error,
                    format!("preflight: {p}"),
                    None,
                )
                .await;
            }
            self.session.preflight_refused(t);
            self.preflight = problems;
        }
    }

    fn diagnostics(&mut self, t: f64) {
        let window = self.cadence.ticks.take_window();
        let stats = self.link.tx.stats();
        let msg = DiagnosticsMsg {
            t_s: t,
            window_s: DIAGNOSTICS_PERIOD_S,
            tick_jitter_mean_us: window.mean_us,
            tick_jitter_p99_us: window.p99_us,
            tick_jitter_max_us: window.max_us,
            late_ticks: self.cadence.ticks.late_ticks,
            bus_load_pct: 100.0 * stats.load,
            frames_rx: self.counters.frames_rx,
            frames_tx: self.counters.frames_tx,
            rx_dropped: stats.drops_rx - self.link.drops_at_start,
            sample_gaps: self.assembler.stats().gap_samples,
            error_frames: self.counters.error_frames,
            unknown_ids: self.counters.unknown_ids,
            recorder_dropped: self.sink.dropped(),
        };
        self.sink
            .record(RecordItem::Diagnostics(self.clock.log_ns(t), msg));
    }
}
