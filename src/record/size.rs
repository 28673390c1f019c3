//! The expected size of a run's recording, worked out before the run from the rig config's rates
//! and the DBC: an upper estimate, checked against `rig_core::limits::RECORDING_MB` and the free
//! disk before a run (`run::budget`).
//!
//! Each channel's messages per second are the rates the run engine records them at: every frame
//! on the bus (each DBC message at the rate the config gives it, as the bus load counts them) on
//! `/can/frames`, a sample per DAQ period on `/sensors`, a command and a status per control period,
//! an oil reading per `oil_temperature.period_ms` on `/oil_temperature` (when the bench has the
//! sensor), one `/diagnostics` a second. Each message is counted at the JSON size of a representative one
//! written by the channel's own serde type, with the widest numbers a run writes (17 significant
//! digits, 8 data bytes), plus its MCAP message record and its entry in the chunk's message
//! index. The chunks are zstd-compressed on disk and the estimate is not: a file is a fraction
//! of it (`tests/record_size.rs` measures how much).

use super::messages::{
    ActuatorCommandMsg, ActuatorStatusMsg, CanData, CanFrameMsg, DiagnosticsMsg, Direction,
    EventKind, EventMsg, OilTemperatureMsg, RecordMessage, Severity,
};
use rig_core::config::{RigConfig, bus_load};
use rig_core::protocol::Protocol;
use rig_core::sample::{PerSensor, SensorSample};

/// An MCAP message record around its data: opcode (1), record length (8), channel id (2),
/// sequence (4), log time (8), publish time (8).
const MESSAGE_RECORD_BYTES: u64 = 31;
/// A message's entry in its chunk's message index: log time and offset.
const MESSAGE_INDEX_BYTES: u64 = 16;
/// A chunk a second: its record, its message index records and its entry in the summary.
const CHUNK_BYTES_PER_S: f64 = 1024.0;
/// Header, schemas, channels, metadata records, statistics and footer, with room to spare.
const FIXED_BYTES: u64 = 64 * 1024;
/// `/events` of one run at most as the estimate counts them: the phase changes, preflight
/// problems and trips of a run are a few dozen.
const EVENTS_PER_RUN: u64 = 200;
/// `/diagnostics` messages a second.
const DIAGNOSTICS_HZ: f64 = 1.0;

/// A time on the run time base with as many digits as a run writes.
const WIDE_T_S: f64 = 1_234.567_890_123_456_7;
/// A value in SI units with 17 significant digits.
const WIDE_VALUE: f64 = -0.123_456_789_012_345_67;

/// How a run's recording grows, from the rig config's rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordingRate {
    /// Messages a second, every channel.
    pub messages_per_s: f64,
    /// Bytes a second before compression, every channel, record and index overhead included.
    pub bytes_per_s: f64,
}

impl RecordingRate {
    /// The rate of a run on `rig` with the frames of `protocol`.
    pub fn of(rig: &RigConfig, protocol: &Protocol) -> RecordingRate {
        let frames_hz: f64 = bus_load(rig, protocol)
            .messages
            .iter()
            .filter_map(|m| m.rate_hz)
            .sum();
        let control_hz = rig.timing.control_rate_hz;
        let oil_hz = rig
            .oil_temperature
            .as_ref()
            .map_or(0.0, |o| 1000.0 / f64::from(o.period_ms.max(1)));
        let channels = [
            (frames_hz, json_bytes(&wide_frame())),
            (rig.timing.sample_rate_hz, json_bytes(&wide_sample())),
            (control_hz, json_bytes(&wide_command())),
            (control_hz, json_bytes(&wide_status())),
            (DIAGNOSTICS_HZ, json_bytes(&wide_diagnostics())),
            (
                oil_hz,
                json_bytes(&OilTemperatureMsg::new(WIDE_T_S, Some(WIDE_VALUE))),
            ),
        ];
        let per_message = |json: u64| (json + MESSAGE_RECORD_BYTES + MESSAGE_INDEX_BYTES) as f64;
        RecordingRate {
            messages_per_s: channels.iter().map(|(hz, _)| hz).sum(),
            bytes_per_s: channels
                .iter()
                .map(|&(hz, json)| hz * per_message(json))
                .sum::<f64>()
                + CHUNK_BYTES_PER_S,
        }
    }

