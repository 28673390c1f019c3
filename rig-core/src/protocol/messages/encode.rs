//! Encoding the typed messages into frames, through the layout resolved at load.

use super::super::codec::{Protocol, frame_of, put_physical};
use super::super::dbc::MessageDef;
use super::super::error::EncodeError;
use super::super::integrity::{AliveCounter, frame_checksum};
use super::super::signal::PayloadBuilder;
use super::{
    ActuatorCmd, ActuatorMode, ActuatorState, ActuatorStatus, DaqSample, DaqStatus, EStop,
    FaultCode, Heartbeat, OilTemperature,
};
use crate::can::CanFrame;

/// Builds a typed message's frame: signals written by `fill`, then the checksum byte, if any.
fn build(
    p: &Protocol,
    msg: usize,
    checksum: Option<usize>,
    fill: impl FnOnce(&MessageDef, &mut PayloadBuilder) -> Result<(), EncodeError>,
) -> Result<CanFrame, EncodeError> {
    let m = p.message_at(msg);
    let mut payload = PayloadBuilder::default();
    fill(m, &mut payload)?;
    let mut bytes = payload.bytes();
    if let Some(byte) = checksum.and_then(|c| m.signals[c].whole_byte_index()) {
        bytes[byte] = frame_checksum(m.id, m.extended, &bytes[..m.dlc], byte);
    }
    Ok(frame_of(m, &bytes))
}

/// A fresh alive counter as wide as signal `alive` of message `msg`.
fn alive_counter(p: &Protocol, msg: usize, alive: usize) -> AliveCounter {
    AliveCounter::new(p.message_at(msg).signals[alive].size_bits)
}

/// Writes a raw value known to fit (flags, value-table entries).
fn put_raw(m: &MessageDef, signal: usize, raw: i64, payload: &mut PayloadBuilder) {
    m.signals[signal].insert(raw, payload);
}

impl EStop {
    /// Encodes the frame; the reason goes out as the raw value the DBC's value table gives it.
    pub fn encode(&self, p: &Protocol) -> Result<CanFrame, EncodeError> {
        let l = &p.rig.estop;
        build(p, l.msg, None, |m, b| {
            put_raw(m, l.reason, l.reasons.raw(self.reason), b);
            put_physical(m, l.source_node, f64::from(self.source_node), b)
        })
    }
}

impl ActuatorCmd {
    /// Encodes the frame, with its CRC-8 checksum; a setpoint outside the DBC range is refused.
    pub fn encode(&self, p: &Protocol) -> Result<CanFrame, EncodeError> {
        let l = &p.rig.cmd;
        build(p, l.msg, Some(l.checksum), |m, b| {
            put_physical(m, l.position, self.position_setpoint_mm, b)?;
            put_raw(m, l.enable, i64::from(self.enable), b);
            put_raw(m, l.fault_reset, i64::from(self.fault_reset), b);
            put_raw(m, l.mode, l.modes.raw(self.mode), b);
            put_physical(m, l.alive, f64::from(self.alive_counter), b)
        })
    }

    /// A fresh alive counter sized to the DBC's `ActuatorCmd.AliveCounter`.
    pub fn alive_counter(p: &Protocol) -> AliveCounter {
        alive_counter(p, p.rig.cmd.msg, p.rig.cmd.alive)
    }
}

impl ActuatorStatus {
    /// Encodes the frame, with its CRC-8 checksum (as the emulated actuator sends it).
    pub fn encode(&self, p: &Protocol) -> Result<CanFrame, EncodeError> {
        let l = &p.rig.status;
        build(p, l.msg, Some(l.checksum), |m, b| {
            put_physical(m, l.position, self.measured_position_mm, b)?;
            put_raw(m, l.state, l.states.raw(self.state), b);
            put_raw(m, l.fault, l.faults.raw(self.fault), b);
            put_physical(m, l.alive, f64::from(self.alive_counter), b)
        })
    }

    /// A fresh alive counter sized to the DBC's `ActuatorStatus.AliveCounter`.
    pub fn alive_counter(p: &Protocol) -> AliveCounter {
        alive_counter(p, p.rig.status.msg, p.rig.status.alive)
    }
}

