//! The rig's typed messages: `EStop`, `ActuatorCmd`, `ActuatorStatus`, the `DaqSample*` frames,
//! `DaqStatus` and the heartbeats, with their encode and the typed [`Protocol::decode`].
//!
//! Only names are fixed in code (message, signal and value-table names); identifiers, bit layouts,
//! scalings and raw enum values come from the DBC and are resolved once, at load, by
//! [`RigLayout::resolve`], which fails with a clear error when the DBC lacks something. DBC
//! conventions the code relies on:
//! - DAQ sample frames are the messages named `DaqSample*`; each has a `SampleCounter` and, for
//!   every sensor channel `X` it carries, a 1-bit `XValid` (0: the DAQ saw open wire or NaN).
//! - Heartbeats are the standard-id messages 0x701 to 0x77F (`0x700 + node`) with a `NodeState`.
//! - `ActuatorCmd` and `ActuatorStatus` carry an `AliveCounter` and a byte-aligned `Checksum`
//!   (see `integrity`); positions are in mm.

use std::fmt::Debug;

use super::codec::{Protocol, frame_of, put_physical};
use super::dbc::MessageDef;
use super::error::{DecodeError, EncodeError, ProtocolError};
use super::integrity::{AliveCounter, frame_checksum};
use super::signal::{PayloadBuilder, PayloadView};
use crate::can::CanFrame;

/// A DBC value table as a Rust enum: each variant has the name the DBC's `VAL_` gives it.
pub trait DbcEnum: Copy + Eq + Debug + 'static {
    /// Every variant and its DBC name.
    const NAMES: &'static [(Self, &'static str)];

    /// The DBC name of this variant.
    fn dbc_name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(v, _)| *v == self)
            .map_or("?", |(_, n)| n)
    }
}

macro_rules! dbc_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $dbc:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name { $($(#[$vmeta])* $variant),+ }
        impl DbcEnum for $name {
            const NAMES: &'static [(Self, &'static str)] = &[$((Self::$variant, $dbc)),+];
        }
    };
}

dbc_enum!(
    /// Why an emergency stop was sent (`EStop.Reason`).
    EStopReason {
        Unspecified = "Unspecified",
        Operator = "Operator",
        LimitDetector = "LimitDetector",
        SensorFault = "SensorFault",
        ActuatorFault = "ActuatorFault",
        CommunicationLoss = "CommunicationLoss",
        Software = "Software",
    }
);

dbc_enum!(
    /// What the actuator does with the setpoint (`ActuatorCmd.Mode`).
    ActuatorMode {
        /// Follow the position setpoint.
        Position = "Position",
        /// Hold the present position, ignoring the setpoint.
        Hold = "Hold",
        /// Move to the home position on its own.
        Home = "Home",
    }
);

dbc_enum!(
    /// The actuator controller's state (`ActuatorStatus.State`).
    ActuatorState {
        Disabled = "Disabled",
        Enabled = "Enabled",
        Fault = "Fault",
    }
);

dbc_enum!(
    /// The actuator's latched fault (`ActuatorStatus.FaultCode`).
    FaultCode {
        None = "None",
        CommandWatchdog = "CommandWatchdog",
        BadChecksum = "BadChecksum",
        StaleAliveCounter = "StaleAliveCounter",
        StrokeLimit = "StrokeLimit",
        VelocityLimit = "VelocityLimit",
        FollowingError = "FollowingError",
        HydraulicPressure = "HydraulicPressure",
        EStop = "EStop",
        Internal = "Internal",
    }
);

dbc_enum!(
    /// The DAQ's acquisition state (`DaqStatus.DaqState`).
    DaqState {
        Idle = "Idle",
        Sampling = "Sampling",
        Fault = "Fault",
    }
);

dbc_enum!(
    /// CANopen NMT state in a heartbeat (`NodeState`).
    NodeState {
        BootUp = "BootUp",
        Stopped = "Stopped",
        Operational = "Operational",
        PreOperational = "PreOperational",
    }
);

