//! The worst-case CAN bus load a rig config implies: every message at the rate the config gives
//! it, every frame at its worst-case stuffed length ([`frame_bits_worst_case`]).
//!
//! Rates: `ActuatorCmd` and `ActuatorStatus` at the control rate, every DAQ sample frame at the
//! sample rate, `DaqStatus` every `daq_status_period_ms`, every heartbeat every
//! `heartbeat_period_ms`. `EStop` is an event and adds no steady load; so do messages rigd has no
//! typed form for (nobody sends them).

use super::rig::RigConfig;
use crate::can::frame_bits_worst_case;
use crate::protocol::{MessageKind, Protocol};

/// The most a config may load the bus: above it, arbitration delays for the lower-priority
/// frames grow quickly, and loading the config ([`super::Rig::load`]) refuses it.
pub const MAX_BUS_LOAD: f64 = 0.70;

/// One message's share of the bus.
#[derive(Debug, Clone, PartialEq)]
pub struct MessageLoad {
    /// Index in [`Protocol::messages`].
    pub message: usize,
    /// Frames per second; `None` for an event message.
    pub rate_hz: Option<f64>,
    /// Worst-case length of one frame on the wire, stuff bits and interframe space included.
    pub frame_bits: u32,
    /// Bits per second the message puts on the bus: `rate_hz` times `frame_bits`, 0 for an event.
    pub bits_per_s: f64,
}

/// The whole bus.
#[derive(Debug, Clone, PartialEq)]
pub struct BusLoad {
    /// The bus's bit rate in bit/s, from the rig config's `can.bitrate_bps`.
    pub bitrate_bps: u32,
    /// In the DBC's message order.
    pub messages: Vec<MessageLoad>,
    /// Sum of every message's `bits_per_s`.
    pub total_bits_per_s: f64,
}

impl BusLoad {
    /// Worst-case load as a fraction of the bitrate (0.5 is 50 %).
    pub fn fraction(&self) -> f64 {
        self.total_bits_per_s / f64::from(self.bitrate_bps.max(1))
    }

    /// True when the load is within [`MAX_BUS_LOAD`].
    pub fn is_acceptable(&self) -> bool {
        self.fraction() <= MAX_BUS_LOAD
    }
}

/// Rate at which the config has a message sent, `None` for events and unsent messages.
pub fn message_rate_hz(config: &RigConfig, kind: MessageKind) -> Option<f64> {
    let t = &config.timing;
    let per_ms = |ms: u32| (ms > 0).then(|| 1000.0 / f64::from(ms));
    match kind {
        MessageKind::ActuatorCmd | MessageKind::ActuatorStatus => Some(t.control_rate_hz),
        MessageKind::DaqSample { .. } => Some(t.sample_rate_hz),
        MessageKind::DaqStatus => per_ms(t.daq_status_period_ms),
        MessageKind::Heartbeat { .. } => per_ms(t.heartbeat_period_ms),
        // A bench without the oil sensor does not send its message.
        MessageKind::OilTemperature => config
            .oil_temperature
            .as_ref()
            .and_then(|o| per_ms(o.period_ms)),
        MessageKind::EStop | MessageKind::Other => None,
    }
}

/// The worst-case bus load of `config` with the messages of `protocol`.
pub fn bus_load(config: &RigConfig, protocol: &Protocol) -> BusLoad {
    let messages: Vec<MessageLoad> = protocol
        .messages()
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let rate_hz = message_rate_hz(config, protocol.message_kind(i));
            let frame_bits = frame_bits_worst_case(m.dlc, m.extended);
            MessageLoad {
                message: i,
                rate_hz,
                frame_bits,
                bits_per_s: rate_hz.unwrap_or(0.0) * f64::from(frame_bits),
            }
        })
        .collect();
    BusLoad {
        bitrate_bps: config.can.bitrate_bps,
        total_bits_per_s: messages.iter().map(|m| m.bits_per_s).sum(),
        messages,
    }
}
