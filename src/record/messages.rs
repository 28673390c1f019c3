//! The messages of a run recording: one plain type per MCAP channel, and the JSON form each is
//! written in ([`RecordMessage::Json`]), from which the channel's JSON Schema is generated
//! ([`super::schema`]), so that a message and its schema cannot drift.
//!
//! Times inside messages are seconds on the run time base (`t_s`, zero at `RunInfo::t0_unix_ns`);
//! the MCAP `log_time` of each message is nanoseconds since the Unix epoch and is given by the
//! caller. Every numeric field is a flat number so that Foxglove can plot it as it is; every field
//! has one JSON type (Foxglove's schema parser takes no type lists): JSON has no NaN, so a
//! non-finite float, or a value that is not there, is left out of the message
//! ([`rig_core::json_float`]) and reads back as NaN (plain `f64` fields) or `None`. `/events` is
//! written as a `foxglove.Log` ([`super::log_event`]); raw frame bytes are base64.
//!
//! This is recording format 3; [`super::legacy`] reads the fields formats 1 and 2 wrote otherwise.

use std::borrow::Cow;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use rig_core::json_float;
use schemars::JsonSchema;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::log_event::LogEvent;
use super::schema;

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
    /// `/oil_temperature`: the strut's oil temperature, at its own low rate
    /// ([`OilTemperatureMsg`]); empty on a bench without the sensor.
    OilTemperature,
}

impl Topic {
    /// Every topic, in the order their channels are created in a file.
    pub const ALL: [Topic; 7] = [
        Topic::CanFrames,
        Topic::Sensors,
        Topic::ActuatorCommand,
        Topic::ActuatorStatus,
        Topic::Events,
        Topic::Diagnostics,
        Topic::OilTemperature,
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
            Topic::OilTemperature => "/oil_temperature",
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
            // Foxglove's Log panel shows a channel of this schema name as a log.
            Topic::Events => "foxglove.Log",
            Topic::Diagnostics => "rigd.Diagnostics",
            Topic::OilTemperature => "rigd.OilTemperature",
        }
    }

    /// The JSON Schema (draft-07) of the channel's messages, generated from their JSON form's type.
    pub fn json_schema(self) -> String {
        match self {
            Topic::CanFrames => schema::of::<CanFrameMsg>(),
            Topic::Sensors => schema::of::<SensorSample>(),
            Topic::ActuatorCommand => schema::of::<ActuatorCommandMsg>(),
            Topic::ActuatorStatus => schema::of::<ActuatorStatusMsg>(),
            Topic::Events => schema::of::<EventMsg>(),
            Topic::Diagnostics => schema::of::<DiagnosticsMsg>(),
            Topic::OilTemperature => schema::of::<OilTemperatureMsg>(),
        }
    }
}

/// A message type that has its own channel.
pub trait RecordMessage: Sized {
    /// The channel messages of this type are written to.
    const TOPIC: Topic;
    /// What is written on the channel, and what its schema is generated from. For most
    /// messages the message itself; for `/events` a `foxglove.Log`, which carries its time.
    type Json: Serialize + DeserializeOwned + JsonSchema + Clone;
    /// The JSON form of this message, logged at `log_time_ns` (ns since the Unix epoch).
    fn to_json(&self, log_time_ns: u64) -> Cow<'_, Self::Json>;
    /// The message read back from its JSON form.
    fn from_json(json: Self::Json) -> Result<Self, String>;
}

/// A message that is its own JSON form.
macro_rules! own_json_form {
    ($t:ty, $topic:expr) => {
        impl RecordMessage for $t {
            const TOPIC: Topic = $topic;
            type Json = $t;
            fn to_json(&self, _log_time_ns: u64) -> Cow<'_, $t> {
                Cow::Borrowed(self)
            }
            fn from_json(json: $t) -> Result<Self, String> {
                Ok(json)
            }
        }
    };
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

impl Direction {
    /// Both directions.
    pub const ALL: [Direction; 2] = [Direction::Rx, Direction::Tx];
}

schema::string_enum!(Direction, "received by rigd (rx) or sent (tx)");

