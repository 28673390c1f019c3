//! The messages of a run recording: one plain serde type per MCAP channel, serialised as JSON,
//! and the JSON Schema (draft-07, which Foxglove reads) that describes each of them.
//!
//! Times inside messages are seconds on the run time base (`t_s`, zero at `RunInfo::t0_unix_ns`);
//! the MCAP `log_time` of each message is nanoseconds since the Unix epoch and is given by the
//! caller. Every numeric field is a flat number so that Foxglove can plot it as it is. JSON has no
//! NaN: a non-finite float is written as `null`, and reads back as NaN (plain `f64` fields) or as
//! `None` (sensor values, which also carry a validity flag).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The channels of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    /// `/can/frames`: every raw frame received or sent ([`CanFrameMsg`]).
    CanFrames,
    /// `/sensors`: the assembled DAQ samples in SI units ([`SensorSample`]).
    Sensors,
    /// `/actuator/command`: the setpoints sent ([`ActuatorCommandMsg`]).
    ActuatorCommand,
    /// `/actuator/status`: the servo controller's reports ([`ActuatorStatusMsg`]).
    ActuatorStatus,
    /// `/events`: state changes, trips, errors, operator actions ([`EventMsg`]).
    Events,
    /// `/diagnostics`: control-loop, bus and recorder health ([`DiagnosticsMsg`]).
    Diagnostics,
}

impl Topic {
    /// Every topic, in the order their channels are created in a file.
    pub const ALL: [Topic; 6] = [
        Topic::CanFrames,
        Topic::Sensors,
        Topic::ActuatorCommand,
        Topic::ActuatorStatus,
        Topic::Events,
        Topic::Diagnostics,
    ];

    /// The MCAP topic name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::CanFrames => "/can/frames",
            Topic::Sensors => "/sensors",
            Topic::ActuatorCommand => "/actuator/command",
            Topic::ActuatorStatus => "/actuator/status",
            Topic::Events => "/events",
            Topic::Diagnostics => "/diagnostics",
        }
    }

    /// The topic with this MCAP name, if it is one of ours.
    pub fn from_name(name: &str) -> Option<Topic> {
        Topic::ALL.into_iter().find(|t| t.name() == name)
    }

    /// Position in [`Topic::ALL`], for per-topic arrays.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The schema name recorded with the channel.
    pub fn schema_name(self) -> &'static str {
        match self {
            Topic::CanFrames => "rigd.CanFrame",
            Topic::Sensors => "rigd.SensorSample",
            Topic::ActuatorCommand => "rigd.ActuatorCommand",
            Topic::ActuatorStatus => "rigd.ActuatorStatus",
            Topic::Events => "rigd.Event",
            Topic::Diagnostics => "rigd.Diagnostics",
        }
    }

    /// The JSON Schema (draft-07) of the channel's messages.
    pub fn json_schema(self) -> &'static str {
        match self {
            Topic::CanFrames => CAN_FRAME_SCHEMA,
            Topic::Sensors => SENSOR_SAMPLE_SCHEMA,
            Topic::ActuatorCommand => ACTUATOR_COMMAND_SCHEMA,
            Topic::ActuatorStatus => ACTUATOR_STATUS_SCHEMA,
            Topic::Events => EVENT_SCHEMA,
            Topic::Diagnostics => DIAGNOSTICS_SCHEMA,
        }
    }
}

/// A message type that has its own channel.
pub trait RecordMessage: Serialize + for<'de> Deserialize<'de> {
    /// The channel messages of this type are written to.
    const TOPIC: Topic;
}

/// Direction of a raw frame, seen from rigd.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Received by rigd.
    Rx,
    /// Sent by rigd.
    Tx,
}

/// Up to 8 data bytes of a classic CAN frame; serialised as an uppercase hex string
/// (`"DEADBEEF"`, as candump writes them).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct CanData {
    len: u8,
    bytes: [u8; 8],
}

impl CanData {
    /// The bytes, or `None` if there are more than 8.
    pub fn from_slice(data: &[u8]) -> Option<Self> {
        if data.len() > 8 {
            return None;
        }
        let mut bytes = [0u8; 8];
        bytes[..data.len()].copy_from_slice(data);
        Some(Self {
            len: data.len() as u8,
            bytes,
        })
    }

    /// The data bytes (`len()` of them).
    pub fn as_slice(&self) -> &[u8] {
        &self.bytes[..self.len as usize]
    }

