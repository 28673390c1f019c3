//! `rigd import`'s core: the frames of one run's bus log (read by `rig_core::can::log`) turned into
//! the messages `rigd run` records, through the run's own decoding: `Protocol::decode`, the
//! acquisition `Assembler` (so `/sensors` is on the DAQ time base exactly as in a live run), the
//! status alive check, and the message types' own constructors (`CanFrameMsg::from_frame`,
//! `from_error`, `ActuatorStatusMsg::of`, `OilTemperatureMsg::new`). Pure: records in, record
//! items and counts out; `cli::import` reads the log and writes the recording.
//!
//! The run time base is found from the actuator commands ([`time_base`]): rigd sends one per
//! control tick from `t0` on, a tick never runs early, and the first with the enable bit set goes
//! out once the plan's enable time (the end of preflight, `PlanTimes::enable_s`) is reached; the
//! tighter of the two bounds this gives is `t0`, whether or not the capture started before the
//! run did, and a late tick (a stalled real-time loop) does not move it. Frames before `t0` are not
//! the run's and are counted, not recorded (as a live run drains what arrived before its start).
//!
//! What a live run records and an import cannot: `/diagnostics` (the control loop's jitter and the
//! bus load are not in a log; none are written) and the run's events (one event says the
//! recording was imported). A command's `tick` is the control tick nearest its log time; its
//! setpoint is the wire's (1 um resolution), where a live run records the setpoint it computed.

use std::time::Duration;

use rig_core::can::BusEvent;
use rig_core::can::log::{LogDirection, LogRecord};
use rig_core::config::RigConfig;
use rig_core::protocol::{
    ActuatorStatus, AliveCheck, AliveMonitor, DecodeError, Decoded, Protocol,
};

use crate::acquire::{AcquireStats, Assembler, ChannelMap};
use crate::record::{
    ActuatorCommandMsg, ActuatorStatusMsg, CanFrameMsg, Direction, EventKind, EventMsg,
    OilTemperatureMsg, RecordItem, Severity,
};

/// Why a log cannot be imported as a run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ImportError {
    /// No command with the enable bit: no run's time base can be found.
    #[error(
        "the log has no ActuatorCmd with Enable set: the run's enable phase is not in it, so its \
         time base cannot be found (was the capture of a run that passed preflight?)"
    )]
    NoEnable,
    /// The first enabled command comes before the plan's enable time after the log's start.
    #[error(
        "the first enabled ActuatorCmd (line {line}) is {at_ns} ns after the Unix epoch or the \
         log's start, earlier than the plan's enable time of {enable_ns} ns after the run's start \
         allows: not this plan's run"
    )]
    EnableTooEarly {
        /// Its line in the log.
        line: usize,
        /// Its time, ns.
        at_ns: u64,
        /// The plan's enable time, ns.
        enable_ns: u64,
    },
    /// The log has frames of several interfaces or channels and none was chosen.
    #[error(
        "the log has frames of several interfaces or channels ({}): choose one with --channel",
        .0.join(", ")
    )]
    SeveralChannels(Vec<String>),
    /// The chosen channel is not in the log.
    #[error("--channel {wanted}: not in the log, which has {}", .found.join(", "))]
    NoSuchChannel {
        /// The channel asked for.
        wanted: String,
        /// The channels the log has.
        found: Vec<String>,
    },
}

/// What the import counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct ImportCounts {
    /// Frames and error frames recorded on `/can/frames`.
    pub frames: u64,
    /// Of those, error frames.
    pub error_frames: u64,
    /// Frames of the chosen channel before the run's time base origin, not recorded.
    pub before_t0: u64,
    /// Frames of other channels than the chosen one, not recorded.
    pub other_channels: u64,
    /// Samples on `/sensors`.
    pub samples: u64,
    /// Commands on `/actuator/command`.
    pub commands: u64,
    /// Statuses on `/actuator/status` (those the alive check accepts, as in a live run).
    pub statuses: u64,
    /// Statuses with a stale alive counter, not recorded (as in a live run).
    pub stale_statuses: u64,
    /// Readings on `/oil_temperature`.
    pub oil_temperatures: u64,
    /// Frames whose id is not in the DBC.
    pub unknown_ids: u64,
    /// Frames in the DBC that do not decode (checksum, value table).
    pub decode_errors: u64,
}