/// Up to 8 data bytes of a classic CAN frame; serialised as standard base64 with padding
/// (`"3q2+7w=="` for `DE AD BE EF`), which Foxglove decodes to bytes (`"contentEncoding":
/// "base64"`); formats 1 and 2 wrote uppercase hex ([`CanData::from_hex`]).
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

    /// Parses standard base64 (with padding) of 0 to 8 bytes.
    pub fn from_base64(s: &str) -> Result<Self, String> {
        // 8 bytes are 12 characters; a longer text cannot be a classic frame's data.
        if s.len() > 12 {
            return Err(format!("CAN data `{s}` is longer than base64 of 8 bytes"));
        }
        let mut bytes = [0u8; 8];
        let len = BASE64
            .decode_slice(s, &mut bytes)
            .map_err(|e| format!("CAN data `{s}` is not base64 of 0 to 8 bytes: {e}"))?;
        Ok(Self {
            len: len as u8,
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

/// Base64 of up to 8 bytes: at most 12 characters, written through a stack buffer (the write
/// path must not allocate per frame).
impl Serialize for CanData {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut buf = [0u8; 12];
        let n = BASE64
            .encode_slice(self.as_slice(), &mut buf)
            .map_err(serde::ser::Error::custom)?;
        let text = std::str::from_utf8(&buf[..n]).map_err(serde::ser::Error::custom)?;
        serializer.serialize_str(text)
    }
}

impl<'de> Deserialize<'de> for CanData {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Base64Visitor;
        impl serde::de::Visitor<'_> for Base64Visitor {
            type Value = CanData;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("base64 of 0 to 8 bytes")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<CanData, E> {
                CanData::from_base64(v).map_err(E::custom)
            }
        }
        deserializer.deserialize_str(Base64Visitor)
    }
}

impl JsonSchema for CanData {
    fn schema_name() -> Cow<'static, str> {
        "CanData".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "type": "string",
            "contentEncoding": "base64",
            "description": "the frame's data bytes, 0 to 8, base64",
        })
    }
}

/// `/can/frames`: one raw frame as it was received or sent. The message's `log_time` is the
/// receive (or send) time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CanFrameMsg {
    /// Receive (or send) time on the run time base.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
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

    /// An error frame as `/can/frames` records it: the class bits as the id, the detail bytes,
    /// received.
    pub fn from_error(t_s: f64, e: &rig_core::can::ErrorFrame) -> Self {
        let data = CanData::from_slice(e.data()).unwrap_or_default();
        Self {
            t_s,
            id: e.class().bits(),
            extended: false,
            error: true,
            dlc: data.len() as u8,
            data,
            direction: Direction::Rx,
        }
    }
}

own_json_form!(CanFrameMsg, Topic::CanFrames);

/// `/sensors`: one DAQ sample in SI units; its type and JSON form are `rig_core::sample`'s (the
/// one sample type from acquisition to report).
pub use rig_core::sample::SensorSample;

own_json_form!(SensorSample, Topic::Sensors);

/// `/actuator/command`: one setpoint sent to the servo controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActuatorCommandMsg {
    /// Send time on the run time base, s.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub t_s: f64,
    /// Position setpoint, m in the actuator's frame (the DBC's mm converted).
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub setpoint_m: f64,
    /// The enable bit as sent.
    pub enable: bool,
    /// The mode field as sent (its values are the DBC's value table).
    pub mode: u8,
    /// The alive counter as sent.
    pub alive: u8,
    /// The control tick it was sent on: its deadline is `tick` control periods after the run's
    /// start, so `t_s` minus that is how late the tick ran. `None` only in a format-1 file
    /// (left out of the message).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    #[schemars(with = "u64")]
    pub tick: Option<u64>,
}

own_json_form!(ActuatorCommandMsg, Topic::ActuatorCommand);

/// `/actuator/status`: one status report from the servo controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActuatorStatusMsg {
    /// Receive time on the run time base, s.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub t_s: f64,
    /// Measured position, m in the actuator's frame (the DBC's mm converted).
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub measured_m: f64,
    /// The state field as received (DBC value table: disabled, enabled, fault, ...).
    pub state: u8,
    /// The controller's fault code, 0 for none.
    pub fault_code: u16,
    /// The alive counter as received.
    pub alive: u8,
}

impl ActuatorStatusMsg {
    /// A decoded status received at `t_s`, as `/actuator/status` records it: the DBC's raw
    /// state and fault values, as on the wire (they fit the signals' bits).
    pub fn of(
        protocol: &rig_core::protocol::Protocol,
        t_s: f64,
        s: &rig_core::protocol::ActuatorStatus,
    ) -> Self {
        Self {
            t_s,
            measured_m: s.measured_position_mm / 1000.0,
            state: protocol.actuator_state_raw(s.state) as u8,
            fault_code: protocol.fault_raw(s.fault) as u16,
            alive: s.alive_counter,
        }
    }
}