/// Emergency stop: the actuator drops to its safe state on receipt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EStop {
    pub reason: EStopReason,
    /// Node id of the sender.
    pub source_node: u8,
}

/// Command to the actuator, sent at the control rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorCmd {
    pub position_setpoint_mm: f64,
    pub enable: bool,
    /// A rising edge acknowledges a latched fault.
    pub fault_reset: bool,
    pub mode: ActuatorMode,
    /// From [`ActuatorCmd::alive_counter`]'s `next()`.
    pub alive_counter: u8,
}

/// Status from the actuator, sent at the control rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorStatus {
    pub measured_position_mm: f64,
    pub state: ActuatorState,
    pub fault: FaultCode,
    pub alive_counter: u8,
}

/// One sensor channel's value in a DAQ sample frame, in the channel's DBC unit
/// ([`DaqChannel::unit`]); `None` when the DAQ marked it invalid (open wire, over-range, NaN).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Index in [`Protocol::daq_channels`].
    pub channel: usize,
    pub value: Option<f64>,
}

/// One DAQ sample frame: the readings of the channels it carries, with the sample counter shared
/// by all frames of the same sample.
#[derive(Debug, Clone, PartialEq)]
pub struct DaqSample {
    /// Index in [`Protocol::daq_frames`].
    pub frame: usize,
    pub sample_counter: u32,
    /// One reading per channel of the frame, in the frame's channel order when decoded (any
    /// order when encoding).
    pub readings: Vec<Reading>,
}

/// DAQ status, sent at a low rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DaqStatus {
    pub state: DaqState,
    /// Samples the DAQ could not send since it started (wraps).
    pub dropped_samples: u16,
}

/// CANopen-style heartbeat of a node, on identifier `0x700 + node`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heartbeat {
    pub node: u8,
    pub state: NodeState,
}

/// A frame decoded into its typed message.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    EStop(EStop),
    ActuatorCmd(ActuatorCmd),
    ActuatorStatus(ActuatorStatus),
    DaqSample(DaqSample),
    DaqStatus(DaqStatus),
    Heartbeat(Heartbeat),
}

/// What a DBC message is to the rig.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageKind {
    EStop,
    ActuatorCmd,
    ActuatorStatus,
    /// A DAQ sample frame: index in [`Protocol::daq_frames`].
    DaqSample {
        frame: usize,
    },
    DaqStatus,
    Heartbeat {
        node: u8,
    },
    /// A message rigd has no typed form for (decode it with [`Protocol::decode_signals`]).
    Other,
}

/// A sensor channel carried by a DAQ sample frame.
#[derive(Debug, Clone, PartialEq)]
pub struct DaqChannel {
    /// The DAQ sample message and the value signal, as named in the DBC.
    pub message: String,
    pub signal: String,
    /// The value's unit in the DBC.
    pub unit: String,
    /// Index in [`Protocol::daq_frames`].
    pub frame: usize,
    /// Smallest and largest value the signal can carry.
    pub range: (f64, f64),
}

/// A DAQ sample frame and the channels it carries.
#[derive(Debug, Clone, PartialEq)]
pub struct DaqFrame {
    pub message: String,
    /// Indices in [`Protocol::daq_channels`], in the DBC's order.
    pub channels: Vec<usize>,
}

/// Raw values of a [`DbcEnum`]'s variants, resolved from a signal's value table.
#[derive(Debug, Clone)]
struct ValueMap<T> {
    raws: Vec<(T, i64)>,
}

impl<T: DbcEnum> ValueMap<T> {
    fn raw(&self, v: T) -> i64 {
        self.raws
            .iter()
            .find(|(x, _)| *x == v)
            .map_or(0, |(_, r)| *r)
    }

    fn value(&self, raw: i64) -> Option<T> {
        self.raws.iter().find(|(_, r)| *r == raw).map(|(v, _)| *v)
    }
}

