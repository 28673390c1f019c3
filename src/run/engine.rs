//! The run loop: one task, one `tokio::select!` over the cancel channel, the bus and the control
//! tick, in that order of priority (`biased`, so a run is deterministic under paused time).
//! Each branch hands what it got to the plain state machines (session, assembler, monitor) and
//! does what they return: send a command, record a message, act on a trip. No state is shared
//! with any other task.
//!
//! Trips found while handling one event are queued and acted on at the end of that event, in
//! order: a stop-run ramps home if the actuator is healthy, an e-stop (or a stop-run with an
//! unhealthy actuator) sends the EStop frame at once, and the session then disables.

use std::collections::{HashMap, VecDeque};
use std::path::PathBuf;
use std::time::Duration;

use rig_core::can::{BusEvent, BusReceiver, BusSender, CanFrame, ErrorFrame, Received};
use rig_core::config::{Action, RigConfig};
use rig_core::protocol::{
    ActuatorCmd, ActuatorMode, ActuatorStatus, AliveCheck, AliveCounter, AliveMonitor, DaqState,
    DbcEnum, DecodeError, Decoded, EStop, EStopReason, Heartbeat, NodeState, Protocol,
};
use tokio::sync::watch;
use tokio::time::Instant;

use super::request::{CancelRequest, RunCancel, RunCounters, RunProgress};
use super::sink::Sink;
use super::ticker::{TickSource, Ticker};
use crate::acquire::{Acquired, Assembler, ChannelMap, StaleTracker};
use crate::actuator::{ActuatorSession, Command, RunPhase, StopKind, TickStats};
use crate::record::{
    ActuatorCommandMsg, ActuatorStatusMsg, CanData, CanFrameMsg, DiagnosticsMsg, Direction,
    EventKind, EventMsg, RecordItem, SensorSample, Severity,
};
use crate::safety::{
    PreflightProblem, PreflightView, SafetyMonitor, Trip, TripKind, disk, preflight,
};

/// `/diagnostics` period, s.
const DIAGNOSTICS_PERIOD_S: f64 = 1.0;
/// A send that has not completed after this many control periods has failed (a full transmit
/// queue on a dead bus).
const SEND_TIMEOUT_PERIODS: u32 = 5;

/// The raw values of the enums recorded as numbers, from the DBC's value tables.
struct RawValues {
    modes: [(ActuatorMode, u8); 3],
    states: Vec<(rig_core::protocol::ActuatorState, u8)>,
    faults: Vec<(rig_core::protocol::FaultCode, u16)>,
}

fn raw_of(protocol: &Protocol, message: &str, signal: &str, name: &str) -> i64 {
    protocol
        .message(message)
        .and_then(|m| m.signal(signal))
        .and_then(|s| s.value_of_name(name))
        .unwrap_or(0)
}

impl RawValues {
    fn new(p: &Protocol) -> Self {
        use rig_core::protocol::{ActuatorState, FaultCode};
        let mode = |m: ActuatorMode| (m, raw_of(p, "ActuatorCmd", "Mode", m.dbc_name()) as u8);
        Self {
            modes: [
                mode(ActuatorMode::Position),
                mode(ActuatorMode::Hold),
                mode(ActuatorMode::Home),
            ],
            states: ActuatorState::NAMES
                .iter()
                .map(|(s, n)| (*s, raw_of(p, "ActuatorStatus", "State", n) as u8))
                .collect(),
            faults: FaultCode::NAMES
                .iter()
                .map(|(f, n)| (*f, raw_of(p, "ActuatorStatus", "FaultCode", n) as u16))
                .collect(),
        }
    }

    fn mode(&self, m: ActuatorMode) -> u8 {
        self.modes
            .iter()
            .find(|(x, _)| *x == m)
            .map_or(0, |(_, r)| *r)
    }

    fn state(&self, s: rig_core::protocol::ActuatorState) -> u8 {
        self.states
            .iter()
            .find(|(x, _)| *x == s)
            .map_or(0, |(_, r)| *r)
    }