own_json_form!(ActuatorStatusMsg, Topic::ActuatorStatus);

/// `/oil_temperature`: one oil-temperature reading of the DAQ (`DaqOilTemperature`, 10 Hz on the
/// bench). A separate channel from `/sensors`: it has no sample counter and its own rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(description = "The strut's oil temperature, as the DAQ sent it")]
pub struct OilTemperatureMsg {
    /// Receive time on the run time base, s (the message carries no DAQ time).
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub t_s: f64,
    /// The oil temperature, degC; left out when the DAQ flagged it invalid.
    #[serde(skip_serializing_if = "json_float::is_none_or_not_finite", default)]
    #[schemars(with = "f64")]
    pub oil_temperature_c: Option<f64>,
    /// The DAQ flagged the reading valid (`OilTemperatureValid`).
    pub oil_temperature_valid: bool,
}

impl OilTemperatureMsg {
    /// The reading at `t_s`; `None` is an invalid one.
    pub fn new(t_s: f64, oil_temperature_c: Option<f64>) -> Self {
        Self {
            t_s,
            oil_temperature_c,
            oil_temperature_valid: oil_temperature_c.is_some(),
        }
    }

    /// The temperature if the DAQ sent a valid, finite one.
    pub fn value_c(&self) -> Option<f64> {
        self.oil_temperature_c
            .filter(|v| self.oil_temperature_valid && v.is_finite())
    }
}

own_json_form!(OilTemperatureMsg, Topic::OilTemperature);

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

impl EventKind {
    /// Every kind.
    pub const ALL: [EventKind; 4] = [
        EventKind::StateChange,
        EventKind::Trip,
        EventKind::Error,
        EventKind::Operator,
    ];
}

schema::string_enum!(EventKind, "what the event is about");

/// How serious an [`EventMsg`] is, in increasing order. Written as the `foxglove.Log` level
/// ([`super::log_event::LogLevel`]); formats 1 and 2 wrote its lowercase name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Deserialize)]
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

/// `/events`: state changes, limit trips, errors and operator actions. Written as a
/// `foxglove.Log` ([`LogEvent`]); the optional fields are left out when `None`.
#[derive(Debug, Clone, PartialEq)]
pub struct EventMsg {
    /// Time of the event on the run time base, s (for a trip: when it tripped).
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
    type Json = LogEvent;
    fn to_json(&self, log_time_ns: u64) -> Cow<'_, LogEvent> {
        Cow::Owned(LogEvent::new(self, log_time_ns))
    }
    fn from_json(json: LogEvent) -> Result<Self, String> {
        json.into_event()
    }
}

/// `/diagnostics`: health of the control loop, the bus and the recorder. Counters are totals
/// since the run started; jitter figures cover the last `window_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DiagnosticsMsg {
    /// Time of the report on the run time base, s.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub t_s: f64,
    /// The window the jitter figures cover, s.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub window_s: f64,
    /// Mean control-tick jitter (lateness against schedule) over the window, µs.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub tick_jitter_mean_us: f64,
    /// 99th-percentile tick jitter over the window (nearest rank), µs.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub tick_jitter_p99_us: f64,
    /// Largest tick jitter over the window, µs.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub tick_jitter_max_us: f64,
    /// Ticks that ran a whole control period late or more, since the run started.
    pub late_ticks: u64,
    /// Bus load over the bus's load window, % of its capacity.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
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

own_json_form!(DiagnosticsMsg, Topic::Diagnostics);

#[cfg(test)]
mod tests {
    use rig_core::config::SensorRole;
    use rig_core::sample::PerSensor;

    use super::*;
    use crate::record::log_event::LogLevel;
    use serde_json::Value;

