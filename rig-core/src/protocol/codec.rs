//! [`Protocol`]: the loaded DBC, and the generic encode and decode of any of its messages by
//! message and signal name. The rig's typed messages (in `messages`) are built on the same
//! primitives.

use std::collections::HashMap;
use std::path::Path;

use super::dbc::{DbcProblem, MessageDef, read_dbc};
use super::error::{DecodeError, EncodeError, ProtocolError};
use super::messages::{MessageKind, RigLayout};
use super::signal::{PayloadBuilder, PayloadView, RawError, SignalDef};
use crate::can::CanFrame;

/// The wire protocol: every message of the DBC with its layout resolved, and the rig's typed
/// messages resolved by name. Load it once at start and share it (it is immutable).
#[derive(Debug, Clone)]
pub struct Protocol {
    file: String,
    nodes: Vec<String>,
    comment: Option<String>,
    messages: Vec<MessageDef>,
    /// `(id, extended)` to index in `messages`.
    by_id: HashMap<(u32, bool), usize>,
    pub(crate) rig: RigLayout,
}

/// The signal values of one frame, decoded generically: `values[i]` is the physical value of
/// `message.signals[i]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedSignals<'p> {
    /// The message the frame was decoded as.
    pub message: &'p MessageDef,
    /// Physical values, one per signal of `message`, in the DBC's order.
    pub values: Vec<f64>,
}

impl DecodedSignals<'_> {
    /// The value of the signal of that name.
    pub fn get(&self, signal: &str) -> Option<f64> {
        self.message.signal_index(signal).map(|i| self.values[i])
    }

    /// `(signal, value)` pairs in the DBC's order.
    pub fn iter(&self) -> impl Iterator<Item = (&SignalDef, f64)> {
        self.message.signals.iter().zip(self.values.iter().copied())
    }
}

impl Protocol {
    /// Reads and resolves the DBC file at `path`.
    pub fn load(path: &Path) -> Result<Self, ProtocolError> {
        let max_bytes = crate::input_file::CONFIG_MAX_BYTES;
        let bytes =
            crate::input_file::read(path, max_bytes).map_err(|source| ProtocolError::Read {
                path: path.to_path_buf(),
                source,
            })?;
        let file = path.display().to_string();
        let text = String::from_utf8(bytes).map_err(|e| ProtocolError::Syntax {
            file: file.clone(),
            message: format!(
                "byte {}: the file is not UTF-8",
                e.utf8_error().valid_up_to()
            ),
        })?;
        Self::from_dbc_str(&file, &text)
    }

    /// Resolves DBC text; `file` names it in error messages.
    pub fn from_dbc_str(file: &str, text: &str) -> Result<Self, ProtocolError> {
        let content = read_dbc(text).map_err(|p| match p {
            DbcProblem::Syntax(message) => ProtocolError::Syntax {
                file: file.to_string(),
                message,
            },
            DbcProblem::Message { message, reason } => ProtocolError::Message {
                file: file.to_string(),
                message,
                reason,
            },
            DbcProblem::Signal {
                message,
                signal,
                reason,
            } => ProtocolError::Signal {
                file: file.to_string(),
                message,
                signal,
                reason,
            },
        })?;
        let by_id = content
            .messages
            .iter()
            .enumerate()
            .map(|(i, m)| ((m.id, m.extended), i))
            .collect();
        let rig = RigLayout::resolve(file, &content.messages)?;
        Ok(Self {
            file: file.to_string(),
            nodes: content.nodes,
            comment: content.comment,
            messages: content.messages,
            by_id,
            rig,
        })
    }

    /// The name the DBC was loaded under (its path).
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The node names of the DBC's `BU_` line.
    pub fn nodes(&self) -> &[String] {
        &self.nodes
    }

    /// The DBC's general comment (`CM_ "..."`), which defines the checksum.
    pub fn comment(&self) -> Option<&str> {
        self.comment.as_deref()
    }

    /// Every message, in the DBC's order.
    pub fn messages(&self) -> &[MessageDef] {
        &self.messages
    }

    /// The message of that name.
    pub fn message(&self, name: &str) -> Option<&MessageDef> {
        self.messages.iter().find(|m| m.name == name)
    }