    fn fault(&self, f: rig_core::protocol::FaultCode) -> u16 {
        self.faults
            .iter()
            .find(|(x, _)| *x == f)
            .map_or(0, |(_, r)| *r)
    }
}

/// The EStop reason code for a trip.
fn estop_reason(kind: TripKind) -> EStopReason {
    match kind {
        TripKind::Limit => EStopReason::LimitDetector,
        TripKind::SensorInvalid
        | TripKind::SensorOutOfRange
        | TripKind::SensorFrozen
        | TripKind::SensorTimeout
        | TripKind::SampleLoss
        | TripKind::DaqFault => EStopReason::SensorFault,
        TripKind::ActuatorFault | TripKind::FollowingError => EStopReason::ActuatorFault,
        TripKind::ActuatorStatusMissing
        | TripKind::HeartbeatMissing
        | TripKind::BusOff
        | TripKind::BusDegraded
        | TripKind::SendFailed => EStopReason::CommunicationLoss,
        TripKind::Operator => EStopReason::Operator,
    }
}

/// Trips after which the actuator can no longer be trusted with a ramp.
fn leaves_actuator_unhealthy(kind: TripKind) -> bool {
    matches!(
        kind,
        TripKind::ActuatorFault
            | TripKind::ActuatorStatusMissing
            | TripKind::FollowingError
            | TripKind::SendFailed
            | TripKind::BusOff
    )
}

/// What the loop hands back.
pub struct LoopResult {
    pub session: ActuatorSession,
    /// Every sample acquired, as recorded.
    pub samples: Vec<SensorSample>,
    pub trips: Vec<Trip>,
    pub preflight: Vec<PreflightProblem>,
    pub counters: RunCounters,
    pub acquisition: crate::acquire::AcquireStats,
    pub duration_s: f64,
    pub sink: Sink,
}

/// One run's loop state.
pub struct Engine<'a> {
    rig: &'a RigConfig,
    protocol: &'a Protocol,
    map: ChannelMap,
    out_dir: PathBuf,
    t0: Instant,
    tick_source: TickSource,
    origin_ns: u64,
    period: Duration,
    session: ActuatorSession,
    assembler: Assembler,
    stale: StaleTracker,
    monitor: SafetyMonitor,
    alive: AliveCounter,
    status_alive: AliveMonitor,
    raw: RawValues,
    latest_status: Option<(f64, ActuatorStatus)>,
    latest_sample: Option<Acquired>,
    heartbeats: HashMap<u8, (f64, NodeState)>,
    daq_state: Option<DaqState>,
    samples: Vec<SensorSample>,
    sample_buf: Vec<Acquired>,
    pending: VecDeque<Trip>,
    trip_buf: Vec<Trip>,
    trips: Vec<Trip>,
    preflight: Vec<PreflightProblem>,
    counters: RunCounters,
    ticks: TickStats,
    last_diagnostics_s: f64,
    last_heartbeat_s: Option<f64>,
    last_phase: Option<RunPhase>,
    actuator_unhealthy: bool,
    estop_sent: bool,
    drops_at_start: u64,
    sink: Sink,
    tx: BusSender,
    progress: watch::Sender<RunProgress>,
}

/// Everything the loop needs, from `prepare`.
pub struct EngineParts<'a> {
    pub rig: &'a RigConfig,
    pub protocol: &'a Protocol,
    pub map: ChannelMap,
    pub session: ActuatorSession,
    pub out_dir: PathBuf,
    pub origin_ns: u64,
    pub sink: Sink,
    pub tx: BusSender,
    pub progress: watch::Sender<RunProgress>,
    pub tick_source: TickSource,
}

