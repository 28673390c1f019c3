//! What the run sends: the actuator command of each tick, rigd's heartbeat and the EStop frame.
//! Every frame that goes out is recorded on `/can/frames` (and a command on `/actuator/command`);
//! a send that fails or does not complete is a trip.

use rig_core::can::CanFrame;
use rig_core::config::Action;
use rig_core::protocol::{ActuatorCmd, Heartbeat, NodeState};

use super::Engine;
use crate::actuator::Command;
use crate::record::{ActuatorCommandMsg, CanFrameMsg, Direction, RecordItem};
use crate::safety::{Trip, TripKind};

/// A send that has not completed after this many control periods has failed (a full transmit
/// queue on a dead bus).
const SEND_TIMEOUT_PERIODS: u32 = 5;

impl Engine<'_> {
    /// Sends the command of control tick `tick`, run at `t`.
    pub(super) async fn send_command(&mut self, t: f64, tick: u64, cmd: Command) {
        let msg = ActuatorCmd {
            position_setpoint_mm: cmd.setpoint_mm,
            enable: cmd.enable,
            fault_reset: false,
            mode: cmd.mode,
            alive_counter: self.link.alive.next(),
        };
        match msg.encode(self.protocol) {
            Ok(frame) => {
                if self.send_frame(t, &frame, "ActuatorCmd").await {
                    let record = ActuatorCommandMsg {
                        t_s: t,
                        setpoint_m: cmd.setpoint_mm / 1000.0,
                        enable: cmd.enable,
                        // The DBC's raw value, as on the wire; it fits the signal's bits.
                        mode: self.protocol.mode_raw(cmd.mode) as u8,
                        alive: msg.alive_counter,
                        tick: Some(tick),
                    };
                    let at = self.clock.log_ns(t);
                    self.sink.record(RecordItem::Command(at, record));
                }
            }
            Err(e) => self.trips.pending.push(Trip::new(
                t,
                TripKind::SendFailed,
                Action::EStop,
                format!("the command cannot be encoded: {e}"),
            )),
        }
    }

    pub(super) async fn send_heartbeat(&mut self, t: f64) {
        let hb = Heartbeat {
            node: self.rig.nodes.rigd,
            state: NodeState::Operational,
        };
        if let Ok(frame) = hb.encode(self.protocol) {
            self.send_frame(t, &frame, "the rigd heartbeat").await;
        }
    }

    /// Sends and records a frame; a failure is a trip. Returns whether it went out.
    pub(super) async fn send_frame(&mut self, t: f64, frame: &CanFrame, what: &str) -> bool {
        let timeout = self.clock.period() * SEND_TIMEOUT_PERIODS;
        match tokio::time::timeout(timeout, self.link.tx.send(frame)).await {
            Ok(Ok(())) => {
                self.counters.frames_tx += 1;
                let at = self.clock.log_ns(t);
                self.sink.record(RecordItem::Frame(
                    at,
                    CanFrameMsg::from_frame(t, frame, Direction::Tx),
                ));
                true
            }
            Ok(Err(e)) => {
                self.monitor
                    .on_send_failure(t, what, &e, &mut self.trips.pending);
                false
            }
            Err(_) => {
                self.trips.pending.push(Trip::new(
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
        }
    }
}