    /// Index in [`Protocol::messages`] of the message with that identifier.
    pub fn message_index(&self, id: u32, extended: bool) -> Option<usize> {
        self.by_id.get(&(id, extended)).copied()
    }

    /// What the message at `index` of [`Protocol::messages`] is to the rig.
    pub fn message_kind(&self, index: usize) -> MessageKind {
        self.rig.kind(index)
    }

    /// Encodes a message from the physical values of all its signals, like cantools'
    /// `encode_message(..., strict=True)`: every signal given once, each inside its range, rounded
    /// to the nearest raw step (ties to even). Checksums are not computed here: a `Checksum`
    /// signal is encoded as given (the typed messages compute it).
    pub fn encode_signals(
        &self,
        message: &str,
        values: &[(&str, f64)],
    ) -> Result<CanFrame, EncodeError> {
        let msg = self
            .message(message)
            .ok_or_else(|| EncodeError::UnknownMessage {
                message: message.to_string(),
            })?;
        let mut given = vec![false; msg.signals.len()];
        let mut payload = PayloadBuilder::default();
        for &(name, value) in values {
            let i = msg
                .signal_index(name)
                .ok_or_else(|| EncodeError::UnknownSignal {
                    message: msg.name.clone(),
                    signal: name.to_string(),
                })?;
            if std::mem::replace(&mut given[i], true) {
                return Err(EncodeError::DuplicateSignal {
                    message: msg.name.clone(),
                    signal: name.to_string(),
                });
            }
            put_physical(msg, i, value, &mut payload)?;
        }
        if let Some(i) = given.iter().position(|g| !g) {
            return Err(EncodeError::MissingSignal {
                message: msg.name.clone(),
                signal: msg.signals[i].name.clone(),
            });
        }
        Ok(frame_of(msg, &payload.bytes()))
    }

    /// Decodes any frame of the DBC into the physical values of its signals (no checksum or
    /// value-table check: that is the typed [`Protocol::decode`]'s job).
    pub fn decode_signals(&self, frame: &CanFrame) -> Result<DecodedSignals<'_>, DecodeError> {
        let (_, msg) = self.frame_message(frame)?;
        let view = PayloadView::new(frame.data());
        let values = msg
            .signals
            .iter()
            .map(|s| s.physical(s.extract(&view)))
            .collect();
        Ok(DecodedSignals {
            message: msg,
            values,
        })
    }

    /// The message a frame belongs to, refusing an unknown identifier or a wrong length.
    pub(crate) fn frame_message(
        &self,
        frame: &CanFrame,
    ) -> Result<(usize, &MessageDef), DecodeError> {
        let index =
            self.message_index(frame.id(), frame.is_extended())
                .ok_or(DecodeError::UnknownId {
                    id: frame.id(),
                    extended: frame.is_extended(),
                })?;
        let msg = &self.messages[index];
        if frame.len() != msg.dlc {
            return Err(DecodeError::Length {
                message: msg.name.clone(),
                expected: msg.dlc,
                found: frame.len(),
            });
        }
        Ok((index, msg))
    }

    pub(crate) fn message_at(&self, index: usize) -> &MessageDef {
        &self.messages[index]
    }
}

/// Converts and writes one physical value, with the error naming message and signal.
pub(crate) fn put_physical(
    msg: &MessageDef,
    signal: usize,
    value: f64,
    payload: &mut PayloadBuilder,
) -> Result<(), EncodeError> {
    let sig = &msg.signals[signal];
    let raw = sig.raw(value).map_err(|e| match e {
        RawError::NotFinite => EncodeError::NotFinite {
            message: msg.name.clone(),
            signal: sig.name.clone(),
            value,
        },
        RawError::OutOfRange { min, max } => EncodeError::OutOfRange {
            message: msg.name.clone(),
            signal: sig.name.clone(),
            value,
            min,
            max,
        },
    })?;
    sig.insert(raw, payload);
    Ok(())
}

/// The frame for a message with these payload bytes (the first `dlc` of them).
pub(crate) fn frame_of(msg: &MessageDef, bytes: &[u8; 8]) -> CanFrame {
    // The loader guarantees a valid identifier and dlc <= 8, so this cannot fail.
    CanFrame::new(msg.id, msg.extended, &bytes[..msg.dlc])
        .expect("DBC message ids and lengths are checked at load")
}