impl<'a> Engine<'a> {
    /// A loop whose run time base starts now.
    pub fn new(parts: EngineParts<'a>) -> Self {
        let rig = parts.rig;
        let rate = rig.timing.control_rate_hz;
        Self {
            rig,
            protocol: parts.protocol,
            monitor: SafetyMonitor::new(rig, &parts.map),
            assembler: Assembler::new(parts.map.clone(), rig.timing.sample_rate_hz),
            map: parts.map,
            out_dir: parts.out_dir,
            t0: Instant::now(),
            origin_ns: parts.origin_ns,
            period: Duration::from_secs_f64(1.0 / rate),
            tick_source: parts.tick_source,
            session: parts.session,
            stale: StaleTracker::default(),
            alive: ActuatorCmd::alive_counter(parts.protocol),
            status_alive: AliveMonitor::new(
                ActuatorStatus::alive_counter(parts.protocol).modulus(),
            ),
            raw: RawValues::new(parts.protocol),
            latest_status: None,
            latest_sample: None,
            heartbeats: HashMap::new(),
            daq_state: None,
            samples: Vec::new(),
            sample_buf: Vec::new(),
            pending: VecDeque::new(),
            trip_buf: Vec::new(),
            trips: Vec::new(),
            preflight: Vec::new(),
            counters: RunCounters::default(),
            ticks: TickStats::new(rate),
            last_diagnostics_s: 0.0,
            last_heartbeat_s: None,
            last_phase: None,
            actuator_unhealthy: false,
            estop_sent: false,
            drops_at_start: 0,
            sink: parts.sink,
            tx: parts.tx,
            progress: parts.progress,
        }
    }

    fn secs(&self, t: Instant) -> f64 {
        t.saturating_duration_since(self.t0).as_secs_f64()
    }

    fn log_ns(&self, t_s: f64) -> u64 {
        self.origin_ns
            .saturating_add((t_s.max(0.0) * 1e9).round() as u64)
    }