    /// Number of data bytes, 0 to 8.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// No data bytes.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Uppercase hex into a stack buffer: the write path must not allocate per frame.
    fn hex(&self, out: &mut [u8; 16]) -> usize {
        const DIGITS: &[u8; 16] = b"0123456789ABCDEF";
        for (i, b) in self.as_slice().iter().enumerate() {
            out[2 * i] = DIGITS[(b >> 4) as usize];
            out[2 * i + 1] = DIGITS[(b & 0xF) as usize];
        }
        2 * self.len()
    }

    /// Parses a hex string of 0 to 16 digits (either case).
    pub fn from_hex(s: &str) -> Result<Self, String> {
        let digits = s.as_bytes();
        if !digits.len().is_multiple_of(2) || digits.len() > 16 {
            return Err(format!(
                "CAN data `{s}` is not 0 to 8 bytes of hex (even length, at most 16 digits)"
            ));
        }
        let nibble = |c: u8| -> Result<u8, String> {
            (c as char)
                .to_digit(16)
                .map(|d| d as u8)
                .ok_or_else(|| format!("CAN data `{s}` has a non-hex digit `{}`", c as char))
        };
        let mut bytes = [0u8; 8];
        for (i, pair) in digits.chunks(2).enumerate() {
            bytes[i] = (nibble(pair[0])? << 4) | nibble(pair[1])?;
        }
        Ok(Self {
            len: (digits.len() / 2) as u8,
            bytes,
        })
    }
}

impl std::fmt::Debug for CanData {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut buf = [0u8; 16];
        let n = self.hex(&mut buf);
        // Only ASCII hex digits were written.
        f.write_str(std::str::from_utf8(&buf[..n]).unwrap_or("?"))
    }
}

impl Serialize for CanData {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut buf = [0u8; 16];
        let n = self.hex(&mut buf);
        let text = std::str::from_utf8(&buf[..n]).map_err(serde::ser::Error::custom)?;
        serializer.serialize_str(text)
    }
}

impl<'de> Deserialize<'de> for CanData {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct HexVisitor;
        impl serde::de::Visitor<'_> for HexVisitor {
            type Value = CanData;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a hex string of 0 to 8 bytes")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<CanData, E> {
                CanData::from_hex(v).map_err(E::custom)
            }
        }
        deserializer.deserialize_str(HexVisitor)
    }
}

/// `null` reads back as NaN: serde_json writes a non-finite `f64` as `null`, and a recording must
/// read back whatever was written.
fn f64_or_nan<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::NAN))
}

/// `/can/frames`: one raw frame as it was received or sent. The message's `log_time` is the
/// receive (or send) time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CanFrameMsg {
    /// Receive (or send) time on the run time base.
    #[serde(deserialize_with = "f64_or_nan")]
    pub t_s: f64,
    /// Identifier without flags. For an error frame: the error class bits (SocketCAN's
    /// `CAN_ERR_MASK` part of the id, e.g. `0x80` for bus-off).
    pub id: u32,
    /// 29-bit identifier.
    pub extended: bool,
    /// An error frame (SocketCAN `CAN_ERR_FLAG`): `data` holds the error details.
    pub error: bool,
    /// Data length code, 0 to 8; always equal to the number of bytes in `data`.
    pub dlc: u8,
    /// The frame's data bytes.
    pub data: CanData,
    /// Received or sent by rigd.
    pub direction: Direction,
}

impl CanFrameMsg {
    /// A data frame as rigd saw it on the bus.
    pub fn from_frame(t_s: f64, frame: &rig_core::can::CanFrame, direction: Direction) -> Self {
        let data = CanData::from_slice(frame.data()).unwrap_or_default();
        Self {
            t_s,
            id: frame.id(),
            extended: frame.is_extended(),
            error: false,
            dlc: data.len() as u8,
            data,
            direction,
        }
    }
}

impl RecordMessage for CanFrameMsg {
    const TOPIC: Topic = Topic::CanFrames;
}

/// `/sensors`: one DAQ sample in SI units; its type and JSON form are `rig_core::sample`'s (the
/// one sample type from acquisition to report).
pub use rig_core::sample::SensorSample;

impl RecordMessage for SensorSample {
    const TOPIC: Topic = Topic::Sensors;
}

