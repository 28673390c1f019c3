//! What can go wrong loading the DBC, encoding a message and decoding a frame.

use std::path::PathBuf;

/// The DBC could not be loaded, or it lacks what the rig's code needs. Every message starts with
/// the DBC's path.
#[derive(Debug, thiserror::Error)]
pub enum ProtocolError {
    #[error("{}: cannot read the DBC: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: DBC syntax error at {message}")]
    Syntax { file: String, message: String },
    #[error("{file}: message {message}: {reason}")]
    Message {
        file: String,
        message: String,
        reason: String,
    },
    #[error("{file}: message {message}, signal {signal}: {reason}")]
    Signal {
        file: String,
        message: String,
        signal: String,
        reason: String,
    },
    /// A message, signal or value name that the rig's typed messages rely on is absent or unusable.
    #[error("{file}: {what} is needed by rigd but {reason}")]
    Needed {
        file: String,
        what: String,
        reason: String,
    },
}

/// A message could not be encoded. Values are refused, never clamped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EncodeError {
    #[error("no message {message} in the DBC")]
    UnknownMessage { message: String },
    #[error("message {message} has no signal {signal}")]
    UnknownSignal { message: String, signal: String },
    #[error("message {message}: signal {signal} given twice")]
    DuplicateSignal { message: String, signal: String },
    #[error("message {message}: no value given for signal {signal}")]
    MissingSignal { message: String, signal: String },
    #[error("message {message}: signal {signal} = {value} is not a finite number")]
    NotFinite {
        message: String,
        signal: String,
        value: f64,
    },
    #[error("message {message}: signal {signal} = {value} is outside its range {min} to {max}")]
    OutOfRange {
        message: String,
        signal: String,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("message {message}: {reason}")]
    Readings { message: String, reason: String },
    #[error("no heartbeat message for node {node} (id {:#x}) in the DBC", 0x700 + u32::from(*node))]
    UnknownNode { node: u8 },
}

/// A frame could not be decoded. Callers on a live bus count these per variant; none is a panic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecodeError {
    #[error("no message with {} id {id:#x} in the DBC", if *extended { "extended" } else { "standard" })]
    UnknownId { id: u32, extended: bool },
    #[error("message {message}: {found} data bytes, the DBC says {expected}")]
    Length {
        message: String,
        expected: usize,
        found: usize,
    },
    #[error("message {message}: checksum {found:#04x}, computed {expected:#04x}")]
    Checksum {
        message: String,
        expected: u8,
        found: u8,
    },
    #[error(
        "message {message}: signal {signal} raw value {raw} has no meaning in the DBC's value table"
    )]
    UnknownValue {
        message: String,
        signal: String,
        raw: i64,
    },
    #[error("message {message} has no typed form in rigd; use Protocol::decode_signals")]
    Untyped { message: String },
}