    /// Runs until the session is done, then returns everything for the summary.
    pub async fn run(mut self, mut rx: BusReceiver, mut cancel: RunCancel) -> LoopResult {
        // What arrived before the run started is not the run's: the bus may have been connected
        // long before (a campaign's rest), with its receive queue overflowing meanwhile.
        while let Ok(Some(_)) = rx.try_recv() {
            self.counters.before_start += 1;
        }
        self.drops_at_start = self.tx.stats().drops_rx;
        let mut ticker = Ticker::new(self.tick_source, self.t0, self.period);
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
            self.operator_stop(0.0);
        }
        while !self.session.is_done() {
            tokio::select! {
                biased;
                open = cancel.changed(), if cancel_open => {
                    cancel_open = open;
                    if open && cancel.current() == CancelRequest::StopNow {
                        let t = self.secs(Instant::now());
                        self.operator_stop(t);
                    }
                }
                // Frames before the tick: after a stall, the tick judges timeouts on what has
                // arrived, not on what was waiting in the queue.
                received = rx.recv(), if rx_open => match received {
                    Ok(r) => self.on_received(r).await,
                    Err(e) => {
                        rx_open = false;
                        let t = self.secs(Instant::now());
                        self.pending.push_back(Trip::new(
                            t,
                            TripKind::SendFailed,
                            Action::EStop,
                            format!("receiving from the bus failed: {e}"),
                        ));
                    }
                },
                scheduled = ticker.tick() => self.on_tick(scheduled).await,
            }
            let t = self.secs(Instant::now());
            self.process_trips(t).await;
        }
        self.finish_loop(rx).await
    }

    async fn finish_loop(mut self, mut rx: BusReceiver) -> LoopResult {
        let t = self.secs(Instant::now());
        // Frames already delivered belong to the run.
        while let Ok(Some(r)) = rx.try_recv() {
            self.on_received(r).await;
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
        self.counters.recorder_dropped = self.sink.dropped();
        self.counters.control_ticks = self.ticks.ticks;
        self.counters.late_ticks = self.ticks.late_ticks;
        self.counters.max_tick_jitter_us = self.ticks.max_jitter_us;
        let stats = self.tx.stats();
        self.counters.rx_dropped = stats.drops_rx - self.drops_at_start;
        LoopResult {
            acquisition: self.assembler.stats(),
            session: self.session,
            samples: self.samples,
            trips: self.trips,
            preflight: self.preflight,
            counters: self.counters,
            duration_s: t,
            sink: self.sink,
        }
    }

    fn operator_stop(&mut self, t: f64) {
        self.pending.push_back(Trip::new(
            t,
            TripKind::Operator,
            Action::StopRun,
            "stop requested by the operator",
        ));
    }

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
        let at = self.log_ns(t);
        self.sink.record_reliably(RecordItem::Event(at, msg)).await;
    }

    async fn on_tick(&mut self, scheduled: Instant) {
        let t = self.secs(Instant::now());
        self.ticks.record(self.secs(scheduled), t);
        if self.session.preflight_due(t) {
            self.run_preflight(t).await;
        }
        let mut trips = std::mem::take(&mut self.trip_buf);
        self.monitor.on_tick(t, &self.stale, &mut trips);
        self.pending.extend(trips.drain(..));
        self.trip_buf = trips;
        // Act on trips before this tick's command, so it already is the safe one.
        self.process_trips(t).await;

        let status = self.latest_status.as_ref().map(|(ts, s)| (*ts, s));
        if let Some(cmd) = self.session.tick(t, status) {
            self.send_command(t, cmd).await;
            self.monitor.on_setpoint(t, cmd.setpoint_mm / 1000.0);
        }
        self.monitor.check_following(self.session.following());
        let phase = self.session.phase();
        if self.last_phase != Some(phase) {
            self.last_phase = Some(phase);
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
            .last_heartbeat_s
            .is_none_or(|last| t - last >= heartbeat_period_s - 1e-9)
        {
            self.last_heartbeat_s = Some(t);
            self.send_heartbeat(t).await;
        }
        if t - self.last_diagnostics_s >= DIAGNOSTICS_PERIOD_S - 1e-9 {
            self.last_diagnostics_s = t;
            self.diagnostics(t);
        }
        self.progress.send_replace(RunProgress {
            phase: Some(phase),
            t_s: t,
            total_s: self.session.plan().times().disable_s,
            samples: self.assembler.stats().samples,
            trips: self.trips.len(),
        });
    }

    async fn run_preflight(&mut self, t: f64) {
        let view = PreflightView {
            now_s: t,
            heartbeats: &self.heartbeats,
            status: self.latest_status,
            daq_state: self.daq_state,
            sample: self.latest_sample.as_ref(),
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

    async fn send_command(&mut self, t: f64, cmd: Command) {
        let msg = ActuatorCmd {
            position_setpoint_mm: cmd.setpoint_mm,
            enable: cmd.enable,
            fault_reset: false,
            mode: cmd.mode,
            alive_counter: self.alive.next(),
        };
        match msg.encode(self.protocol) {
            Ok(frame) => {
                if self.send_frame(t, &frame, "ActuatorCmd").await {
                    let record = ActuatorCommandMsg {
                        t_s: t,
                        setpoint_m: cmd.setpoint_mm / 1000.0,
                        enable: cmd.enable,
                        mode: self.raw.mode(cmd.mode),
                        alive: msg.alive_counter,
                    };
                    let at = self.log_ns(t);
                    self.sink.record(RecordItem::Command(at, record));
                }
            }
            Err(e) => self.pending.push_back(Trip::new(
                t,
                TripKind::SendFailed,
                Action::EStop,
                format!("the command cannot be encoded: {e}"),
            )),
        }
    }

    async fn send_heartbeat(&mut self, t: f64) {
        let hb = Heartbeat {
            node: self.rig.nodes.rigd,
            state: NodeState::Operational,
        };
        if let Ok(frame) = hb.encode(self.protocol) {
            self.send_frame(t, &frame, "the rigd heartbeat").await;
        }
    }

    /// Sends and records a frame; a failure is a trip. Returns whether it went out.
    async fn send_frame(&mut self, t: f64, frame: &CanFrame, what: &str) -> bool {
        let timeout = self.period * SEND_TIMEOUT_PERIODS;
        let result = tokio::time::timeout(timeout, self.tx.send(frame)).await;
        let mut trips = std::mem::take(&mut self.trip_buf);
        let sent = match result {
            Ok(Ok(())) => true,
            Ok(Err(e)) => {
                self.monitor.on_send_failure(t, what, &e, &mut trips);
                false
            }
            Err(_) => {
                trips.push(Trip::new(
                    t,
                    TripKind::SendFailed,
                    Action::EStop,
                    format!(
                        "sending {what} did not complete in {} ms: the transmit queue is stuck",
                        timeout.as_millis()
                    ),
                ));
                false
            }
        };
        self.pending.extend(trips.drain(..));
        self.trip_buf = trips;
        if sent {
            self.counters.frames_tx += 1;
            let at = self.log_ns(t);
            self.sink.record(RecordItem::Frame(
                at,
                CanFrameMsg::from_frame(t, frame, Direction::Tx),
            ));
        }
        sent
    }

    async fn on_received(&mut self, r: Received) {
        let t = self.secs(r.rx);
        let at = self.log_ns(t);
        match r.event {
            BusEvent::Frame(f) => {
                self.counters.frames_rx += 1;
                self.sink.record(RecordItem::Frame(
                    at,
                    CanFrameMsg::from_frame(t, &f, Direction::Rx),
                ));
                self.on_frame(t, &f);
            }
            BusEvent::Error(e) => {
                self.counters.error_frames += 1;
                self.sink
                    .record(RecordItem::Frame(at, error_frame_msg(t, &e)));
                let mut trips = std::mem::take(&mut self.trip_buf);
                self.monitor.on_error_frame(t, &e, &mut trips);
                self.pending.extend(trips.drain(..));
                self.trip_buf = trips;
            }
        }
    }

    fn on_frame(&mut self, t: f64, f: &CanFrame) {
        let mut trips = std::mem::take(&mut self.trip_buf);
        match self.protocol.decode(f) {
            Ok(Decoded::ActuatorStatus(s)) => match self.status_alive.check(s.alive_counter) {
                AliveCheck::Stale => self.counters.stale_status += 1,
                check => {
                    if let AliveCheck::Fresh { lost } = check {
                        self.counters.lost_status += u64::from(lost);
                    }
                    self.latest_status = Some((t, s));
                    let record = ActuatorStatusMsg {
                        t_s: t,
                        measured_m: s.measured_position_mm / 1000.0,
                        state: self.raw.state(s.state),
                        fault_code: self.raw.fault(s.fault),
                        alive: s.alive_counter,
                    };
                    self.sink.record(RecordItem::Status(self.log_ns(t), record));
                    let setpoint_m = self.session.setpoint_mm() / 1000.0;
                    self.monitor.on_status(t, &s, setpoint_m, &mut trips);
                }
            },
            Ok(Decoded::DaqSample(d)) => {
                let mut buf = std::mem::take(&mut self.sample_buf);
                self.assembler.push(&d, t, &mut buf);
                for s in buf.drain(..) {
                    self.on_sample_into(s, &mut trips);
                }
                self.sample_buf = buf;
            }
            Ok(Decoded::DaqStatus(s)) => {
                self.daq_state = Some(s.state);
                self.monitor.on_daq_status(t, &s, &mut trips);
            }
            Ok(Decoded::Heartbeat(h)) => {
                self.heartbeats.insert(h.node, (t, h.state));
                self.monitor.on_heartbeat(t, h.node);
            }
            // Commands from another node: counted (two masters on one actuator is a setup error
            // the actuator's own checks will show).
            Ok(Decoded::ActuatorCmd(_)) | Ok(Decoded::EStop(_)) => self.counters.decode_errors += 1,
            Err(DecodeError::UnknownId { .. }) => self.counters.unknown_ids += 1,
            Err(_) => self.counters.decode_errors += 1,
        }
        self.pending.extend(trips.drain(..));
        self.trip_buf = trips;
    }

    fn on_sample(&mut self, s: Acquired) {
        let mut trips = std::mem::take(&mut self.trip_buf);
        self.on_sample_into(s, &mut trips);
        self.pending.extend(trips.drain(..));
        self.trip_buf = trips;
    }

    fn on_sample_into(&mut self, s: Acquired, trips: &mut Vec<Trip>) {
        self.stale.update(&s);
        self.monitor.on_sample(&s, self.assembler.stats(), trips);
        self.sink
            .record(RecordItem::Sensor(self.log_ns(s.sample.t_s), s.sample));
        self.latest_sample = Some(s);
        self.samples.push(s.sample);
    }

    /// Acts on the queued trips, in order.
    async fn process_trips(&mut self, t: f64) {
        while let Some(trip) = self.pending.pop_front() {
            let severity = match trip.action {
                Action::Indicate => Severity::Warning,
                Action::StopRun => Severity::Error,
                Action::EStop => Severity::Critical,
            };
            let mut msg = EventMsg::new(trip.t_s, EventKind::Trip, severity, trip.text.clone());
            msg.channel = trip.channel.clone();
            msg.value = trip.value;
            msg.threshold = trip.threshold;
            msg.action = Some(trip.action_name().to_string());
            if trip.kind == TripKind::Operator {
                msg.kind = EventKind::Operator;
            }
            let at = self.log_ns(trip.t_s);
            self.sink.record_reliably(RecordItem::Event(at, msg)).await;
            if leaves_actuator_unhealthy(trip.kind) {
                self.actuator_unhealthy = true;
            }
            match trip.action {
                Action::Indicate => {}
                Action::StopRun if !self.actuator_unhealthy => {
                    self.session.stop(StopKind::StopRun, t, None);
                }
                Action::StopRun | Action::EStop => self.estop(t, estop_reason(trip.kind)).await,
            }
            self.trips.push(trip);
        }
    }

    async fn estop(&mut self, t: f64, reason: EStopReason) {
        if !self.estop_sent {
            self.estop_sent = true;
            let msg = EStop {
                reason,
                source_node: self.rig.nodes.rigd,
            };
            match msg.encode(self.protocol) {
                Ok(frame) => {
                    self.send_frame(t, &frame, "EStop").await;
                }
                Err(e) => self.pending.push_back(Trip::new(
                    t,
                    TripKind::SendFailed,
                    Action::EStop,
                    format!("the EStop frame cannot be encoded: {e}"),
                )),
            }
            self.event(
                t,
                EventKind::StateChange,
                Severity::Critical,
                format!("emergency stop sent ({})", reason.dbc_name()),
                Some("e-stop"),
            )
            .await;
        }
        let hold = self.latest_status.map(|(_, s)| s.measured_position_mm);
        self.session.stop(StopKind::EStop, t, hold);
    }

    fn diagnostics(&mut self, t: f64) {
        let f = self.ticks.take_window();
        let stats = self.tx.stats();
        let acq = self.assembler.stats();
        let msg = DiagnosticsMsg {
            t_s: t,
            window_s: DIAGNOSTICS_PERIOD_S,
            tick_jitter_mean_us: f.mean_us,
            tick_jitter_p99_us: f.p99_us,
            tick_jitter_max_us: f.max_us,
            late_ticks: self.ticks.late_ticks,
            bus_load_pct: 100.0 * stats.load,
            frames_rx: self.counters.frames_rx,
            frames_tx: self.counters.frames_tx,
            rx_dropped: stats.drops_rx - self.drops_at_start,
            sample_gaps: acq.gap_samples,
            error_frames: self.counters.error_frames,
            unknown_ids: self.counters.unknown_ids,
            recorder_dropped: self.sink.dropped(),
        };
        self.sink
            .record(RecordItem::Diagnostics(self.log_ns(t), msg));
    }
}

/// An error frame as `/can/frames` records it: the class bits as the id, the detail bytes.
fn error_frame_msg(t_s: f64, e: &ErrorFrame) -> CanFrameMsg {
    let data = CanData::from_slice(e.data()).unwrap_or_default();
    CanFrameMsg {
        t_s,
        id: e.class().bits(),
        extended: false,
        error: true,
        dlc: data.len() as u8,
        data,
        direction: Direction::Rx,
    }
}