/// `/actuator/command`: one setpoint sent to the servo controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorCommandMsg {
    /// Send time on the run time base, s.
    #[serde(deserialize_with = "f64_or_nan")]
    pub t_s: f64,
    /// Position setpoint, m in the actuator's frame (the DBC's mm converted).
    #[serde(deserialize_with = "f64_or_nan")]
    pub setpoint_m: f64,
    /// The enable bit as sent.
    pub enable: bool,
    /// The mode field as sent (its values are the DBC's value table).
    pub mode: u8,
    /// The alive counter as sent.
    pub alive: u8,
    /// The control tick it was sent on: its deadline is `tick` control periods after the run's
    /// start, so `t_s` minus that is how late the tick ran. `None` only in a format-1 file.
    pub tick: Option<u64>,
}

impl RecordMessage for ActuatorCommandMsg {
    const TOPIC: Topic = Topic::ActuatorCommand;
}

/// `/actuator/status`: one status report from the servo controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorStatusMsg {
    /// Receive time on the run time base, s.
    #[serde(deserialize_with = "f64_or_nan")]
    pub t_s: f64,
    /// Measured position, m in the actuator's frame (the DBC's mm converted).
    #[serde(deserialize_with = "f64_or_nan")]
    pub measured_m: f64,
    /// The state field as received (DBC value table: disabled, enabled, fault, ...).
    pub state: u8,
    /// The controller's fault code, 0 for none.
    pub fault_code: u16,
    /// The alive counter as received.
    pub alive: u8,
}

impl RecordMessage for ActuatorStatusMsg {
    const TOPIC: Topic = Topic::ActuatorStatus;
}

/// What an [`EventMsg`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// The run moved to another phase (`state` names it).
    StateChange,
    /// A limit detector tripped (`channel`, `value`, `threshold`, `action`).
    Trip,
    /// Something went wrong that is not a limit trip (e.g. a failed preflight check).
    Error,
    /// Something the operator did.
    Operator,
}

/// How serious an [`EventMsg`] is, in increasing order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// For the record: state changes.
    Info,
    /// Needs attention, the run goes on (a trip whose action is `indicate`).
    Warning,
    /// The run fails or stops (a failed preflight, a trip whose action is `stop-run`).
    Error,
    /// The bench was e-stopped (a trip whose action is `e-stop`).
    Critical,
}

/// `/events`: state changes, limit trips, errors and operator actions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventMsg {
    /// Time of the event on the run time base, s (for a trip: when it tripped).
    #[serde(deserialize_with = "f64_or_nan")]
    pub t_s: f64,
    /// What the event is about.
    pub kind: EventKind,
    /// How serious it is.
    pub severity: Severity,
    /// What happened, for the technician.
    pub text: String,
    /// For a state change: the state entered (e.g. `excitation`).
    pub state: Option<String>,
    /// For a trip: the channel, the value seen, the threshold crossed and the action taken.
    pub channel: Option<String>,
    /// For a trip: the value seen, in the channel's unit (`None` otherwise, or non-finite).
    pub value: Option<f64>,
    /// For a trip: the threshold crossed, in the channel's unit.
    pub threshold: Option<f64>,
    /// For a trip: the action taken (`indicate`, `stop-run`, `e-stop`).
    pub action: Option<String>,
}

impl EventMsg {
    /// An event with only a kind, severity and text.
    pub fn new(t_s: f64, kind: EventKind, severity: Severity, text: impl Into<String>) -> Self {
        Self {
            t_s,
            kind,
            severity,
            text: text.into(),
            state: None,
            channel: None,
            value: None,
            threshold: None,
            action: None,
        }
    }
}

impl RecordMessage for EventMsg {
    const TOPIC: Topic = Topic::Events;
}

