//! Decoding a frame into its typed message ([`Protocol::decode`]), verifying its length, checksum
//! and value tables, and the DAQ channel lookups rigd's acquisition needs.

use super::super::codec::Protocol;
use super::super::dbc::MessageDef;
use super::super::error::DecodeError;
use super::super::integrity::frame_checksum;
use super::super::signal::PayloadView;
use super::layout::ValueMap;
use super::{
    ActuatorCmd, ActuatorStatus, DaqChannel, DaqFrame, DaqSample, DaqStatus, DbcEnum, Decoded,
    EStop, Heartbeat, MessageKind, OilTemperature, Reading,
};
use crate::can::CanFrame;

fn lookup<T: DbcEnum>(
    map: &ValueMap<T>,
    m: &MessageDef,
    signal: usize,
    raw: i64,
) -> Result<T, DecodeError> {
    map.value(raw).ok_or_else(|| DecodeError::UnknownValue {
        message: m.name.clone(),
        signal: m.signals[signal].name.clone(),
        raw,
    })
}

fn verify_checksum(m: &MessageDef, frame: &CanFrame, checksum: usize) -> Result<(), DecodeError> {
    let Some(byte) = m.signals[checksum].whole_byte_index() else {
        return Ok(());
    };
    let data = frame.data();
    let expected = frame_checksum(m.id, m.extended, data, byte);
    if data[byte] != expected {
        return Err(DecodeError::Checksum {
            message: m.name.clone(),
            expected,
            found: data[byte],
        });
    }
    Ok(())
}

impl Protocol {
    /// Decodes a frame into its typed message, verifying length, checksum and value tables.
    pub fn decode(&self, frame: &CanFrame) -> Result<Decoded, DecodeError> {
        let (index, m) = self.frame_message(frame)?;
        let v = PayloadView::new(frame.data());
        let raw = |sig: usize| m.signals[sig].extract(&v);
        let physical = |sig: usize| m.signals[sig].physical(raw(sig));
        let rig = &self.rig;
        Ok(match rig.kind(index) {
            MessageKind::EStop => {
                let l = &rig.estop;
                Decoded::EStop(EStop {
                    reason: lookup(&l.reasons, m, l.reason, raw(l.reason))?,
                    source_node: raw(l.source_node) as u8,
                })
            }
            MessageKind::ActuatorCmd => {
                let l = &rig.cmd;
                verify_checksum(m, frame, l.checksum)?;
                Decoded::ActuatorCmd(ActuatorCmd {
                    position_setpoint_mm: physical(l.position),
                    enable: raw(l.enable) != 0,
                    fault_reset: raw(l.fault_reset) != 0,
                    mode: lookup(&l.modes, m, l.mode, raw(l.mode))?,
                    alive_counter: raw(l.alive) as u8,
                })
            }
            MessageKind::ActuatorStatus => {
                let l = &rig.status;
                verify_checksum(m, frame, l.checksum)?;
                Decoded::ActuatorStatus(ActuatorStatus {
                    measured_position_mm: physical(l.position),
                    state: lookup(&l.states, m, l.state, raw(l.state))?,
                    fault: lookup(&l.faults, m, l.fault, raw(l.fault))?,
                    alive_counter: raw(l.alive) as u8,
                })
            }
            MessageKind::DaqSample { frame: f } => {
                let l = &rig.daq[f];
                let readings = rig.daq_frames[f]
                    .channels
                    .iter()
                    .zip(&l.slots)
                    .map(|(&channel, &(value_sig, valid_sig))| Reading {
                        channel,
                        value: (raw(valid_sig) != 0).then(|| physical(value_sig)),
                    })
                    .collect();
                Decoded::DaqSample(DaqSample {
                    frame: f,
                    sample_counter: raw(l.counter) as u32,
                    readings,
                })
            }
            MessageKind::DaqStatus => {
                let l = &rig.daq_status;
                Decoded::DaqStatus(DaqStatus {
                    state: lookup(&l.states, m, l.state, raw(l.state))?,
                    dropped_samples: raw(l.dropped) as u16,
                })
            }
            MessageKind::OilTemperature => {
                let Some(l) = &rig.oil else {
                    return Err(DecodeError::Untyped {
                        message: m.name.clone(),
                    });
                };
                Decoded::OilTemperature(OilTemperature {
                    temperature_c: (raw(l.valid) != 0).then(|| physical(l.value)),
                })
            }
            MessageKind::Heartbeat { node } => {
                let Some(l) = rig.heartbeats.iter().find(|h| h.node == node) else {
                    return Err(DecodeError::Untyped {
                        message: m.name.clone(),
                    });
                };
                Decoded::Heartbeat(Heartbeat {
                    node,
                    state: lookup(&l.states, m, l.state, raw(l.state))?,
                })
            }
            MessageKind::Other => {
                return Err(DecodeError::Untyped {
                    message: m.name.clone(),
                });
            }
        })
    }

    /// The DAQ sample frames, in the DBC's order.
    pub fn daq_frames(&self) -> &[DaqFrame] {
        &self.rig.daq_frames
    }

    /// Every sensor channel of every DAQ sample frame.
    pub fn daq_channels(&self) -> &[DaqChannel] {
        &self.rig.channels
    }

    /// The channel carried by that DAQ message and signal (what a rig config's sensor names).
    pub fn daq_channel(&self, message: &str, signal: &str) -> Option<usize> {
        self.rig
            .channels
            .iter()
            .position(|c| c.message == message && c.signal == signal)
    }

    /// Whether the DBC has the oil-temperature message (`DaqOilTemperature`), and its physical
    /// range in degC.
    pub fn oil_temperature_range_c(&self) -> Option<(f64, f64)> {
        let l = self.rig.oil.as_ref()?;
        Some(self.message_at(l.msg).signals[l.value].physical_range())
    }

    /// Node ids that have a heartbeat message in the DBC.
    pub fn heartbeat_nodes(&self) -> Vec<u8> {
        self.rig.heartbeats.iter().map(|h| h.node).collect()
    }

    /// The physical range of `ActuatorCmd.PositionSetpoint`, in mm.
    pub fn setpoint_range_mm(&self) -> (f64, f64) {
        let l = &self.rig.cmd;
        self.message_at(l.msg).signals[l.position].physical_range()
    }
}