    /// The expected size of a recording spanning `run_s`, bytes (an upper estimate: before
    /// compression), its attached files not included.
    pub fn recording_bytes(&self, run_s: f64) -> u64 {
        let events = EVENTS_PER_RUN
            * (json_bytes(&wide_event()) + MESSAGE_RECORD_BYTES + MESSAGE_INDEX_BYTES);
        let streams = (self.bytes_per_s * run_s.max(0.0)).ceil();
        // Saturating: a run far beyond the bounds must still be refused, not wrap.
        let streams = if streams >= u64::MAX as f64 {
            u64::MAX
        } else {
            streams as u64
        };
        streams.saturating_add(events).saturating_add(FIXED_BYTES)
    }
}

/// A log time with as many digits as a real one.
const WIDE_LOG_TIME_NS: u64 = 1_700_000_000_123_456_789;

fn json_bytes<M: RecordMessage>(message: &M) -> u64 {
    serde_json::to_vec(&message.to_json(WIDE_LOG_TIME_NS)).map_or(0, |v| v.len() as u64)
}

fn wide_frame() -> CanFrameMsg {
    CanFrameMsg {
        t_s: WIDE_T_S,
        // The widest standard id; the bench's DBC has no extended ones.
        id: 0x7FF,
        extended: false,
        error: false,
        dlc: 8,
        data: CanData::from_slice(&[0xFF; 8]).unwrap_or_default(),
        direction: Direction::Rx,
    }
}

fn wide_sample() -> SensorSample {
    SensorSample {
        counter: u64::from(u32::MAX),
        t_s: WIDE_T_S,
        values: PerSensor([Some(WIDE_VALUE); 4]),
    }
}

fn wide_command() -> ActuatorCommandMsg {
    ActuatorCommandMsg {
        t_s: WIDE_T_S,
        setpoint_m: WIDE_VALUE,
        enable: true,
        mode: 255,
        alive: 255,
        tick: Some(u64::from(u32::MAX)),
    }
}

fn wide_status() -> ActuatorStatusMsg {
    ActuatorStatusMsg {
        t_s: WIDE_T_S,
        measured_m: WIDE_VALUE,
        state: 255,
        fault_code: u16::MAX,
        alive: 255,
    }
}

fn wide_diagnostics() -> DiagnosticsMsg {
    let count = u64::from(u32::MAX);
    DiagnosticsMsg {
        t_s: WIDE_T_S,
        window_s: WIDE_T_S,
        tick_jitter_mean_us: WIDE_T_S,
        tick_jitter_p99_us: WIDE_T_S,
        tick_jitter_max_us: WIDE_T_S,
        late_ticks: count,
        bus_load_pct: WIDE_VALUE,
        frames_rx: count,
        frames_tx: count,
        rx_dropped: count,
        sample_gaps: count,
        error_frames: count,
        unknown_ids: count,
        recorder_dropped: count,
    }
}

fn wide_event() -> EventMsg {
    EventMsg {
        channel: Some("suspension_deflection".into()),
        value: Some(WIDE_VALUE),
        threshold: Some(WIDE_VALUE),
        action: Some("stop-run".into()),
        state: Some("excitation".into()),
        ..EventMsg::new(WIDE_T_S, EventKind::Trip, Severity::Error, "x".repeat(160))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rig_core::config::Rig;

    #[test]
    fn the_bench_records_its_frames_samples_commands_and_statuses() {
        let rig = Rig::load(std::path::Path::new("rig-configs/3wpg-3000.toml")).unwrap();
        let rate = RecordingRate::of(&rig.config, &rig.protocol);
        // Frames: command, status and two DAQ frames at 1 kHz, DaqStatus and DaqOilTemperature
        // at 10 Hz, three heartbeats at 10 Hz; then a sample, a command and a status a
        // millisecond, an oil reading every 100 ms and one diagnostics message a second.
        let frames = 4.0 * 1000.0 + 2.0 * 10.0 + 3.0 * 10.0;
        assert_eq!(rate.messages_per_s, frames + 3.0 * 1000.0 + 10.0 + 1.0);
        // Each message at least its record and index entry, and under 400 bytes of JSON.
        let per_message = rate.bytes_per_s / rate.messages_per_s;
        assert!(
            (47.0 + 40.0..47.0 + 400.0).contains(&per_message),
            "{per_message}"
        );
        let ten_s = rate.recording_bytes(10.0);
        assert!(ten_s > (10.0 * rate.bytes_per_s) as u64, "{ten_s}");
        assert_eq!(rate.recording_bytes(f64::INFINITY), u64::MAX);
    }
}