/// `/diagnostics`: health of the control loop, the bus and the recorder. Counters are totals
/// since the run started; jitter figures cover the last `window_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiagnosticsMsg {
    /// Time of the report on the run time base, s.
    #[serde(deserialize_with = "f64_or_nan")]
    pub t_s: f64,
    /// The window the jitter figures cover, s.
    #[serde(deserialize_with = "f64_or_nan")]
    pub window_s: f64,
    /// Mean control-tick jitter (lateness against schedule) over the window, µs.
    #[serde(deserialize_with = "f64_or_nan")]
    pub tick_jitter_mean_us: f64,
    /// 99th-percentile tick jitter over the window (nearest rank), µs.
    #[serde(deserialize_with = "f64_or_nan")]
    pub tick_jitter_p99_us: f64,
    /// Largest tick jitter over the window, µs.
    #[serde(deserialize_with = "f64_or_nan")]
    pub tick_jitter_max_us: f64,
    /// Ticks that ran a whole control period late or more, since the run started.
    pub late_ticks: u64,
    /// Bus load over the bus's load window, % of its capacity.
    #[serde(deserialize_with = "f64_or_nan")]
    pub bus_load_pct: f64,
    /// Frames received (error frames not included).
    pub frames_rx: u64,
    /// Frames sent.
    pub frames_tx: u64,
    /// Frames lost before rigd saw them (socket or queue overflow).
    pub rx_dropped: u64,
    /// DAQ samples missing from the counter sequence.
    pub sample_gaps: u64,
    /// Error frames received.
    pub error_frames: u64,
    /// Frames with an identifier the DBC does not define.
    pub unknown_ids: u64,
    /// Messages the recorder's queue had to drop. The writer task fills this in itself.
    pub recorder_dropped: u64,
}

impl RecordMessage for DiagnosticsMsg {
    const TOPIC: Topic = Topic::Diagnostics;
}

// The schemas below are written by hand so that they say exactly what serde writes; the tests
// check every serialised field against them, and tests/python/check_mcap.py validates whole
// recordings with the Python `jsonschema` package.

const CAN_FRAME_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "rigd.CanFrame",
  "description": "A raw CAN frame as received or sent by rigd; log_time is the receive or send time.",
  "type": "object",
  "properties": {
    "t_s": {"type": ["number", "null"], "description": "receive or send time, s on the run time base"},
    "id": {"type": "integer", "minimum": 0, "maximum": 536870911, "description": "identifier without flags; error class bits for an error frame"},
    "extended": {"type": "boolean", "description": "29-bit identifier"},
    "error": {"type": "boolean", "description": "error frame (CAN_ERR_FLAG)"},
    "dlc": {"type": "integer", "minimum": 0, "maximum": 8},
    "data": {"type": "string", "pattern": "^([0-9A-Fa-f]{2}){0,8}$", "description": "data bytes, hex"},
    "direction": {"type": "string", "enum": ["rx", "tx"]}
  },
  "required": ["t_s", "id", "extended", "error", "dlc", "data", "direction"],
  "additionalProperties": false
}"#;

use rig_core::sample::SENSOR_SAMPLE_SCHEMA;

const ACTUATOR_COMMAND_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "rigd.ActuatorCommand",
  "description": "One setpoint sent to the servo actuator.",
  "type": "object",
  "properties": {
    "t_s": {"type": ["number", "null"], "description": "s on the run time base"},
    "setpoint_m": {"type": ["number", "null"], "description": "position setpoint, m"},
    "enable": {"type": "boolean"},
    "mode": {"type": "integer", "minimum": 0, "maximum": 255},
    "alive": {"type": "integer", "minimum": 0, "maximum": 255},
    "tick": {"type": "integer", "minimum": 0, "description": "control tick sent on: its deadline is tick x the control period after the run's start"}
  },
  "required": ["t_s", "setpoint_m", "enable", "mode", "alive", "tick"],
  "additionalProperties": false
}"#;

const ACTUATOR_STATUS_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "rigd.ActuatorStatus",
  "description": "One status report of the servo actuator.",
  "type": "object",
  "properties": {
    "t_s": {"type": ["number", "null"], "description": "s on the run time base"},
    "measured_m": {"type": ["number", "null"], "description": "measured position, m"},
    "state": {"type": "integer", "minimum": 0, "maximum": 255},
    "fault_code": {"type": "integer", "minimum": 0, "maximum": 65535},
    "alive": {"type": "integer", "minimum": 0, "maximum": 255}
  },
  "required": ["t_s", "measured_m", "state", "fault_code", "alive"],
  "additionalProperties": false
}"#;

const EVENT_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "rigd.Event",
  "description": "A state change, limit trip, error or operator action.",
  "type": "object",
  "properties": {
    "t_s": {"type": ["number", "null"], "description": "s on the run time base"},
    "kind": {"type": "string", "enum": ["state_change", "trip", "error", "operator"]},
    "severity": {"type": "string", "enum": ["info", "warning", "error", "critical"]},
    "text": {"type": "string"},
    "state": {"type": ["string", "null"]},
    "channel": {"type": ["string", "null"]},
    "value": {"type": ["number", "null"]},
    "threshold": {"type": ["number", "null"]},
    "action": {"type": ["string", "null"]}
  },
  "required": ["t_s", "kind", "severity", "text", "state", "channel", "value", "threshold", "action"],
  "additionalProperties": false
}"#;