    /// Checks a written message against its channel's generated schema: no field the schema does
    /// not list, every required field present, each value of the one type its field gives
    /// (Foxglove's rule), an enum's value among its values. A small subset of JSON Schema, enough
    /// to catch a type whose serde form and schema disagree; tests/python/check_mcap.py validates
    /// whole recordings with the Python `jsonschema` package and Foxglove's rules.
    fn check_against_schema(schema: &Value, message: &Value, at: &str) {
        let props = schema["properties"].as_object().expect("properties");
        let obj = message.as_object().expect("message is an object");
        for key in obj.keys() {
            assert!(props.contains_key(key), "{at}.{key}: not in the schema");
        }
        for required in schema["required"].as_array().into_iter().flatten() {
            let key = required.as_str().unwrap();
            assert!(obj.contains_key(key), "{at}.{key}: required, not written");
        }
        for (key, value) in obj {
            let prop = &props[key];
            if let Some(alternatives) = prop["oneOf"].as_array() {
                let consts: Vec<&Value> = alternatives.iter().map(|a| &a["const"]).collect();
                assert!(
                    consts.contains(&value),
                    "{at}.{key}: {value} not in {consts:?}"
                );
                continue;
            }
            let ty = prop["type"]
                .as_str()
                .unwrap_or_else(|| panic!("{at}.{key}: type {} is not one name", prop["type"]));
            let ok = match value {
                Value::Bool(_) => ty == "boolean",
                Value::Number(n) if n.is_u64() || n.is_i64() => ty == "integer" || ty == "number",
                Value::Number(_) => ty == "number",
                Value::String(_) => ty == "string",
                Value::Object(_) => {
                    check_against_schema(prop, value, &format!("{at}.{key}"));
                    ty == "object"
                }
                _ => false,
            };
            assert!(ok, "{at}.{key}: {value} is not a {ty}");
            if let Some(allowed) = prop["enum"].as_array() {
                assert!(allowed.contains(value), "{at}.{key}: {value} not in enum");
            }
        }
    }

