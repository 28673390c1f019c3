//! Reading a DBC file (parsed by the `can-dbc` crate) into the codec's message and signal
//! definitions, refusing what the codec cannot handle faithfully: CAN FD lengths, multiplexed or
//! floating-point signals, overlapping signals, duplicate identifiers or names. A message's
//! `GenMsgCycleTime` and `GenMsgSendType` attributes (the Vector convention, which cantools and
//! SavvyCAN read) become its [`MessageDef::cycle_time_ms`] and [`MessageDef::send_type`].

use std::collections::HashMap;

use can_dbc::{
    AttributeDefinition, AttributeValue, AttributeValueType, Dbc, MessageId, MultiplexIndicator,
    NumericValue, ValueType,
};

use super::signal::{ByteOrder, PayloadBuilder, SignalDef};

/// A message of the DBC.
#[derive(Debug, Clone, PartialEq)]
pub struct MessageDef {
    /// The message's name in the DBC (`ActuatorCmd`).
    pub name: String,
    /// The CAN identifier, without format flags.
    pub id: u32,
    /// True for a 29-bit identifier.
    pub extended: bool,
    /// Payload length in bytes (the DLC), 0 to 8.
    pub dlc: usize,
    /// The sending node, when the DBC names one.
    pub sender: Option<String>,
    /// The DBC's `CM_ BO_` comment, when it has one.
    pub comment: Option<String>,
    /// The period the message is sent at, ms: its `GenMsgCycleTime` attribute (or the attribute's
    /// default); `None` when it is 0 or not given, as cantools reads it.
    pub cycle_time_ms: Option<u32>,
    /// How the message is sent: its `GenMsgSendType` attribute (or the default), the enum's
    /// choice by name (`Cyclic`, `Spontaneous`); `None` when the DBC defines no such attribute.
    pub send_type: Option<String>,
    /// The message's signals, in the DBC's order.
    pub signals: Vec<SignalDef>,
}

impl MessageDef {
    /// The signal of that name.
    pub fn signal(&self, name: &str) -> Option<&SignalDef> {
        self.signals.iter().find(|s| s.name == name)
    }

    /// Position of the signal of that name in [`MessageDef::signals`].
    pub fn signal_index(&self, name: &str) -> Option<usize> {
        self.signals.iter().position(|s| s.name == name)
    }
}

/// The DBC's content the codec uses.
#[derive(Debug, Clone)]
pub(crate) struct DbcContent {
    pub nodes: Vec<String>,
    pub comment: Option<String>,
    pub messages: Vec<MessageDef>,
}

/// Why the DBC text could not become codec definitions. `Syntax` carries the parser's message;
/// the others name the message (and signal) at fault.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum DbcProblem {
    Syntax(String),
    Message {
        message: String,
        reason: String,
    },
    Signal {
        message: String,
        signal: String,
        reason: String,
    },
}

fn numeric(v: &NumericValue) -> f64 {
    match *v {
        NumericValue::Uint(u) => u as f64,
        NumericValue::Int(i) => i as f64,
        NumericValue::Double(d) => d,
    }
}

/// Parses DBC text and resolves every message and signal layout.
pub(crate) fn read_dbc(text: &str) -> Result<DbcContent, DbcProblem> {
    let dbc = Dbc::try_from(text).map_err(|e| DbcProblem::Syntax(syntax_message(&e)))?;
    let mut messages = Vec::with_capacity(dbc.messages.len());
    let mut seen_ids: HashMap<(u32, bool), String> = HashMap::new();
    for m in &dbc.messages {
        let msg_problem = |reason: String| DbcProblem::Message {
            message: m.name.clone(),
            reason,
        };
        let (id, extended) = match m.id {
            MessageId::Standard(id) => (u32::from(id), false),
            MessageId::Extended(id) => (id, true),
        };
        if !extended && id > 0x7FF {
            return Err(msg_problem(format!(
                "standard identifier {id:#x} is over 0x7FF"
            )));
        }
        if m.size > 8 {
            return Err(msg_problem(format!(
                "length {} bytes is over the classic CAN maximum of 8 (CAN FD is not supported)",
                m.size
            )));
        }
        if let Some(other) = seen_ids.insert((id, extended), m.name.clone()) {
            return Err(msg_problem(format!(
                "identifier {id:#x} is also used by {other}"
            )));
        }
        if messages.iter().any(|x: &MessageDef| x.name == m.name) {
            return Err(msg_problem("message name defined twice".into()));
        }
        let dlc = m.size as usize;
        let mut signals = Vec::with_capacity(m.signals.len());
        for s in &m.signals {
            let sig_problem = |reason: String| DbcProblem::Signal {
                message: m.name.clone(),
                signal: s.name.clone(),
                reason,
            };
            if s.multiplexer_indicator != MultiplexIndicator::Plain {
                return Err(sig_problem("multiplexed signals are not supported".into()));
            }
            if dbc.extended_value_type_for_signal(m.id, &s.name).is_some() {
                return Err(sig_problem(
                    "floating-point signals (SIG_VALTYPE_) are not supported".into(),
                ));
            }
            if signals.iter().any(|x: &SignalDef| x.name == s.name) {
                return Err(sig_problem(
                    "signal name defined twice in the message".into(),
                ));
            }
            let byte_order = match s.byte_order {
                can_dbc::ByteOrder::LittleEndian => ByteOrder::Intel,
                can_dbc::ByteOrder::BigEndian => ByteOrder::Motorola,
            };
            let (start_bit, size_bits) = match (u32::try_from(s.start_bit), u32::try_from(s.size)) {
                (Ok(a), Ok(b)) => (a, b),
                _ => return Err(sig_problem("start bit or size out of range".into())),
            };
            let mut def = SignalDef::new(
                s.name.clone(),
                start_bit,
                size_bits,
                byte_order,
                s.value_type == ValueType::Signed,
                s.factor,
                s.offset,
                dlc,
            )
            .map_err(sig_problem)?;
            let (min, max) = (numeric(&s.min), numeric(&s.max));
            if !(min == 0.0 && max == 0.0) {
                if min > max || min.is_nan() || max.is_nan() {
                    return Err(sig_problem(format!("range [{min}|{max}] is not ordered")));
                }
                def.min = Some(min);
                def.max = Some(max);
            }
            def.unit = s.unit.clone();
            def.comment = dbc.signal_comment(m.id, &s.name).map(str::to_string);
            if let Some(values) = dbc.value_descriptions_for_signal(m.id, &s.name) {
                def.value_names = values
                    .iter()
                    .map(|v| (v.id, v.description.clone()))
                    .collect();
            }
            signals.push(def);
        }
        check_no_overlap(&m.name, &signals)?;
        messages.push(MessageDef {
            name: m.name.clone(),
            id,
            extended,
            dlc,
            sender: m.transmitter.clone(),
            comment: dbc.message_comment(m.id).map(str::to_string),
            cycle_time_ms: cycle_time_ms(&dbc, m.id).map_err(msg_problem)?,
            send_type: send_type(&dbc, m.id).map_err(msg_problem)?,
            signals,
        });
    }
    let comment = dbc.comments.iter().find_map(|c| match c {
        can_dbc::Comment::Plain { comment } => Some(comment.clone()),
        _ => None,
    });
    Ok(DbcContent {
        nodes: dbc.nodes.iter().map(|n| n.0.clone()).collect(),
        comment,
        messages,
    })
}