#[derive(Debug, Clone)]
struct EStopLayout {
    msg: usize,
    reason: usize,
    source_node: usize,
    reasons: ValueMap<EStopReason>,
}

#[derive(Debug, Clone)]
struct CmdLayout {
    msg: usize,
    position: usize,
    enable: usize,
    fault_reset: usize,
    mode: usize,
    alive: usize,
    checksum: usize,
    modes: ValueMap<ActuatorMode>,
}

#[derive(Debug, Clone)]
struct StatusLayout {
    msg: usize,
    position: usize,
    state: usize,
    fault: usize,
    alive: usize,
    checksum: usize,
    states: ValueMap<ActuatorState>,
    faults: ValueMap<FaultCode>,
}

#[derive(Debug, Clone)]
struct DaqFrameLayout {
    msg: usize,
    counter: usize,
    /// Per channel of the frame: value signal and validity signal.
    slots: Vec<(usize, usize)>,
}

#[derive(Debug, Clone)]
struct DaqStatusLayout {
    msg: usize,
    state: usize,
    dropped: usize,
    states: ValueMap<DaqState>,
}

#[derive(Debug, Clone)]
struct HeartbeatLayout {
    msg: usize,
    node: u8,
    state: usize,
    states: ValueMap<NodeState>,
}

/// The typed messages' messages and signals, resolved in the DBC.
#[derive(Debug, Clone)]
pub(crate) struct RigLayout {
    kinds: Vec<MessageKind>,
    estop: EStopLayout,
    cmd: CmdLayout,
    status: StatusLayout,
    daq: Vec<DaqFrameLayout>,
    daq_frames: Vec<DaqFrame>,
    channels: Vec<DaqChannel>,
    daq_status: DaqStatusLayout,
    heartbeats: Vec<HeartbeatLayout>,
}

/// What a signal must be for the typed message that uses it.
#[derive(Clone, Copy)]
enum Want {
    /// A 1-bit unsigned flag.
    Flag,
    /// An unsigned integer of at most this many bits, factor 1, offset 0.
    Unsigned(u32),
    /// Any numeric signal in this unit.
    Number(&'static str),
    /// An 8-bit, byte-aligned checksum.
    ChecksumByte,
}

/// Looks names up in the DBC's messages, with errors saying what is missing.
struct Resolver<'a> {
    file: &'a str,
    messages: &'a [MessageDef],
}

impl Resolver<'_> {
    fn needed(&self, what: String, reason: impl Into<String>) -> ProtocolError {
        ProtocolError::Needed {
            file: self.file.to_string(),
            what,
            reason: reason.into(),
        }
    }

    fn message(&self, name: &str) -> Result<usize, ProtocolError> {
        self.messages
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| self.needed(format!("message {name}"), "the DBC has none"))
    }

    fn signal(&self, msg: usize, name: &str, want: Want) -> Result<usize, ProtocolError> {
        let m = &self.messages[msg];
        let what = || format!("signal {}.{name}", m.name);
        let i = m
            .signal_index(name)
            .ok_or_else(|| self.needed(what(), "the DBC has none"))?;
        let s = &m.signals[i];
        let integer = !s.signed && s.factor == 1.0 && s.offset == 0.0;
        let problem = match want {
            Want::Flag if !(integer && s.size_bits == 1) => {
                Some("it must be a 1-bit unsigned flag".to_string())
            }
            Want::Unsigned(bits) if !(integer && s.size_bits <= bits) => Some(format!(
                "it must be an unsigned integer (factor 1, offset 0) of at most {bits} bits"
            )),
            Want::Number(unit) if s.unit != unit => Some(format!(
                "its unit is \"{}\", the code expects \"{unit}\"",
                s.unit
            )),
            Want::ChecksumByte if !(integer && s.whole_byte_index().is_some()) => {
                Some("it must be one unsigned, byte-aligned byte".to_string())
            }
            _ => None,
        };
        match problem {
            Some(p) => Err(self.needed(what(), p)),
            None => Ok(i),
        }
    }

    fn values<T: DbcEnum>(&self, msg: usize, sig: usize) -> Result<ValueMap<T>, ProtocolError> {
        let m = &self.messages[msg];
        let s = &m.signals[sig];
        let (lo, hi) = s.raw_range();
        let mut raws = Vec::with_capacity(T::NAMES.len());
        for &(v, name) in T::NAMES {
            let what = || format!("value \"{name}\" of signal {}.{}", m.name, s.name);
            let raw = s
                .value_of_name(name)
                .ok_or_else(|| self.needed(what(), "the signal's VAL_ table has no such name"))?;
            if raw < lo || raw > hi {
                return Err(self.needed(
                    what(),
                    format!("its raw value {raw} does not fit the signal's bits"),
                ));
            }
            raws.push((v, raw));
        }
        Ok(ValueMap { raws })
    }
}

