//! The DBC's cycle times against the rig config's rates: a message the config sends at a rate
//! (`message_rate_hz`) must be `GenMsgSendType` `Cyclic` with a `GenMsgCycleTime` of that period,
//! and an event message (`EStop`) must not be cyclic. The DBC's attributes are what cantools,
//! SavvyCAN or a vendor tool show an engineer; this keeps them true of the bench as configured.

use super::bus_load::message_rate_hz;
use super::rig::RigConfig;
use crate::protocol::{MessageKind, Protocol};

/// The send type of a message with a cycle time.
pub const CYCLIC: &str = "Cyclic";

/// Every disagreement between the DBC's cycle-time attributes and the config's rates, one line
/// per message (`ActuatorCmd: GenMsgCycleTime is 1 ms but timing.control_rate_hz = 2000 gives
/// 0.5 ms`); empty when they agree. Messages rigd has no typed form for are not checked.
pub fn cycle_time_mismatches(config: &RigConfig, protocol: &Protocol) -> Vec<String> {
    let mut problems = Vec::new();
    for (i, m) in protocol.messages().iter().enumerate() {
        let kind = protocol.message_kind(i);
        // The oil message of a DBC whose bench has no oil sensor is sent by no one.
        if kind == MessageKind::Other
            || (kind == MessageKind::OilTemperature && config.oil_temperature.is_none())
        {
            continue;
        }
        let send_type = m.send_type.as_deref().unwrap_or("(none)");
        let cycle = m
            .cycle_time_ms
            .map_or("not given".to_string(), |ms| format!("{ms} ms"));
        match message_rate_hz(config, kind) {
            Some(rate_hz) => {
                let period_ms = 1000.0 / rate_hz;
                if m.cycle_time_ms.map(f64::from) != Some(period_ms) {
                    problems.push(format!(
                        "{}: GenMsgCycleTime is {cycle} but {} gives {period_ms} ms",
                        m.name,
                        rate_source(kind, config)
                    ));
                }
                if send_type != CYCLIC {
                    problems.push(format!(
                        "{}: GenMsgSendType is {send_type}, expected {CYCLIC} (the config sends it every {period_ms} ms)",
                        m.name
                    ));
                }
            }
            None => {
                if m.cycle_time_ms.is_some() || send_type == CYCLIC {
                    problems.push(format!(
                        "{}: an event message, but the DBC gives GenMsgSendType {send_type} and GenMsgCycleTime {cycle}",
                        m.name
                    ));
                }
            }
        }
    }
    problems
}

/// The config key a message's rate comes from, with its value.
fn rate_source(kind: MessageKind, config: &RigConfig) -> String {
    let t = &config.timing;
    match kind {
        MessageKind::ActuatorCmd | MessageKind::ActuatorStatus => {
            format!("timing.control_rate_hz = {}", t.control_rate_hz)
        }
        MessageKind::DaqSample { .. } => format!("timing.sample_rate_hz = {}", t.sample_rate_hz),
        MessageKind::DaqStatus => {
            format!("timing.daq_status_period_ms = {}", t.daq_status_period_ms)
        }
        MessageKind::Heartbeat { .. } => {
            format!("timing.heartbeat_period_ms = {}", t.heartbeat_period_ms)
        }
        MessageKind::OilTemperature => format!(
            "oil_temperature.period_ms = {}",
            config.oil_temperature.as_ref().map_or(0, |o| o.period_ms)
        ),
        MessageKind::EStop | MessageKind::Other => "no rate".to_string(),
    }
}
