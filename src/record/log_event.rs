//! `/events` in the shape of Foxglove's well-known `foxglove.Log` (`timestamp`, `level`, `message`,
//! `name`), so that Foxglove's Log panel shows a run's story with its levels, plus the fields of
//! rigd's [`EventMsg`] that a log has no place for (`t_s`, `kind`, and a trip's `channel`, `value`,
//! `threshold`, `action`, a state change's `state`), each left out when it does not apply.
//! `foxglove.Log`'s `file` and `line` are left out: an event comes from the bench, not a source line.

use rig_core::json_float;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::messages::{EventKind, EventMsg, Severity};

/// The `name` of every log rigd writes (the Log panel's node name).
pub const LOG_NAME: &str = "rigd";

/// `foxglove.Log`'s level: an integer, one of `foxglove.LogLevel`'s constants (UNKNOWN = 0,
/// DEBUG = 1, INFO = 2, WARNING = 3, ERROR = 4, FATAL = 5). rigd writes the last four.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(into = "u8", try_from = "u8")]
pub enum LogLevel {
    /// 2: a state change.
    Info = 2,
    /// 3: a trip whose action is `indicate`.
    Warning = 3,
    /// 4: a failed preflight, a trip whose action is `stop-run`.
    Error = 4,
    /// 5: an e-stop.
    Fatal = 5,
}

impl LogLevel {
    /// Every level rigd writes, with its `foxglove.LogLevel` name.
    pub const ALL: [(LogLevel, &'static str); 4] = [
        (LogLevel::Info, "INFO"),
        (LogLevel::Warning, "WARNING"),
        (LogLevel::Error, "ERROR"),
        (LogLevel::Fatal, "FATAL"),
    ];

    /// The level of an event of this severity.
    pub fn of(severity: Severity) -> Self {
        match severity {
            Severity::Info => LogLevel::Info,
            Severity::Warning => LogLevel::Warning,
            Severity::Error => LogLevel::Error,
            Severity::Critical => LogLevel::Fatal,
        }
    }

    /// The severity this level was written for.
    pub fn severity(self) -> Severity {
        match self {
            LogLevel::Info => Severity::Info,
            LogLevel::Warning => Severity::Warning,
            LogLevel::Error => Severity::Error,
            LogLevel::Fatal => Severity::Critical,
        }
    }
}

impl From<LogLevel> for u8 {
    fn from(level: LogLevel) -> u8 {
        level as u8
    }
}

impl TryFrom<u8> for LogLevel {
    type Error = String;
    fn try_from(value: u8) -> Result<Self, String> {
        LogLevel::ALL
            .into_iter()
            .map(|(level, _)| level)
            .find(|&level| level as u8 == value)
            .ok_or_else(|| format!("log level {value} is not one rigd writes (2 INFO to 5 FATAL)"))
    }
}

/// `foxglove.Log`'s enum form: a `oneOf` of numeric constants with their names as titles, which
/// Foxglove's schema parser reads as named constants.
impl JsonSchema for LogLevel {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "foxglove.LogLevel".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let alternatives: Vec<serde_json::Value> = LogLevel::ALL
            .iter()
            .map(|&(level, name)| serde_json::json!({"title": name, "const": level as u8}))
            .collect();
        schemars::json_schema!({
            "title": "foxglove.LogLevel",
            "description": "log level",
            "oneOf": alternatives,
        })
    }
}

/// `foxglove.Log`'s `timestamp`: a time as whole seconds and nanoseconds since the Unix epoch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LogTime {
    /// Whole seconds since the Unix epoch.
    pub sec: u64,
    /// Nanoseconds past `sec`, 0 to 999 999 999.
    #[schemars(range(max = 999_999_999))]
    pub nsec: u32,
}

impl LogTime {
    /// The time `ns` nanoseconds after the Unix epoch.
    pub fn from_ns(ns: u64) -> Self {
        LogTime {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// One `/events` message as written: a `foxglove.Log` with rigd's event fields beside it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LogEvent {
    /// When it happened: the message's MCAP `log_time`.
    pub timestamp: LogTime,
    /// How serious it is.
    pub level: LogLevel,
    /// What happened, for the technician.
    pub message: String,
    /// Who logged it: always `rigd`.
    pub name: String,
    /// Time of the event on the run time base, s (for a trip: when it tripped).
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    pub t_s: f64,
    /// What the event is about.
    pub kind: EventKind,
    /// For a state change: the state entered (e.g. `excitation`).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    #[schemars(with = "String")]
    pub state: Option<String>,
    /// For a trip: the channel.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    #[schemars(with = "String")]
    pub channel: Option<String>,
    /// For a trip: the value seen, in the channel's unit.
    #[serde(skip_serializing_if = "json_float::is_none_or_not_finite", default)]
    #[schemars(with = "f64")]
    pub value: Option<f64>,
    /// For a trip: the threshold crossed, in the channel's unit.
    #[serde(skip_serializing_if = "json_float::is_none_or_not_finite", default)]
    #[schemars(with = "f64")]
    pub threshold: Option<f64>,
    /// For a trip: the action taken (`indicate`, `stop-run`, `e-stop`).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    #[schemars(with = "String")]
    pub action: Option<String>,
}

impl LogEvent {
    /// The log of `event`, logged at `log_time_ns`.
    pub fn new(event: &EventMsg, log_time_ns: u64) -> Self {
        LogEvent {
            timestamp: LogTime::from_ns(log_time_ns),
            level: LogLevel::of(event.severity),
            message: event.text.clone(),
            name: LOG_NAME.to_string(),
            t_s: event.t_s,
            kind: event.kind,
            state: event.state.clone(),
            channel: event.channel.clone(),
            value: event.value,
            threshold: event.threshold,
            action: event.action.clone(),
        }
    }

    /// The event it was written for (its time is the message's `log_time`, kept beside it).
    pub fn into_event(self) -> Result<EventMsg, String> {
        Ok(EventMsg {
            t_s: self.t_s,
            kind: self.kind,
            severity: self.level.severity(),
            text: self.message,
            state: self.state,
            channel: self.channel,
            value: self.value.filter(|v| v.is_finite()),
            threshold: self.threshold.filter(|v| v.is_finite()),
            action: self.action,
        })
    }
}