impl RigLayout {
    pub(crate) fn resolve(file: &str, messages: &[MessageDef]) -> Result<Self, ProtocolError> {
        let r = Resolver { file, messages };
        let mut kinds = vec![MessageKind::Other; messages.len()];

        let msg = r.message("EStop")?;
        kinds[msg] = MessageKind::EStop;
        let e = &messages[msg];
        // Lowest identifier wins arbitration: nothing may delay an emergency stop.
        if let Some(other) = messages
            .iter()
            .find(|m| m.name != e.name && (e.extended || m.id <= e.id))
        {
            return Err(r.needed(
                "message EStop".to_string(),
                format!(
                    "it must have the bus's highest priority, and {} (id {:#x}) outranks or ties it",
                    other.name, other.id
                ),
            ));
        }
        let reason = r.signal(msg, "Reason", Want::Unsigned(8))?;
        let estop = EStopLayout {
            msg,
            reason,
            source_node: r.signal(msg, "SourceNode", Want::Unsigned(8))?,
            reasons: r.values(msg, reason)?,
        };

        let msg = r.message("ActuatorCmd")?;
        kinds[msg] = MessageKind::ActuatorCmd;
        let mode = r.signal(msg, "Mode", Want::Unsigned(8))?;
        let cmd = CmdLayout {
            msg,
            position: r.signal(msg, "PositionSetpoint", Want::Number("mm"))?,
            enable: r.signal(msg, "Enable", Want::Flag)?,
            fault_reset: r.signal(msg, "FaultReset", Want::Flag)?,
            mode,
            alive: r.signal(msg, "AliveCounter", Want::Unsigned(8))?,
            checksum: r.signal(msg, "Checksum", Want::ChecksumByte)?,
            modes: r.values(msg, mode)?,
        };

        let msg = r.message("ActuatorStatus")?;
        kinds[msg] = MessageKind::ActuatorStatus;
        let state = r.signal(msg, "State", Want::Unsigned(8))?;
        let fault = r.signal(msg, "FaultCode", Want::Unsigned(8))?;
        let status = StatusLayout {
            msg,
            position: r.signal(msg, "MeasuredPosition", Want::Number("mm"))?,
            state,
            fault,
            alive: r.signal(msg, "AliveCounter", Want::Unsigned(8))?,
            checksum: r.signal(msg, "Checksum", Want::ChecksumByte)?,
            states: r.values(msg, state)?,
            faults: r.values(msg, fault)?,
        };

        let msg = r.message("DaqStatus")?;
        kinds[msg] = MessageKind::DaqStatus;
        let state = r.signal(msg, "DaqState", Want::Unsigned(8))?;
        let daq_status = DaqStatusLayout {
            msg,
            state,
            dropped: r.signal(msg, "DroppedSamples", Want::Unsigned(16))?,
            states: r.values(msg, state)?,
        };

        let (daq, daq_frames, channels) = resolve_daq_frames(&r, &mut kinds)?;

        let mut heartbeats = Vec::new();
        for (msg, m) in messages.iter().enumerate() {
            if !m.extended && (0x701..=0x77F).contains(&m.id) {
                let node = (m.id - 0x700) as u8;
                kinds[msg] = MessageKind::Heartbeat { node };
                let state = r.signal(msg, "NodeState", Want::Unsigned(8))?;
                heartbeats.push(HeartbeatLayout {
                    msg,
                    node,
                    state,
                    states: r.values(msg, state)?,
                });
            }
        }

        Ok(Self {
            kinds,
            estop,
            cmd,
            status,
            daq,
            daq_frames,
            channels,
            daq_status,
            heartbeats,
        })
    }