/// The attribute named `name` of message `id`: its `BA_ ... BO_` value, else the `BA_DEF_DEF_`
/// default; `None` when the DBC gives neither.
fn message_attribute<'a>(dbc: &'a Dbc, id: MessageId, name: &str) -> Option<&'a AttributeValue> {
    dbc.attribute_values_message
        .iter()
        .find(|a| a.name == name && a.message_id == id)
        .map(|a| &a.value)
        .or_else(|| {
            dbc.attribute_defaults
                .iter()
                .find(|d| d.name == name)
                .map(|d| &d.value)
        })
}

/// `GenMsgCycleTime`, ms; 0 (the usual default) means "not cyclic".
fn cycle_time_ms(dbc: &Dbc, id: MessageId) -> Result<Option<u32>, String> {
    const NAME: &str = "GenMsgCycleTime";
    let ms = match message_attribute(dbc, id, NAME) {
        None => return Ok(None),
        Some(AttributeValue::Uint(u)) => u32::try_from(*u).ok(),
        Some(AttributeValue::Int(i)) => u32::try_from(*i).ok(),
        Some(AttributeValue::Double(d))
            if d.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(d) =>
        {
            Some(*d as u32)
        }
        Some(_) => None,
    };
    match ms {
        Some(ms) => Ok((ms > 0).then_some(ms)),
        None => Err(format!(
            "{NAME} is not a whole number of milliseconds from 0 to {}",
            u32::MAX
        )),
    }
}

/// `GenMsgSendType` by name: an enum attribute's value is the index of its choice.
fn send_type(dbc: &Dbc, id: MessageId) -> Result<Option<String>, String> {
    const NAME: &str = "GenMsgSendType";
    let choices = dbc.attribute_definitions.iter().find_map(|d| match d {
        AttributeDefinition::Message(n, AttributeValueType::Enum(choices)) if n == NAME => {
            Some(choices)
        }
        _ => None,
    });
    let Some(value) = message_attribute(dbc, id, NAME) else {
        return Ok(None);
    };
    let index = match value {
        AttributeValue::String(s) => return Ok(Some(s.clone())),
        AttributeValue::Uint(u) => usize::try_from(*u).ok(),
        AttributeValue::Int(i) => usize::try_from(*i).ok(),
        AttributeValue::Double(_) => None,
    };
    match (choices, index) {
        (Some(choices), Some(i)) if i < choices.len() => Ok(Some(choices[i].clone())),
        (Some(choices), _) => Err(format!(
            "{NAME} value {value:?} is not an index of its {} choices",
            choices.len()
        )),
        (None, _) => Err(format!(
            "{NAME} is given a number but no `BA_DEF_ BO_ \"{NAME}\" ENUM` defines its choices"
        )),
    }
}

/// Two signals sharing a bit would corrupt each other on encode.
fn check_no_overlap(message: &str, signals: &[SignalDef]) -> Result<(), DbcProblem> {
    let masks: Vec<[u8; 8]> = signals
        .iter()
        .map(|s| {
            let mut b = PayloadBuilder::default();
            s.insert(-1, &mut b); // all of the signal's bits set
            b.bytes()
        })
        .collect();
    for (i, a) in masks.iter().enumerate() {
        for (j, b) in masks.iter().enumerate().skip(i + 1) {
            if a.iter().zip(b).any(|(x, y)| x & y != 0) {
                return Err(DbcProblem::Signal {
                    message: message.to_string(),
                    signal: signals[j].name.clone(),
                    reason: format!("overlaps signal {}", signals[i].name),
                });
            }
        }
    }
    Ok(())
}

/// The parser's error on one line: pest reports ` --> line:col` and `= expected ...` on
/// separate lines of a drawing; keep those two facts.
fn syntax_message(e: &can_dbc::DbcError) -> String {
    let text = e.to_string();
    let location = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("--> "))
        .map(str::to_string);
    let detail = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("= "))
        .unwrap_or(text.lines().next().unwrap_or("parse error"))
        .to_string();
    match location {
        Some(loc) => format!("line {}: {detail}", loc.replace(':', ", column ")),
        None => detail,
    }
}
