//! What can go wrong loading the DBC, encoding a message and decoding a frame.

use std::path::PathBuf;

/// The DBC could not be loaded, or it lacks what the rig's code needs. Every message starts with
/// the DBC's path.
#[derive(Debug, thiserror::Error)]
pub enum ProtocolError {
    /// The DBC file could not be read.
    #[error("{}: cannot read the DBC: {source}", path.display())]
    Read {
        /// The path as given.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The DBC is not UTF-8 or does not parse.
    #[error("{file}: DBC syntax error at {message}")]
    Syntax {
        /// The DBC's path as displayed.
        file: String,
        /// Where and what: the parser's message, or the byte where UTF-8 breaks.
        message: String,
    },
    /// A message definition is unusable (a standard id over 0x7FF, over 8 bytes, an id or name used
    /// twice).
    #[error("{file}: message {message}: {reason}")]
    Message {
        /// The DBC's path as displayed.
        file: String,
        /// The message's name in the DBC.
        message: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A signal definition is unusable (multiplexed, floating-point, overlapping another signal, an
    /// unordered range...).
    #[error("{file}: message {message}, signal {signal}: {reason}")]
    Signal {
        /// The DBC's path as displayed.
        file: String,
        /// The name of the message the signal is in.
        message: String,
        /// The signal's name in the DBC.
        signal: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A message, signal or value name that the rig's typed messages rely on is absent or unusable.
    #[error("{file}: {what} is needed by rigd but {reason}")]
    Needed {
        /// The DBC's path as displayed.
        file: String,
        /// What is needed: a message, `Message.Signal`, or a value name.
        what: String,
        /// Why it cannot be used (absent, wrong length, wrong type...).
        reason: String,
    },
}

/// A message could not be encoded. Values are refused, never clamped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EncodeError {
    /// No message of that name in the DBC.
    #[error("no message {message} in the DBC")]
    UnknownMessage {
        /// The name asked for.
        message: String,
    },
    /// The message has no signal of that name.
    #[error("message {message} has no signal {signal}")]
    UnknownSignal {
        /// The message's name.
        message: String,
        /// The signal name given.
        signal: String,
    },
    /// A value was given twice for one signal.
    #[error("message {message}: signal {signal} given twice")]
    DuplicateSignal {
        /// The message's name.
        message: String,
        /// The signal given twice.
        signal: String,
    },
    /// A signal of the message was given no value.
    #[error("message {message}: no value given for signal {signal}")]
    MissingSignal {
        /// The message's name.
        message: String,
        /// The signal left out.
        signal: String,
    },
    /// A signal value is NaN or infinite.
    #[error("message {message}: signal {signal} = {value} is not a finite number")]
    NotFinite {
        /// The message's name.
        message: String,
        /// The signal's name.
        signal: String,
        /// The value given.
        value: f64,
    },
    /// A signal value is outside the range the DBC gives the signal, in its physical unit; values
    /// are refused, not clamped.
    #[error("message {message}: signal {signal} = {value} is outside its range {min} to {max}")]
    OutOfRange {
        /// The message's name.
        message: String,
        /// The signal's name.
        signal: String,
        /// The value given, in the signal's unit.
        value: f64,
        /// The DBC's minimum, in the signal's unit.
        min: f64,
        /// The DBC's maximum, in the signal's unit.
        max: f64,
    },
    /// A DAQ sample's readings do not match the frame's channels (count, names, order, or no such frame).
    #[error("message {message}: {reason}")]
    Readings {
        /// The DAQ frame's message name (`DaqSample*` when the frame index is unknown).
        message: String,
        /// What does not match.
        reason: String,
    },
    /// An optional message (`DaqOilTemperature`) the DBC does not have.
    #[error("the DBC has no message {message}")]
    Absent {
        /// The message's name.
        message: String,
    },
    /// No heartbeat message for the node in the DBC.
    #[error("no heartbeat message for node {node} (id {:#x}) in the DBC", 0x700 + u32::from(*node))]
    UnknownNode {
        /// The node id, 1 to 127; its heartbeat id would be `0x700 + node`.
        node: u8,
    },
}

/// A frame could not be decoded. Callers on a live bus count these per variant; none is a panic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// No message of the frame's identifier in the DBC.
    #[error("no message with {} id {id:#x} in the DBC", if *extended { "extended" } else { "standard" })]
    UnknownId {
        /// The frame's identifier.
        id: u32,
        /// True for a 29-bit identifier.
        extended: bool,
    },
    /// The frame's length differs from the DBC's length for the message.
    #[error("message {message}: {found} data bytes, the DBC says {expected}")]
    Length {
        /// The message's name.
        message: String,
        /// The DBC's length in bytes.
        expected: usize,
        /// The frame's length in bytes.
        found: usize,
    },
    /// The frame's CRC-8 does not match its bytes (see [`frame_checksum`](crate::protocol::frame_checksum)).
    #[error("message {message}: checksum {found:#04x}, computed {expected:#04x}")]
    Checksum {
        /// The message's name.
        message: String,
        /// The checksum computed over the frame.
        expected: u8,
        /// The checksum byte the frame carries.
        found: u8,
    },
    /// An enumerated signal carries a raw value that its DBC value table does not name.
    #[error(
        "message {message}: signal {signal} raw value {raw} has no meaning in the DBC's value table"
    )]
    UnknownValue {
        /// The message's name.
        message: String,
        /// The signal's name.
        signal: String,
        /// The raw value received.
        raw: i64,
    },
    /// A known message with no typed form, e.g. one rigd neither sends nor reads.
    #[error("message {message} has no typed form in rigd; use Protocol::decode_signals")]
    Untyped {
        /// The message's name.
        message: String,
    },
}
