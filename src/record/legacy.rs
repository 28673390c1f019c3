//! Recordings written before format 3, read back into today's message types. Formats 1 and 2
//! differ from format 3 in two channels only: `/can/frames` held its data bytes as an uppercase
//! hex string, and `/events` was a flat `rigd.Event` (`severity` by name, every optional field
//! present, `null` when absent). Their other channels read with today's types: `null` where a
//! float was non-finite reads back as NaN or `None` ([`rig_core::json_float`]), and format 1's
//! `/sensors` names are aliases in `rig_core::sample`.

use rig_core::json_float;
use serde::{Deserialize, Deserializer};

use super::messages::{CanData, CanFrameMsg, Direction, EventKind, EventMsg, Severity};

/// The first format that writes base64 frame data and `foxglove.Log` events.
pub const FOXGLOVE_FORMAT: u32 = 3;

/// A `/can/frames` message of format 1 or 2.
pub fn frame(data: &[u8]) -> Result<CanFrameMsg, String> {
    let f: FrameV2 = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    Ok(CanFrameMsg {
        t_s: f.t_s,
        id: f.id,
        extended: f.extended,
        error: f.error,
        dlc: f.dlc,
        data: f.data.0,
        direction: f.direction,
    })
}

/// An `/events` message of format 1 or 2.
pub fn event(data: &[u8]) -> Result<EventMsg, String> {
    let e: EventV2 = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    Ok(EventMsg {
        t_s: e.t_s,
        kind: e.kind,
        severity: e.severity,
        text: e.text,
        state: e.state,
        channel: e.channel,
        value: e.value,
        threshold: e.threshold,
        action: e.action,
    })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameV2 {
    #[serde(deserialize_with = "json_float::or_nan")]
    t_s: f64,
    id: u32,
    extended: bool,
    error: bool,
    dlc: u8,
    data: HexData,
    direction: Direction,
}

/// CAN data as hex (`"DEADBEEF"`).
struct HexData(CanData);

impl<'de> Deserialize<'de> for HexData {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = <std::borrow::Cow<'de, str>>::deserialize(deserializer)?;
        CanData::from_hex(&text)
            .map(HexData)
            .map_err(serde::de::Error::custom)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EventV2 {
    #[serde(deserialize_with = "json_float::or_nan")]
    t_s: f64,
    kind: EventKind,
    severity: Severity,
    text: String,
    state: Option<String>,
    channel: Option<String>,
    value: Option<f64>,
    threshold: Option<f64>,
    action: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_two_frames_and_events_read_back() {
        let f = frame(
            br#"{"t_s":0.5,"id":256,"extended":false,"error":false,"dlc":4,"data":"DEADbeef","direction":"tx"}"#,
        )
        .unwrap();
        assert_eq!(f.data.as_slice(), &[0xDE, 0xAD, 0xBE, 0xEF]);
        assert_eq!(f.direction, Direction::Tx);
        let err = frame(
            br#"{"t_s":0,"id":1,"extended":false,"error":false,"dlc":1,"data":"G0","direction":"rx"}"#,
        )
        .unwrap_err();
        assert!(err.contains("non-hex"), "{err}");
        let e = event(
            br#"{"t_s":null,"kind":"trip","severity":"critical","text":"stroke","state":null,"channel":"x","value":0.101,"threshold":null,"action":"e-stop"}"#,
        )
        .unwrap();
        assert!(e.t_s.is_nan());
        assert_eq!(e.severity, Severity::Critical);
        assert_eq!((e.value, e.threshold), (Some(0.101), None));
        assert_eq!(e.action.as_deref(), Some("e-stop"));
    }
}
