//! The bench's one task: the tick loop on `tokio::time`, the received frames, the model, and the
//! frames it sends, with the bus-level faults (frame loss, silent nodes) applied on the way out.

use std::sync::Arc;
use std::time::Duration;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rig_core::can::{Bus, BusError, BusEvent, BusSender, CanFrame};
use rig_core::config::RigConfig;
use rig_core::protocol::{
    ActuatorCmd, ActuatorStatus, AliveCounter, DaqState, DaqStatus, DecodeError, Decoded,
    FaultCode, Heartbeat, MessageKind, NodeState, OilTemperature, Protocol,
};
use tokio::sync::oneshot;
use tokio::time::Instant;

use super::actuator::ActuatorController;
use super::daq::Daq;
use super::faults::{FaultKind, FaultPlan, Node};
use super::report::BenchReport;
use super::trace::TraceWriter;
use super::{BenchError, BenchOptions, Session};
use crate::model::{ActuatorInput, QuarterCar, SuspensionParams};

/// What kind of frame the bench is about to send, for the counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outgoing {
    DaqSample,
    DaqStatus,
    OilTemperature,
    ActuatorStatus,
    Heartbeat(Node),
}

impl Outgoing {
    fn node(self) -> Node {
        match self {
            Outgoing::DaqSample | Outgoing::DaqStatus | Outgoing::OilTemperature => Node::Daq,
            Outgoing::ActuatorStatus => Node::Actuator,
            Outgoing::Heartbeat(node) => node,
        }
    }
}

/// What became of a frame the bench meant to send.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fate {
    Sent,
    /// An injected fault kept it off the bus: the node does not know.
    Withheld,
    /// The bus refused it: the node knows (counted in `DaqStatus.DroppedSamples`).
    Failed,
}

/// Where the bench's frames go: the bus when it runs, a list when it is replayed.
pub(super) trait Outbox {
    /// Puts one frame out at `t_s` on the bench clock.
    fn put(
        &mut self,
        t_s: f64,
        frame: &CanFrame,
    ) -> impl std::future::Future<Output = Result<(), BusError>>;
}

impl Outbox for BusSender {
    async fn put(&mut self, _t_s: f64, frame: &CanFrame) -> Result<(), BusError> {
        self.send(frame).await
    }
}

/// Everything the bench task owns.
pub(super) struct Bench {
    protocol: Arc<Protocol>,
    sample_rate_hz: f64,
    status_every: u64,
    heartbeat_every: u64,
    daq_status_every: u64,
    /// Ticks between two `DaqOilTemperature` frames; `None` when the rig has no oil sensor.
    oil_every: Option<u64>,
    node_ids: [(Node, u8); 2],
    home_mm: f64,
    actuator: ActuatorController,
    daq: Daq,
    car: QuarterCar,
    faults: FaultPlan,
    /// Frame-loss draws, on their own stream so that they do not shift the sensor noise.
    loss_rng: ChaCha8Rng,
    status_alive: AliveCounter,
    counter_modulus: u64,
    dropped_samples: u16,
    report: BenchReport,
}

/// A period as a whole number of ticks (at least one).
fn ticks(period_s: f64, rate_hz: f64) -> u64 {
    ((period_s * rate_hz).round() as u64).max(1)
}

fn rig_error(field: &'static str, value: impl ToString, reason: &str) -> BenchError {
    BenchError::Rig {
        field,
        value: value.to_string(),
        reason: reason.to_string(),
    }
}