const DIAGNOSTICS_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "rigd.Diagnostics",
  "description": "Control loop, bus and recorder health; counters are totals since the run started.",
  "type": "object",
  "properties": {
    "t_s": {"type": ["number", "null"], "description": "s on the run time base"},
    "window_s": {"type": ["number", "null"], "description": "span the jitter figures cover, s"},
    "tick_jitter_mean_us": {"type": ["number", "null"]},
    "tick_jitter_p99_us": {"type": ["number", "null"]},
    "tick_jitter_max_us": {"type": ["number", "null"]},
    "late_ticks": {"type": "integer", "minimum": 0},
    "bus_load_pct": {"type": ["number", "null"]},
    "frames_rx": {"type": "integer", "minimum": 0},
    "frames_tx": {"type": "integer", "minimum": 0},
    "rx_dropped": {"type": "integer", "minimum": 0},
    "sample_gaps": {"type": "integer", "minimum": 0},
    "error_frames": {"type": "integer", "minimum": 0},
    "unknown_ids": {"type": "integer", "minimum": 0},
    "recorder_dropped": {"type": "integer", "minimum": 0}
  },
  "required": ["t_s", "window_s", "tick_jitter_mean_us", "tick_jitter_p99_us", "tick_jitter_max_us", "late_ticks", "bus_load_pct", "frames_rx", "frames_tx", "rx_dropped", "sample_gaps", "error_frames", "unknown_ids", "recorder_dropped"],
  "additionalProperties": false
}"#;

#[cfg(test)]
mod tests {
    use rig_core::config::SensorRole;
    use rig_core::sample::PerSensor;

    use super::*;
    use serde_json::Value;

