//! What the run receives: every frame and error frame is recorded on `/can/frames`, then decoded
//! and handed on: actuator status (alive counter checked) to the monitor and `/actuator/status`,
//! DAQ frames to the assembler and each sample it completes to the monitor and `/sensors`, DAQ
//! status and heartbeats to the monitor, the oil temperature to the monitor and `/oil_temperature`. What the bench last said is kept for the preflight.

use std::collections::HashMap;

use rig_core::can::{BusEvent, CanFrame, Received};
use rig_core::protocol::{ActuatorStatus, AliveCheck, DaqState, DecodeError, Decoded, NodeState};

use super::Engine;
use crate::acquire::Acquired;
use crate::record::{ActuatorStatusMsg, CanFrameMsg, Direction, OilTemperatureMsg, RecordItem};

/// What the bench last said: what the preflight judges.
#[derive(Default)]
pub(super) struct BenchState {
    /// The last valid actuator status and when it came.
    pub(super) latest_status: Option<(f64, ActuatorStatus)>,
    pub(super) latest_sample: Option<Acquired>,
    /// Node id to the time and state of its last heartbeat.
    pub(super) heartbeats: HashMap<u8, (f64, NodeState)>,
    pub(super) daq_state: Option<DaqState>,
    /// The run's first and last valid oil temperatures, degC: the journal's temperatures at the
    /// run's start (read in the preflight, before any motion) and end.
    pub(super) oil_first_last_c: Option<(f64, f64)>,
}

impl Engine<'_> {
    pub(super) fn on_received(&mut self, r: Received) {
        let t = self.clock.secs(r.rx);
        let at = self.clock.log_ns(t);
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
                    .record(RecordItem::Frame(at, CanFrameMsg::from_error(t, &e)));
                self.monitor.on_error_frame(t, &e, &mut self.trips.pending);
            }
        }
    }

    fn on_frame(&mut self, t: f64, f: &CanFrame) {
        match self.protocol.decode(f) {
            Ok(Decoded::ActuatorStatus(s)) => self.on_status(t, s),
            Ok(Decoded::DaqSample(d)) => {
                for sample in self.assembler.push(&d, t) {
                    self.on_sample(sample);
                }
            }
            Ok(Decoded::DaqStatus(s)) => {
                self.bench.daq_state = Some(s.state);
                self.monitor.on_daq_status(t, &s, &mut self.trips.pending);
            }
            // Recorded even on a bench whose config has no oil sensor: it is what the DAQ sent.
            Ok(Decoded::OilTemperature(o)) => {
                if let Some(c) = o.temperature_c.filter(|c| c.is_finite()) {
                    let first = self.bench.oil_first_last_c.map_or(c, |(first, _)| first);
                    self.bench.oil_first_last_c = Some((first, c));
                }
                self.sink.record(RecordItem::Oil(
                    self.clock.log_ns(t),
                    OilTemperatureMsg::new(t, o.temperature_c),
                ));
                self.monitor
                    .on_oil_temperature(t, o.temperature_c, &mut self.trips.pending);
            }
            Ok(Decoded::Heartbeat(h)) => {
                self.bench.heartbeats.insert(h.node, (t, h.state));
                self.monitor.on_heartbeat(t, h.node);
            }
            // Commands from another node: counted (two masters on one actuator is a setup error
            // the actuator's own checks will show).
            Ok(Decoded::ActuatorCmd(_)) | Ok(Decoded::EStop(_)) => self.counters.decode_errors += 1,
            Err(DecodeError::UnknownId { .. }) => self.counters.unknown_ids += 1,
            Err(_) => self.counters.decode_errors += 1,
        }
    }

    fn on_status(&mut self, t: f64, s: ActuatorStatus) {
        match self.link.status_alive.check(s.alive_counter) {
            AliveCheck::Stale => {
                self.counters.stale_status += 1;
                return;
            }
            AliveCheck::Fresh { lost } => self.counters.lost_status += u64::from(lost),
            AliveCheck::First => {}
        }
        self.bench.latest_status = Some((t, s));
        let record = ActuatorStatusMsg::of(self.protocol, t, &s);
        self.sink
            .record(RecordItem::Status(self.clock.log_ns(t), record));
        let setpoint_m = self.session.setpoint_mm() / 1000.0;
        self.monitor
            .on_status(t, &s, setpoint_m, &mut self.trips.pending);
    }

    /// One sample the assembler completed: checked, recorded, kept for the preview.
    pub(super) fn on_sample(&mut self, s: Acquired) {
        self.stale.update(&s);
        self.monitor
            .on_sample(&s, self.assembler.stats(), &mut self.trips.pending);
        self.sink.record(RecordItem::Sensor(
            self.clock.log_ns(s.sample.t_s),
            s.sample,
        ));
        self.bench.latest_sample = Some(s);
        self.samples.push(s.sample);
    }
}