/// A log, imported.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The messages to record, in the order a live run would record them.
    pub items: Vec<RecordItem>,
    /// What was counted.
    pub counts: ImportCounts,
    /// What acquisition counted (gaps, partial samples).
    pub acquisition: AcquireStats,
}

/// The channel whose frames are imported: `wanted`, or the log's only one.
pub fn choose_channel(records: &[LogRecord], wanted: Option<&str>) -> Result<String, ImportError> {
    let mut found: Vec<String> = Vec::new();
    for r in records {
        if !found.contains(&r.channel) {
            found.push(r.channel.clone());
        }
    }
    match wanted {
        Some(w) if found.iter().any(|c| c == w) => Ok(w.to_string()),
        Some(w) => Err(ImportError::NoSuchChannel {
            wanted: w.to_string(),
            found,
        }),
        None if found.len() > 1 => Err(ImportError::SeveralChannels(found)),
        None => Ok(found.pop().unwrap_or_default()),
    }
}

/// The run time base's origin, ns on the log's clock, from the ActuatorCmd frames of `channel`.
/// rigd sends one command per control tick from tick 0 (at `t0`) on; tick `k` runs at
/// `t0 + k period` or later, never earlier, and a tick missed in a stall is skipped, not made up
/// (`run::ticker`). Two bounds on `t0` follow, each at most `t0` late:
/// - command `i` of the log (counted from its first) is on tick `i` or a later one if the log
///   starts before the run did, so `t_i - i period >= t0`, equal for a tick that ran on time;
/// - the first command with Enable set went out once the run time had reached the plan's enable
///   time (the end of preflight): `t_e - enable_s >= t0`, late by that tick's lateness.
///
/// `t0` is the lesser: the first is tight when the capture began before the run (the stalls of a
/// real-time loop do not move it), the second when it began later (then the first is whole ticks
/// too late). In virtual time both are `t0` truncated as the log's times are.
pub fn time_base(
    records: &[LogRecord],
    channel: &str,
    protocol: &Protocol,
    enable_s: f64,
    control_rate_hz: f64,
) -> Result<u64, ImportError> {
    let period_ns = Duration::from_secs_f64(1.0 / control_rate_hz).as_nanos() as u64;
    let enable_ns = (enable_s * 1e9).round() as u64;
    let commands: Vec<(&LogRecord, bool)> = records
        .iter()
        .filter(|r| r.channel == channel)
        .filter_map(|r| match &r.event {
            BusEvent::Frame(f) => match protocol.decode(f) {
                Ok(Decoded::ActuatorCmd(c)) => Some((r, c.enable)),
                _ => None,
            },
            BusEvent::Error(_) => None,
        })
        .collect();
    let (first, _) = commands
        .iter()
        .find(|(_, enable)| *enable)
        .ok_or(ImportError::NoEnable)?;
    let enable_bound = first
        .time_ns
        .checked_sub(enable_ns)
        .ok_or(ImportError::EnableTooEarly {
            line: first.line,
            at_ns: first.time_ns,
            enable_ns,
        })?;
    let tick_bound = commands
        .iter()
        .enumerate()
        .filter_map(|(i, (r, _))| r.time_ns.checked_sub((i as u64).saturating_mul(period_ns)))
        .min();
    Ok(tick_bound.map_or(enable_bound, |t| t.min(enable_bound)))
}