impl Bench {
    pub(super) fn new(
        rig: &RigConfig,
        protocol: Arc<Protocol>,
        suspension: &SuspensionParams,
        options: BenchOptions,
    ) -> Result<Self, BenchError> {
        let timing = &rig.timing;
        let fs = timing.sample_rate_hz;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(rig_error("timing.sample_rate_hz", fs, "must be positive"));
        }
        let fc = timing.control_rate_hz;
        if !(fc.is_finite() && fc > 0.0 && fc <= fs) {
            return Err(rig_error(
                "timing.control_rate_hz",
                fc,
                "must be positive and at most the sample rate: the emulated actuator reports \
                 once per DAQ tick at most",
            ));
        }
        if rig.actuator.command_watchdog_ms == 0 {
            return Err(rig_error(
                "actuator.command_watchdog_ms",
                0,
                "must be positive",
            ));
        }
        let (k_s, k_r) = (
            suspension.tire.stiffness_n_per_m,
            rig.tire.stiffness_n_per_m,
        );
        if (k_s - k_r).abs() > 1e-9 * k_r.abs() {
            return Err(BenchError::TireMismatch {
                suspension_n_per_m: k_s,
                rig_n_per_m: k_r,
            });
        }
        let node_ids = [
            (Node::Actuator, rig.nodes.actuator),
            (Node::Daq, rig.nodes.daq),
        ];
        for (node, id) in node_ids {
            if !protocol.heartbeat_nodes().contains(&id) {
                return Err(BenchError::NoHeartbeat {
                    node: node.as_str(),
                    id,
                });
            }
        }
        options
            .servo
            .check()
            .map_err(|(field, reason)| BenchError::Servo { field, reason })?;
        options.faults.validate()?;

        let mut car = QuarterCar::new(suspension, options.form, QuarterCar::DEFAULT_MAX_STEP_S)?;
        car.reset_at_rest(0.0, ActuatorInput::default())?;
        // A strut still warm from earlier sessions, cooled for the time it stood since. The
        // masses start at the cold rest state either way: the warm strut settles in the preflight.
        if let Some(warm) = options.warm
            && car.thermal_model().is_some()
        {
            car.set_temperatures(warm.temperatures)?;
            car.stand(warm.stood_s)?;
        }
        let daq = Daq::new(
            rig,
            &protocol,
            options.noise,
            options.noise_seed,
            &car.sensors(),
        )?;
        check_fault_targets(&options.faults, &daq)?;

