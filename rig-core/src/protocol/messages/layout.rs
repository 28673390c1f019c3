//! Where the typed messages are in the DBC: each one's message and signals, checked for what the
//! code needs (flag, unsigned, unit, checksum byte) and its value tables resolved to raw values,
//! once, at load ([`RigLayout::resolve`]).

use super::super::dbc::MessageDef;
use super::super::error::ProtocolError;
use super::{
    ActuatorMode, ActuatorState, DaqChannel, DaqFrame, DaqState, DbcEnum, EStopReason, FaultCode,
    MessageKind, NodeState,
};

/// The oil-temperature message's name in the DBC; optional (a bench without the sensor).
pub(crate) const OIL_MESSAGE: &str = "DaqOilTemperature";

/// Raw values of a [`DbcEnum`]'s variants, resolved from a signal's value table.
#[derive(Debug, Clone)]
pub(super) struct ValueMap<T> {
    pub(super) raws: Vec<(T, i64)>,
}

impl<T: DbcEnum> ValueMap<T> {
    pub(super) fn raw(&self, v: T) -> i64 {
        self.raws
            .iter()
            .find(|(x, _)| *x == v)
            .map_or(0, |(_, r)| *r)
    }

    pub(super) fn value(&self, raw: i64) -> Option<T> {
        self.raws.iter().find(|(_, r)| *r == raw).map(|(v, _)| *v)
    }
}

#[derive(Debug, Clone)]
pub(super) struct EStopLayout {
    pub(super) msg: usize,
    pub(super) reason: usize,
    pub(super) source_node: usize,
    pub(super) reasons: ValueMap<EStopReason>,
}

#[derive(Debug, Clone)]
pub(super) struct CmdLayout {
    pub(super) msg: usize,
    pub(super) position: usize,
    pub(super) enable: usize,
    pub(super) fault_reset: usize,
    pub(super) mode: usize,
    pub(super) alive: usize,
    pub(super) checksum: usize,
    pub(super) modes: ValueMap<ActuatorMode>,
}

#[derive(Debug, Clone)]
pub(super) struct StatusLayout {
    pub(super) msg: usize,
    pub(super) position: usize,
    pub(super) state: usize,
    pub(super) fault: usize,
    pub(super) alive: usize,
    pub(super) checksum: usize,
    pub(super) states: ValueMap<ActuatorState>,
    pub(super) faults: ValueMap<FaultCode>,
}

#[derive(Debug, Clone)]
pub(super) struct DaqFrameLayout {
    pub(super) msg: usize,
    pub(super) counter: usize,
    /// Per channel of the frame: value signal and validity signal.
    pub(super) slots: Vec<(usize, usize)>,
}

#[derive(Debug, Clone)]
pub(super) struct DaqStatusLayout {
    pub(super) msg: usize,
    pub(super) state: usize,
    pub(super) dropped: usize,
    pub(super) states: ValueMap<DaqState>,
}

#[derive(Debug, Clone)]
pub(super) struct OilLayout {
    pub(super) msg: usize,
    pub(super) value: usize,
    pub(super) valid: usize,
}

#[derive(Debug, Clone)]
pub(super) struct HeartbeatLayout {
    pub(super) msg: usize,
    pub(super) node: u8,
    pub(super) state: usize,
    pub(super) states: ValueMap<NodeState>,
}

/// The typed messages' messages and signals, resolved in the DBC.
#[derive(Debug, Clone)]
pub(crate) struct RigLayout {
    pub(super) kinds: Vec<MessageKind>,
    pub(super) estop: EStopLayout,
    pub(super) cmd: CmdLayout,
    pub(super) status: StatusLayout,
    pub(super) daq: Vec<DaqFrameLayout>,
    pub(super) daq_frames: Vec<DaqFrame>,
    pub(super) channels: Vec<DaqChannel>,
    pub(super) daq_status: DaqStatusLayout,
    /// `None` when the DBC has no `DaqOilTemperature` (a bench without the oil sensor).
    pub(super) oil: Option<OilLayout>,
    pub(super) heartbeats: Vec<HeartbeatLayout>,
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
    pub(super) file: &'a str,
    pub(super) messages: &'a [MessageDef],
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

        let oil = match r.message(OIL_MESSAGE) {
            Ok(msg) => {
                kinds[msg] = MessageKind::OilTemperature;
                Some(OilLayout {
                    msg,
                    value: r.signal(msg, "OilTemperature", Want::Number("degC"))?,
                    valid: r.signal(msg, "OilTemperatureValid", Want::Flag)?,
                })
            }
            Err(_) => None,
        };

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
            oil,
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