impl DaqSample {
    /// Encodes the frame; the readings must be exactly the frame's channels, each once.
    pub fn encode(&self, p: &Protocol) -> Result<CanFrame, EncodeError> {
        let (Some(l), Some(frame)) = (p.rig.daq.get(self.frame), p.rig.daq_frames.get(self.frame))
        else {
            return Err(EncodeError::Readings {
                message: "DaqSample*".to_string(),
                reason: format!("there is no DAQ frame {}", self.frame),
            });
        };
        let readings_error = |reason: String| EncodeError::Readings {
            message: frame.message.clone(),
            reason,
        };
        if self.readings.len() != frame.channels.len() {
            return Err(readings_error(format!(
                "{} readings given for its {} channels",
                self.readings.len(),
                frame.channels.len()
            )));
        }
        build(p, l.msg, None, |m, b| {
            put_physical(m, l.counter, f64::from(self.sample_counter), b)?;
            for (&channel, &(value_sig, valid_sig)) in frame.channels.iter().zip(&l.slots) {
                let mut matching = self.readings.iter().filter(|r| r.channel == channel);
                let (Some(reading), None) = (matching.next(), matching.next()) else {
                    return Err(readings_error(format!(
                        "channel {} needs exactly one reading",
                        p.rig.channels[channel].signal
                    )));
                };
                match reading.value {
                    Some(v) => {
                        put_physical(m, value_sig, v, b)?;
                        put_raw(m, valid_sig, 1, b);
                    }
                    None => put_raw(m, valid_sig, 0, b),
                }
            }
            Ok(())
        })
    }
}

impl DaqStatus {
    /// Encodes the frame; the state goes out as the raw value the DBC's value table gives it.
    pub fn encode(&self, p: &Protocol) -> Result<CanFrame, EncodeError> {
        let l = &p.rig.daq_status;
        build(p, l.msg, None, |m, b| {
            put_raw(m, l.state, l.states.raw(self.state), b);
            put_physical(m, l.dropped, f64::from(self.dropped_samples), b)
        })
    }
}

impl OilTemperature {
    /// Encodes the frame (`None` goes out with `OilTemperatureValid` 0); fails when the DBC has
    /// no `DaqOilTemperature` or the value is outside its signal's range.
    pub fn encode(&self, p: &Protocol) -> Result<CanFrame, EncodeError> {
        let Some(l) = &p.rig.oil else {
            return Err(EncodeError::Absent {
                message: super::layout::OIL_MESSAGE.to_string(),
            });
        };
        build(p, l.msg, None, |m, b| match self.temperature_c {
            Some(v) => {
                put_physical(m, l.value, v, b)?;
                put_raw(m, l.valid, 1, b);
                Ok(())
            }
            None => {
                put_raw(m, l.valid, 0, b);
                Ok(())
            }
        })
    }
}

impl Heartbeat {
    /// Encodes the node's heartbeat; fails when the DBC has no heartbeat message for the node.
    pub fn encode(&self, p: &Protocol) -> Result<CanFrame, EncodeError> {
        let l = p
            .rig
            .heartbeats
            .iter()
            .find(|h| h.node == self.node)
            .ok_or(EncodeError::UnknownNode { node: self.node })?;
        build(p, l.msg, None, |m, b| {
            put_raw(m, l.state, l.states.raw(self.state), b);
            Ok(())
        })
    }
}

impl Protocol {
    /// The raw value the DBC's value table gives `mode` (`ActuatorCmd.Mode`), as
    /// `/actuator/command` records it. Resolved at load, so every variant has one.
    pub fn mode_raw(&self, mode: ActuatorMode) -> i64 {
        self.rig.cmd.modes.raw(mode)
    }

    /// The raw value of `state` in `ActuatorStatus.State`, as `/actuator/status` records it.
    pub fn actuator_state_raw(&self, state: ActuatorState) -> i64 {
        self.rig.status.states.raw(state)
    }

    /// The raw value of `fault` in `ActuatorStatus.FaultCode`, as `/actuator/status` records it.
    pub fn fault_raw(&self, fault: FaultCode) -> i64 {
        self.rig.status.faults.raw(fault)
    }
}