        let cmd_alive = ActuatorCmd::alive_counter(&protocol).modulus();
        let counter_bits = protocol
            .daq_frames()
            .iter()
            .filter_map(|f| protocol.message(&f.message)?.signal("SampleCounter"))
            .map(|s| s.size_bits)
            .min()
            .unwrap_or(32)
            .min(32);
        let mut loss_rng = ChaCha8Rng::seed_from_u64(options.noise_seed);
        loss_rng.set_stream(1);
        Ok(Self {
            sample_rate_hz: fs,
            status_every: ticks(1.0 / fc, fs),
            heartbeat_every: ticks(f64::from(timing.heartbeat_period_ms) * 1e-3, fs),
            daq_status_every: ticks(f64::from(timing.daq_status_period_ms) * 1e-3, fs),
            oil_every: rig
                .oil_temperature
                .as_ref()
                .map(|o| ticks(f64::from(o.period_ms) * 1e-3, fs)),
            node_ids,
            home_mm: rig.actuator.home_position_mm,
            actuator: ActuatorController::new(&rig.actuator, options.servo, cmd_alive),
            status_alive: ActuatorStatus::alive_counter(&protocol),
            protocol,
            daq,
            car,
            faults: options.faults,
            loss_rng,
            counter_modulus: 1u64 << counter_bits,
            dropped_samples: 0,
            report: BenchReport::default(),
        })
    }

    /// The tick loop, until `stop` fires (or its sender is dropped), the session's stop time has
    /// been ticked, or the bus fails for good. With a trace, every frame received is written to it
    /// with the tick that handled it.
    pub(super) async fn run(
        mut self,
        bus: Bus,
        mut stop: oneshot::Receiver<()>,
        session: Session,
    ) -> BenchReport {
        let Session {
            mut trace,
            stop_after_s,
        } = session;
        let (mut tx, mut rx) = bus.split();
        let start = Instant::now();
        let dt_s = 1.0 / self.sample_rate_hz;
        let mut n: u64 = 0;
        loop {
            let t_s = n as f64 * dt_s;
            let deadline = start + Duration::from_secs_f64(t_s);
            tokio::select! {
                biased;
                _ = &mut stop => break,
                _ = tokio::time::sleep_until(deadline) => {}
            }
            if let Err(e) = self.receive_all(&mut rx, start, n, t_s, trace.as_mut()) {
                self.report.bus_error = Some(e.to_string());
                break;
            }
            if let Err(e) = self.finish_tick(&mut tx, n, t_s).await {
                self.report.bus_error = Some(e.to_string());
                break;
            }
            n += 1;
            if stop_after_s.is_some_and(|end| t_s >= end) {
                break;
            }
        }
        if let Some(trace) = trace {
            self.report.trace_error = trace.finish(n).err();
        }
        self.into_report()
    }

    /// What the bench did, once it has stopped.
    pub(super) fn into_report(mut self) -> BenchReport {
        self.report.commands = self.actuator.counts().clone();
        self.report.faults = self.actuator.faults().to_vec();
        self.report.end_temperatures = self.car.temperatures();
        if let Some(e) = &self.report.bus_error {
            tracing::error!(error = %e, "emulated bench stopped: the bus failed");
        }
        self.report
    }

    /// The rest of tick `n` once its received frames are handled: the actuator and the model
    /// advance over the tick (from the second tick on), then the tick's frames go out. The live
    /// loop and the offline replay both run this, so a replay is the same bench.
    pub(super) async fn finish_tick(
        &mut self,
        out: &mut impl Outbox,
        n: u64,
        t_s: f64,
    ) -> Result<(), BusError> {
        if n > 0 {
            self.advance(t_s, 1.0 / self.sample_rate_hz);
        }
        self.send_tick(out, n, t_s).await?;
        self.report.elapsed_s = t_s;
        Ok(())
    }

    /// Handles every frame that has arrived.
    fn receive_all(
        &mut self,
        rx: &mut rig_core::can::BusReceiver,
        start: Instant,
        n: u64,
        tick_s: f64,
        mut trace: Option<&mut TraceWriter>,
    ) -> Result<(), BusError> {
        loop {
            match rx.try_recv() {
                Ok(Some(r)) => {
                    let BusEvent::Frame(frame) = r.event else {
                        continue;
                    };
                    // Frames queued before the bench started count as arriving at its start.
                    let t_s =
                        r.rx.saturating_duration_since(start)
                            .as_secs_f64()
                            .min(tick_s);
                    if let Some(trace) = trace.as_deref_mut() {
                        trace.frame(n, t_s, &frame);
                    }
                    self.on_frame(t_s, &frame);
                }
                Ok(None) => return Ok(()),
                Err(e) if e.needs_reopen() => return Err(e),
                Err(e) => {
                    tracing::warn!(error = %e, "emulated bench: receive failed");
                    return Ok(());
                }
            }
        }
    }

    /// One received frame, arrived at `t_s` on the bench clock.
    pub(super) fn on_frame(&mut self, t_s: f64, frame: &CanFrame) {
        let kind = self
            .protocol
            .message_index(frame.id(), frame.is_extended())
            .map(|i| self.protocol.message_kind(i));
        match kind {
            Some(MessageKind::ActuatorCmd) => {
                if self.commands_unheard(t_s) {
                    self.actuator.count_unheard();
                    return;
                }
                let decoded = match self.protocol.decode(frame) {
                    Ok(Decoded::ActuatorCmd(c)) => Ok(c),
                    // rig-core decodes the command identifier as a command; anything else is
                    // refused as malformed rather than trusted.
                    Ok(_) => Err(DecodeError::Untyped {
                        message: "ActuatorCmd".to_string(),
                    }),
                    Err(e) => Err(e),
                };
                self.actuator.receive(t_s, decoded);
            }
            Some(MessageKind::EStop) => self.actuator.estop(t_s),
            _ => self.report.frames.ignored_rx += 1,
        }
    }

    /// The tick rate, Hz.
    pub(super) fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    fn commands_unheard(&self, t_s: f64) -> bool {
        self.faults
            .active(t_s)
            .any(|k| matches!(k, FaultKind::WatchdogTrip))
    }

    /// Injected drive faults, the actuator's loop and the model over `(t_s - dt_s, t_s]`.
    fn advance(&mut self, t_s: f64, dt_s: f64) {
        let drive_faults: Vec<FaultCode> = self
            .faults
            .active(t_s)
            .filter_map(|k| match k {
                FaultKind::ActuatorFault { code } => Some(*code),
                _ => None,
            })
            .collect();
        for code in drive_faults {
            self.actuator
                .raise(t_s, code, "injected drive fault".to_string());
        }
        self.actuator.advance(t_s, dt_s);
        if self.report.model_error.is_some() {
            return;
        }
        let view = self.actuator.view();
        let w_m = (view.position_mm - self.home_mm) * 1e-3;
        if let Err(e) = self.car.step(dt_s, w_m, view.velocity_mps) {
            tracing::error!(error = %e, "emulated bench: the model failed; the bench holds");
            self.actuator.raise(
                t_s,
                FaultCode::Internal,
                format!("the emulated bench's model failed: {e}"),
            );
            self.report.model_error = Some(e.to_string());
        }
    }

    /// The frames of tick `n`.
    async fn send_tick(&mut self, tx: &mut impl Outbox, n: u64, t_s: f64) -> Result<(), BusError> {
        let counter = (n % self.counter_modulus) as u32;
        let truth = self
            .report
            .model_error
            .is_none()
            .then(|| self.car.sensors());
        let samples = self.daq.sample(counter, t_s, truth.as_ref(), &self.faults);
        self.report.samples += 1;
        let mut not_sent = false;
        for s in &samples {
            match s.encode(&self.protocol) {
                Ok(f) => {
                    not_sent |= self.send(tx, t_s, Outgoing::DaqSample, &f).await? == Fate::Failed
                }
                Err(e) => {
                    tracing::error!(error = %e, "emulated DAQ: cannot encode a sample");
                    not_sent = true;
                }
            }
        }
        if not_sent {
            self.dropped_samples = self.dropped_samples.wrapping_add(1);
        }

        if n.is_multiple_of(self.status_every) {
            let v = self.actuator.view();
            let status = ActuatorStatus {
                measured_position_mm: v.position_mm,
                state: v.state,
                fault: v.fault,
                alive_counter: self.status_alive.next(),
            };
            match status.encode(&self.protocol) {
                Ok(f) => {
                    self.send(tx, t_s, Outgoing::ActuatorStatus, &f).await?;
                }
                Err(e) => {
                    tracing::error!(error = %e, "emulated actuator: cannot encode its status")
                }
            }
        }

        if n.is_multiple_of(self.heartbeat_every) {
            let state = if n == 0 {
                NodeState::BootUp
            } else {
                NodeState::Operational
            };
            for (node, id) in self.node_ids {
                let f = Heartbeat { node: id, state }
                    .encode(&self.protocol)
                    .expect("heartbeat messages are checked at start");
                self.send(tx, t_s, Outgoing::Heartbeat(node), &f).await?;
            }
        }

        if n.is_multiple_of(self.daq_status_every) {
            let state = if self.report.model_error.is_some() {
                DaqState::Fault
            } else {
                DaqState::Sampling
            };
            let f = DaqStatus {
                state,
                dropped_samples: self.dropped_samples,
            }
            .encode(&self.protocol)
            .expect("DaqStatus encodes any state and count");
            self.send(tx, t_s, Outgoing::DaqStatus, &f).await?;
        }

        if self.oil_every.is_some_and(|every| n.is_multiple_of(every)) {
            // The model's oil temperature, quantised by the codec; invalid when the thermal model
            // is off (the isothermal strut has no temperature to read) or the model has failed.
            let reading = OilTemperature {
                temperature_c: self
                    .report
                    .model_error
                    .is_none()
                    .then(|| self.car.temperatures().map(|t| t.oil_c()))
                    .flatten(),
            };
            // Over the signal's range the DAQ flags the reading, as over-range.
            let f = reading.encode(&self.protocol).or_else(|_| {
                OilTemperature {
                    temperature_c: None,
                }
                .encode(&self.protocol)
            });
            match f {
                Ok(f) => {
                    self.send(tx, t_s, Outgoing::OilTemperature, &f).await?;
                }
                Err(e) => {
                    tracing::error!(error = %e, "emulated DAQ: cannot encode the oil temperature")
                }
            }
        }
        Ok(())
    }

    /// Sends one frame unless a fault withholds it; `Err` only when the bus is gone.
    async fn send(
        &mut self,
        tx: &mut impl Outbox,
        t_s: f64,
        kind: Outgoing,
        frame: &CanFrame,
    ) -> Result<Fate, BusError> {
        let node = kind.node();
        let mut silent = false;
        let mut loss = 0.0f64;
        for k in self.faults.active(t_s) {
            match *k {
                FaultKind::SilentNode { node: n } if n == node => silent = true,
                FaultKind::FrameLoss {
                    node: n,
                    probability,
                } if n == node => loss = loss.max(probability),
                _ => {}
            }
        }
        let counts = &mut self.report.frames;
        if silent {
            counts.silenced += 1;
            return Ok(Fate::Withheld);
        }
        if loss > 0.0 && self.loss_rng.random_bool(loss) {
            counts.lost_by_fault += 1;
            return Ok(Fate::Withheld);
        }
        match tx.put(t_s, frame).await {
            Ok(()) => {
                counts.sent += 1;
                match kind {
                    Outgoing::DaqSample => counts.daq_samples += 1,
                    Outgoing::DaqStatus => counts.daq_status += 1,
                    Outgoing::OilTemperature => counts.oil_temperature += 1,
                    Outgoing::ActuatorStatus => counts.actuator_status += 1,
                    Outgoing::Heartbeat(_) => counts.heartbeats += 1,
                }
                Ok(Fate::Sent)
            }
            Err(e) if e.needs_reopen() => Err(e),
            Err(e) => {
                counts.send_errors += 1;
                tracing::debug!(error = %e, "emulated bench: send failed");
                Ok(Fate::Failed)
            }
        }
    }
}

/// Every sensor fault must name a wired sensor, and an out-of-range value must be one its signal
/// can carry.
fn check_fault_targets(plan: &FaultPlan, daq: &Daq) -> Result<(), BenchError> {
    for (index, f) in plan.faults.iter().enumerate() {
        let (sensor, value) = match f.kind {
            FaultKind::FrozenSensor { sensor } | FaultKind::NanSensor { sensor } => (sensor, None),
            FaultKind::OutOfRange { sensor, value } => (sensor, Some(value)),
            _ => continue,
        };
        let error = |reason: String| {
            BenchError::Faults(super::FaultPlanError {
                index,
                what: f.kind.describe(),
                reason,
            })
        };
        let Some((lo, hi)) = daq.channel_range(sensor) else {
            return Err(error(format!(
                "no DAQ channel is wired to a {} sensor in this rig",
                sensor.as_str()
            )));
        };
        if let Some(v) = value
            && !(lo..=hi).contains(&v)
        {
            return Err(error(format!(
                "{v} is beyond what its DBC signal carries ({lo} to {hi}); a DAQ over its own \
                 range flags the channel invalid: use a NaN fault for that"
            )));
        }
    }
    Ok(())
}
