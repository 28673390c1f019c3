//! The wire protocol: the DBC file loaded at start, and encode/decode of every message it defines.
//!
//! - [`Protocol::load`] reads the DBC (parsed by `can-dbc`), resolves every signal's bit layout
//!   and the rig's typed messages by name, and fails with a clear [`ProtocolError`] when the DBC
//!   lacks something the code needs. Nothing about identifiers or layouts is hard-coded.
//! - Generic codec: [`Protocol::encode_signals`] and [`Protocol::decode_signals`] for any message
//!   by name, Intel and Motorola, signed, factor and offset, range-checked (never clamped).
//! - Typed messages: [`EStop`], [`ActuatorCmd`], [`ActuatorStatus`], [`DaqSample`],
//!   [`DaqStatus`], [`OilTemperature`] (when the DBC has it), [`Heartbeat`], each with `encode(&Protocol)`, and [`Protocol::decode`] into
//!   [`Decoded`].
//! - Integrity: the CRC-8 SAE J1850 frame checksum and alive counters ([`AliveCounter`],
//!   [`AliveMonitor`]).

mod codec;
mod dbc;
mod error;
mod integrity;
mod messages;
mod signal;

pub use codec::{DecodedSignals, Protocol};
pub use dbc::MessageDef;
pub use error::{DecodeError, EncodeError, ProtocolError};
pub use integrity::{AliveCheck, AliveCounter, AliveMonitor, crc8_sae_j1850, frame_checksum};
pub use messages::{
    ActuatorCmd, ActuatorMode, ActuatorState, ActuatorStatus, DaqChannel, DaqFrame, DaqSample,
    DaqState, DaqStatus, DbcEnum, Decoded, EStop, EStopReason, FaultCode, Heartbeat, MessageKind,
    NodeState, OilTemperature, Reading,
};
pub use signal::{ByteOrder, SignalDef};