/// Whether rigd sent a frame, when the log does not say: its commands, the EStop frame and its
/// own heartbeat.
fn sent_by_rigd(decoded: &Result<Decoded, DecodeError>, rig: &RigConfig) -> bool {
    match decoded {
        Ok(Decoded::ActuatorCmd(_)) | Ok(Decoded::EStop(_)) => true,
        Ok(Decoded::Heartbeat(h)) => h.node == rig.nodes.rigd,
        _ => false,
    }
}

/// The messages `rigd run` would have recorded from the frames of `channel` at or after `t0_ns`.
/// `note` is the text of the one event recorded (where the recording came from).
pub fn replay(
    records: &[LogRecord],
    channel: &str,
    protocol: &Protocol,
    rig: &RigConfig,
    map: ChannelMap,
    t0_ns: u64,
    note: String,
) -> Imported {
    let mut assembler = Assembler::new(map, rig.timing.sample_rate_hz);
    let mut status_alive = AliveMonitor::new(ActuatorStatus::alive_counter(protocol).modulus());
    let mut counts = ImportCounts::default();
    let rate_hz = rig.timing.control_rate_hz;
    // As the run's clock: the log time of a run time.
    let log_ns = |t_s: f64| t0_ns.saturating_add((t_s.max(0.0) * 1e9).round() as u64);
    let mut items = vec![RecordItem::Event(
        t0_ns,
        EventMsg::new(0.0, EventKind::Operator, Severity::Info, note),
    )];
    for r in records {
        if r.channel != channel {
            counts.other_channels += 1;
            continue;
        }
        if r.time_ns < t0_ns {
            counts.before_t0 += 1;
            continue;
        }
        let t = Duration::from_nanos(r.time_ns - t0_ns).as_secs_f64();
        let f = match &r.event {
            BusEvent::Error(e) => {
                counts.frames += 1;
                counts.error_frames += 1;
                items.push(RecordItem::Frame(r.time_ns, CanFrameMsg::from_error(t, e)));
                continue;
            }
            BusEvent::Frame(f) => f,
        };
        let decoded = protocol.decode(f);
        let direction = match r.direction {
            Some(LogDirection::Tx) => Direction::Tx,
            Some(LogDirection::Rx) => Direction::Rx,
            None if sent_by_rigd(&decoded, rig) => Direction::Tx,
            None => Direction::Rx,
        };
        counts.frames += 1;
        items.push(RecordItem::Frame(
            r.time_ns,
            CanFrameMsg::from_frame(t, f, direction),
        ));
        match decoded {
            Ok(Decoded::ActuatorStatus(s)) => match status_alive.check(s.alive_counter) {
                AliveCheck::Stale => counts.stale_statuses += 1,
                AliveCheck::Fresh { .. } | AliveCheck::First => {
                    counts.statuses += 1;
                    items.push(RecordItem::Status(
                        log_ns(t),
                        ActuatorStatusMsg::of(protocol, t, &s),
                    ));
                }
            },
            Ok(Decoded::DaqSample(d)) => {
                for s in assembler.push(&d, t) {
                    counts.samples += 1;
                    items.push(RecordItem::Sensor(log_ns(s.sample.t_s), s.sample));
                }
            }
            Ok(Decoded::OilTemperature(o)) => {
                counts.oil_temperatures += 1;
                items.push(RecordItem::Oil(
                    log_ns(t),
                    OilTemperatureMsg::new(t, o.temperature_c),
                ));
            }
            Ok(Decoded::ActuatorCmd(c)) => {
                counts.commands += 1;
                items.push(RecordItem::Command(
                    log_ns(t),
                    ActuatorCommandMsg {
                        t_s: t,
                        setpoint_m: c.position_setpoint_mm / 1000.0,
                        enable: c.enable,
                        mode: protocol.mode_raw(c.mode) as u8,
                        alive: c.alive_counter,
                        tick: Some((t * rate_hz).round() as u64),
                    },
                ));
            }
            Ok(_) => {}
            Err(DecodeError::UnknownId { .. }) => counts.unknown_ids += 1,
            Err(_) => counts.decode_errors += 1,
        }
    }
    if let Some(s) = assembler.flush() {
        counts.samples += 1;
        items.push(RecordItem::Sensor(log_ns(s.sample.t_s), s.sample));
    }
    Imported {
        items,
        counts,
        acquisition: assembler.stats(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rig_core::can::CanFrame;
    use rig_core::config::Rig;
    use rig_core::protocol::{ActuatorCmd, ActuatorMode};

    const T0: u64 = 1_700_000_000_000_000_000;

    /// The commands of a run at 1 kHz from `T0`, each tick 50 us late but for a stall: tick 340
    /// runs at 350.5 ms, enables (the enable time, 350 ms, has passed) and ticks 341 to 350 are
    /// skipped. Ticks `from..` only, as a capture begun late has them.
    fn commands(protocol: &Protocol, from: u64) -> Vec<LogRecord> {
        let mut out = Vec::new();
        for k in (from..400).filter(|k| !(341..=350).contains(k)) {
            let at_ns = if k == 340 {
                T0 + 350_500_000
            } else {
                T0 + k * 1_000_000 + 50_000
            };
            let frame = ActuatorCmd {
                position_setpoint_mm: 0.0,
                enable: k >= 340,
                fault_reset: false,
                mode: ActuatorMode::Hold,
                alive_counter: (k % 16) as u8,
            }
            .encode(protocol)
            .unwrap();
            out.push(LogRecord {
                line: out.len() + 1,
                time_ns: at_ns,
                channel: "can0".into(),
                event: BusEvent::Frame(frame),
                direction: None,
            });
        }
        out
    }

    #[test]
    fn the_time_base_is_the_least_late_tick_and_a_stall_does_not_move_it() {
        let rig = Rig::load(std::path::Path::new("rig-configs/3wpg-3000.toml")).unwrap();
        let p = &rig.protocol;
        let t0 = |records: &[LogRecord]| time_base(records, "can0", p, 0.35, 1000.0).unwrap();
        // The capture began before the run: the ticks on time give t0 within their 50 us.
        assert_eq!(t0(&commands(p, 0)), T0 + 50_000);
        // Begun after it: the first enabled command, 0.5 ms late.
        assert_eq!(t0(&commands(p, 100)), T0 + 500_000);
        // No enabled command, or one too early for the plan.
        assert_eq!(
            time_base(&commands(p, 0)[..300], "can0", p, 0.35, 1000.0),
            Err(ImportError::NoEnable)
        );
        let mut early = commands(p, 0);
        for r in &mut early {
            r.time_ns -= T0;
        }
        assert!(matches!(
            time_base(&early, "can0", p, 400.0, 1000.0),
            Err(ImportError::EnableTooEarly { line: 341, .. })
        ));
    }

    fn on(channel: &str) -> LogRecord {
        LogRecord {
            line: 1,
            time_ns: 0,
            channel: channel.to_string(),
            event: BusEvent::Frame(CanFrame::new_standard(0x123, &[]).unwrap()),
            direction: None,
        }
    }

    #[test]
    fn the_channel_is_the_only_one_or_the_one_asked_for() {
        assert_eq!(
            choose_channel(&[on("can0"), on("can0")], None).unwrap(),
            "can0"
        );
        let two = [on("can0"), on("can1")];
        assert_eq!(
            choose_channel(&two, None).unwrap_err().to_string(),
            "the log has frames of several interfaces or channels (can0, can1): choose one with \
             --channel"
        );
        assert_eq!(choose_channel(&two, Some("can1")).unwrap(), "can1");
        assert_eq!(
            choose_channel(&two, Some("can2")).unwrap_err(),
            ImportError::NoSuchChannel {
                wanted: "can2".into(),
                found: vec!["can0".into(), "can1".into()]
            }
        );
    }
}