    /// Checks a serialised message against its schema: the same set of properties, each value of
    /// a type the schema allows. A small subset of JSON Schema, enough to catch drift between the
    /// structs and the hand-written schemas.
    fn check_against_schema(topic: Topic, message: &Value) {
        let schema: Value = serde_json::from_str(topic.json_schema()).expect("schema is JSON");
        let props = schema["properties"].as_object().expect("properties");
        let obj = message.as_object().expect("message is an object");
        let mut got: Vec<_> = obj.keys().cloned().collect();
        let mut want: Vec<_> = props.keys().cloned().collect();
        got.sort();
        want.sort();
        assert_eq!(got, want, "{topic:?}: fields differ from the schema");
        let required: Vec<_> = schema["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect();
        let mut required_sorted = required.clone();
        required_sorted.sort();
        assert_eq!(required_sorted, want, "{topic:?}: every field is required");
        for (key, value) in obj {
            let types: Vec<&str> = match &props[key]["type"] {
                Value::String(s) => vec![s.as_str()],
                Value::Array(a) => a.iter().map(|v| v.as_str().unwrap()).collect(),
                other => panic!("{topic:?}.{key}: type {other}"),
            };
            let actual = match value {
                Value::Null => "null",
                Value::Bool(_) => "boolean",
                Value::Number(n) if n.is_u64() || n.is_i64() => "integer",
                Value::Number(_) => "number",
                Value::String(_) => "string",
                _ => "other",
            };
            let ok = types.contains(&actual) || (actual == "integer" && types.contains(&"number"));
            assert!(
                ok,
                "{topic:?}.{key}: {value} is {actual}, schema says {types:?}"
            );
            if let Some(allowed) = props[key]["enum"].as_array() {
                assert!(
                    allowed.contains(value),
                    "{topic:?}.{key}: {value} not in enum"
                );
            }
        }
    }

    fn roundtrip<M: RecordMessage + PartialEq + std::fmt::Debug>(msg: &M) -> Value {
        let text = serde_json::to_string(msg).unwrap();
        let back: M = serde_json::from_str(&text).unwrap();
        assert_eq!(&back, msg, "round trip of {text}");
        let value: Value = serde_json::from_str(&text).unwrap();
        check_against_schema(M::TOPIC, &value);
        value
    }

    #[test]
    fn every_message_matches_its_schema_and_round_trips() {
        let frame = CanFrameMsg {
            t_s: 1.25,
            id: 0x123,
            extended: false,
            error: false,
            dlc: 4,
            data: CanData::from_slice(&[0xDE, 0xAD, 0xBE, 0xEF]).unwrap(),
            direction: Direction::Rx,
        };
        let v = roundtrip(&frame);
        assert_eq!(v["data"], "DEADBEEF");
        assert_eq!(v["direction"], "rx");
        let sample = SensorSample {
            counter: 7,
            t_s: 0.007,
            values: PerSensor([Some(0.012), None, Some(-0.003), Some(0.0001)]),
        };
        let v = roundtrip(&sample);
        assert!(v["body_acceleration_mps2"].is_null());
        roundtrip(&ActuatorCommandMsg {
            t_s: 0.5,
            setpoint_m: 0.05,
            enable: true,
            mode: 1,
            alive: 15,
            tick: Some(125),
        });
        roundtrip(&ActuatorStatusMsg {
            t_s: 0.5,
            measured_m: 0.0499,
            state: 2,
            fault_code: 0,
            alive: 3,
        });
        let mut trip = EventMsg::new(3.0, EventKind::Trip, Severity::Critical, "stroke limit");
        trip.channel = Some("sprung_displacement_m".into());
        trip.value = Some(0.101);
        trip.threshold = Some(0.1);
        trip.action = Some("e-stop".into());
        let v = roundtrip(&trip);
        assert_eq!(v["kind"], "trip");
        roundtrip(&EventMsg::new(
            0.0,
            EventKind::StateChange,
            Severity::Info,
            "x",
        ));
        roundtrip(&DiagnosticsMsg {
            t_s: 1.0,
            window_s: 1.0,
            tick_jitter_mean_us: 12.5,
            tick_jitter_p99_us: 80.0,
            tick_jitter_max_us: 140.0,
            late_ticks: 0,
            bus_load_pct: 41.2,
            frames_rx: 4000,
            frames_tx: 1000,
            rx_dropped: 0,
            sample_gaps: 1,
            error_frames: 0,
            unknown_ids: 2,
            recorder_dropped: 0,
        });
    }

    #[test]
    fn non_finite_values_are_written_as_null_and_read_back() {
        let sample = SensorSample {
            counter: 1,
            t_s: 0.001,
            values: PerSensor([Some(f64::NAN), Some(f64::INFINITY), None, Some(0.002)]),
        };
        let text = serde_json::to_string(&sample).unwrap();
        let back: SensorSample = serde_json::from_str(&text).unwrap();
        assert_eq!(back.values, PerSensor([None, None, None, Some(0.002)]));
        assert_eq!(back.value(SensorRole::TireDeflection), Some(0.002));

        let status = ActuatorStatusMsg {
            t_s: 0.0,
            measured_m: f64::NAN,
            state: 0,
            fault_code: 0,
            alive: 0,
        };
        let text = serde_json::to_string(&status).unwrap();
        assert!(text.contains("\"measured_m\":null"), "{text}");
        let back: ActuatorStatusMsg = serde_json::from_str(&text).unwrap();
        assert!(back.measured_m.is_nan());
    }

    #[test]
    fn can_data_hex_is_checked() {
        assert_eq!(CanData::from_hex("").unwrap().len(), 0);
        assert_eq!(
            CanData::from_hex("00ff10").unwrap().as_slice(),
            &[0x00, 0xFF, 0x10]
        );
        assert!(
            CanData::from_hex("ABC")
                .unwrap_err()
                .contains("even length")
        );
        assert!(
            CanData::from_hex("zz")
                .unwrap_err()
                .contains("non-hex digit `z`")
        );
        assert!(CanData::from_hex(&"00".repeat(9)).is_err());
        assert!(CanData::from_slice(&[0; 9]).is_none());
        let err = serde_json::from_str::<CanFrameMsg>(
            r#"{"t_s":0,"id":1,"extended":false,"error":false,"dlc":1,"data":"G0","direction":"rx"}"#,
        )
        .unwrap_err();
        assert!(err.to_string().contains("non-hex"), "{err}");
    }

    #[test]
    fn topics_have_distinct_names_and_parse_back() {
        for t in Topic::ALL {
            assert_eq!(Topic::from_name(t.name()), Some(t));
            assert_eq!(Topic::ALL[t.index()], t);
        }
        assert_eq!(Topic::from_name("/other"), None);
    }
}