    /// Writes `msg` as the writer does, reads it back as the reader does, and checks the JSON
    /// against the channel's schema.
    fn roundtrip<M: RecordMessage + PartialEq + std::fmt::Debug>(msg: &M) -> Value {
        let text = serde_json::to_string(&msg.to_json(1_700_000_000_123_456_789)).unwrap();
        let back = M::from_json(serde_json::from_str(&text).unwrap()).unwrap();
        assert_eq!(&back, msg, "round trip of {text}");
        let value: Value = serde_json::from_str(&text).unwrap();
        let schema: Value = serde_json::from_str(&M::TOPIC.json_schema()).unwrap();
        check_against_schema(&schema, &value, M::TOPIC.name());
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
        assert_eq!(v["data"], "3q2+7w==");
        assert_eq!(v["direction"], "rx");
        let sample = SensorSample {
            counter: 7,
            t_s: 0.007,
            values: PerSensor([Some(0.012), None, Some(-0.003), Some(0.0001)]),
        };
        let v = roundtrip(&sample);
        assert!(v.get("body_acceleration_mps2").is_none(), "{v}");
        assert_eq!(v["body_acceleration_valid"], false);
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
        assert_eq!(v["level"], 5, "critical is foxglove.Log FATAL");
        assert_eq!(v["message"], "stroke limit");
        assert_eq!(v["name"], "rigd");
        assert_eq!(
            v["timestamp"],
            serde_json::json!({"sec": 1_700_000_000u64, "nsec": 123_456_789})
        );
        let v = roundtrip(&EventMsg::new(
            0.0,
            EventKind::StateChange,
            Severity::Info,
            "x",
        ));
        assert_eq!(v["level"], 2);
        assert!(v.get("state").is_none() && v.get("value").is_none(), "{v}");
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

    /// Foxglove's parser rules that can be seen in a schema alone (the whole parser is ported in
    /// tests/python/foxglove_schema.py): objects say `"type": "object"`, every property has one
    /// type name or is a `oneOf` of numeric constants, no `$ref`, `anyOf`, `allOf` or `null`.
    fn check_foxglove_rules(schema: &Value, at: &str) {
        assert_eq!(schema["type"], "object", "{at}: not an object");
        for (key, prop) in schema["properties"].as_object().expect("properties") {
            let at = format!("{at}.{key}");
            for keyword in ["$ref", "anyOf", "allOf"] {
                assert!(prop.get(keyword).is_none(), "{at}: has {keyword}");
            }
            if let Some(alternatives) = prop["oneOf"].as_array() {
                assert!(alternatives.iter().all(|a| a["const"].is_u64()), "{at}");
                continue;
            }
            match prop["type"].as_str() {
                Some("object") => check_foxglove_rules(prop, &at),
                Some("string") => assert!(
                    matches!(prop.get("contentEncoding"), None | Some(Value::String(_)))
                        && prop.get("contentEncoding").is_none_or(|e| e == "base64"),
                    "{at}: contentEncoding"
                ),
                Some("boolean" | "number" | "integer") => {}
                other => panic!("{at}: type {other:?}"),
            }
        }
    }

    #[test]
    fn every_schema_keeps_to_foxglove_s_rules() {
        for topic in Topic::ALL {
            let text = topic.json_schema();
            let schema: Value = serde_json::from_str(&text).unwrap();
            assert_eq!(schema["title"], topic.schema_name());
            assert!(!text.contains("null"), "{topic:?}: {text}");
            check_foxglove_rules(&schema, topic.name());
        }
        let frames: Value = serde_json::from_str(&Topic::CanFrames.json_schema()).unwrap();
        assert_eq!(frames["properties"]["data"]["contentEncoding"], "base64");
        let events: Value = serde_json::from_str(&Topic::Events.json_schema()).unwrap();
        let levels = events["properties"]["level"]["oneOf"].as_array().unwrap();
        let named: Vec<(u64, &str)> = levels
            .iter()
            .map(|l| (l["const"].as_u64().unwrap(), l["title"].as_str().unwrap()))
            .collect();
        assert_eq!(
            named,
            [(2, "INFO"), (3, "WARNING"), (4, "ERROR"), (5, "FATAL")]
        );
        let mut required: Vec<&str> = events["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        required.sort();
        assert_eq!(
            required,
            ["kind", "level", "message", "name", "timestamp"],
            "foxglove.Log's fields are always written, t_s unless non-finite"
        );
    }

    #[test]
    fn non_finite_values_are_left_out_and_read_back() {
        let sample = SensorSample {
            counter: 1,
            t_s: 0.001,
            values: PerSensor([Some(f64::NAN), Some(f64::INFINITY), None, Some(0.002)]),
        };
        let text = serde_json::to_string(&sample).unwrap();
        assert!(!text.contains("null"), "{text}");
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
        assert!(!text.contains("measured_m"), "{text}");
        let back: ActuatorStatusMsg = serde_json::from_str(&text).unwrap();
        assert!(back.measured_m.is_nan());
        // Formats 1 and 2 wrote null.
        let old: ActuatorStatusMsg = serde_json::from_str(
            r#"{"t_s":0,"measured_m":null,"state":0,"fault_code":0,"alive":0}"#,
        )
        .unwrap();
        assert!(old.measured_m.is_nan());

        let mut trip = EventMsg::new(f64::NAN, EventKind::Trip, Severity::Warning, "x");
        trip.value = Some(f64::INFINITY);
        let text = serde_json::to_string(&trip.to_json(0)).unwrap();
        assert!(!text.contains("null") && !text.contains("t_s"), "{text}");
        let back = EventMsg::from_json(serde_json::from_str(&text).unwrap()).unwrap();
        assert!(back.t_s.is_nan());
        assert_eq!(back.value, None);
    }

    #[test]
    fn can_data_base64_and_hex_are_checked() {
        assert_eq!(CanData::from_base64("").unwrap().len(), 0);
        assert_eq!(
            CanData::from_base64("AP8Q").unwrap().as_slice(),
            &[0x00, 0xFF, 0x10]
        );
        for bytes in 0..=8u8 {
            let data =
                CanData::from_slice(&(0..bytes).map(|b| b.wrapping_mul(37)).collect::<Vec<_>>())
                    .unwrap();
            let text = serde_json::to_string(&data).unwrap();
            let back: CanData = serde_json::from_str(&text).unwrap();
            assert_eq!(back, data, "{text}");
        }
        assert!(
            CanData::from_base64("AP8")
                .unwrap_err()
                .contains("not base64")
        );
        assert!(CanData::from_base64(&"A".repeat(16)).is_err(), "9+ bytes");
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
            r#"{"t_s":0,"id":1,"extended":false,"error":false,"dlc":1,"data":"*A==","direction":"rx"}"#,
        )
        .unwrap_err();
        assert!(err.to_string().contains("not base64"), "{err}");
    }

    #[test]
    fn log_levels_are_foxglove_s_and_map_back() {
        for (level, _) in LogLevel::ALL {
            assert_eq!(LogLevel::of(level.severity()), level);
            assert_eq!(LogLevel::try_from(u8::from(level)), Ok(level));
        }
        assert!(LogLevel::try_from(1).unwrap_err().contains("level 1"));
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