    pub(crate) fn kind(&self, index: usize) -> MessageKind {
        self.kinds.get(index).copied().unwrap_or(MessageKind::Other)
    }
}

type DaqLayouts = (Vec<DaqFrameLayout>, Vec<DaqFrame>, Vec<DaqChannel>);

fn resolve_daq_frames(
    r: &Resolver<'_>,
    kinds: &mut [MessageKind],
) -> Result<DaqLayouts, ProtocolError> {
    let mut layouts = Vec::new();
    let mut frames = Vec::new();
    let mut channels = Vec::new();
    for (msg, m) in r.messages.iter().enumerate() {
        if !m.name.starts_with("DaqSample") {
            continue;
        }
        let frame = frames.len();
        kinds[msg] = MessageKind::DaqSample { frame };
        let counter = r.signal(msg, "SampleCounter", Want::Unsigned(32))?;
        let mut slots = Vec::new();
        let mut frame_channels = Vec::new();
        for (i, s) in m.signals.iter().enumerate() {
            if i == counter {
                continue;
            }
            if let Some(value_name) = s.name.strip_suffix("Valid") {
                if m.signal_index(value_name).is_none() {
                    return Err(r.needed(
                        format!("signal {}.{value_name}", m.name),
                        format!(
                            "{} marks its validity, and the DBC has no such signal",
                            s.name
                        ),
                    ));
                }
                continue;
            }
            let valid = r.signal(msg, &format!("{}Valid", s.name), Want::Flag)?;
            slots.push((i, valid));
            frame_channels.push(channels.len());
            channels.push(DaqChannel {
                message: m.name.clone(),
                signal: s.name.clone(),
                unit: s.unit.clone(),
                frame,
                range: s.physical_range(),
            });
        }
        layouts.push(DaqFrameLayout {
            msg,
            counter,
            slots,
        });
        frames.push(DaqFrame {
            message: m.name.clone(),
            channels: frame_channels,
        });
    }
    if frames.is_empty() {
        return Err(r.needed("a DaqSample* message".to_string(), "the DBC has none"));
    }
    Ok((layouts, frames, channels))
}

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

/// Writes a raw value known to fit (flags, value-table entries).
fn put_raw(m: &MessageDef, signal: usize, raw: i64, payload: &mut PayloadBuilder) {
    m.signals[signal].insert(raw, payload);
}

impl EStop {
    pub fn encode(&self, p: &Protocol) -> Result<CanFrame, EncodeError> {
        let l = &p.rig.estop;
        build(p, l.msg, None, |m, b| {
            put_raw(m, l.reason, l.reasons.raw(self.reason), b);
            put_physical(m, l.source_node, f64::from(self.source_node), b)
        })
    }
}

impl ActuatorCmd {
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
        let l = &p.rig.cmd;
        AliveCounter::new(p.message_at(l.msg).signals[l.alive].size_bits)
    }
}

impl ActuatorStatus {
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
        let l = &p.rig.status;
        AliveCounter::new(p.message_at(l.msg).signals[l.alive].size_bits)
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
    pub fn encode(&self, p: &Protocol) -> Result<CanFrame, EncodeError> {
        let l = &p.rig.daq_status;
        build(p, l.msg, None, |m, b| {
            put_raw(m, l.state, l.states.raw(self.state), b);
            put_physical(m, l.dropped, f64::from(self.dropped_samples), b)
        })
    }
}

impl Heartbeat {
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
