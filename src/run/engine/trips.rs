//! The safety hand-off: trips queued while one event is handled, then acted on in order. A
//! stop-run ramps home while the actuator is healthy; an e-stop, or a stop-run once the actuator
//! cannot be trusted with a ramp, sends the EStop frame (once) and holds where the rod is.

use rig_core::config::Action;
use rig_core::protocol::{DbcEnum, EStop, EStopReason};

use super::Engine;
use crate::actuator::StopKind;
use crate::record::{EventKind, EventMsg, RecordItem, Severity};
use crate::safety::{Trip, TripKind};

/// Trips waiting to be acted on, and those acted on.
#[derive(Default)]
pub(super) struct TripQueue {
    /// Found while handling the current event; the monitor pushes here directly.
    pub(super) pending: Vec<Trip>,
    /// Acted on, in order: the run's trips.
    pub(super) acted: Vec<Trip>,
    /// A trip has left the actuator unable to follow a ramp.
    actuator_unhealthy: bool,
    estop_sent: bool,
}

impl TripQueue {
    /// The operator asked to stop now: a stop-run like any other.
    pub(super) fn operator_stop(&mut self, t: f64) {
        self.pending.push(Trip::new(
            t,
            TripKind::Operator,
            Action::StopRun,
            "stop requested by the operator",
        ));
    }
}

/// The EStop reason code for a trip.
fn estop_reason(kind: TripKind) -> EStopReason {
    match kind {
        TripKind::Limit | TripKind::TireLiftOff => EStopReason::LimitDetector,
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

impl Engine<'_> {
    /// Acts on the queued trips, in order (and on those that acting on them raises).
    pub(super) async fn process_trips(&mut self, t: f64) {
        while !self.trips.pending.is_empty() {
            for trip in std::mem::take(&mut self.trips.pending) {
                self.act_on(t, trip).await;
            }
        }
    }

    async fn act_on(&mut self, t: f64, trip: Trip) {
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
        let at = self.clock.log_ns(trip.t_s);
        self.sink.record_reliably(RecordItem::Event(at, msg)).await;
        if leaves_actuator_unhealthy(trip.kind) {
            self.trips.actuator_unhealthy = true;
        }
        match trip.action {
            Action::Indicate => {}
            Action::StopRun if !self.trips.actuator_unhealthy => {
                self.session.stop(StopKind::StopRun, t, None);
            }
            Action::StopRun | Action::EStop => self.estop(t, estop_reason(trip.kind)).await,
        }
        self.trips.acted.push(trip);
    }

    /// Sends the EStop frame (once per run) and holds the actuator where it is.
    async fn estop(&mut self, t: f64, reason: EStopReason) {
        if !self.trips.estop_sent {
            self.trips.estop_sent = true;
            let msg = EStop {
                reason,
                source_node: self.rig.nodes.rigd,
            };
            match msg.encode(self.protocol) {
                Ok(frame) => {
                    self.send_frame(t, &frame, "EStop").await;
                }
                Err(e) => self.trips.pending.push(Trip::new(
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
        let hold = self
            .bench
            .latest_status
            .map(|(_, s)| s.measured_position_mm);
        self.session.stop(StopKind::EStop, t, hold);
    }
}
