//! The recording fixture of the `record_*` tests and `benches/record.rs`: run metadata,
//! attachments and a deterministic synthetic run (1 kHz sensors, command and status, four raw
//! frames per millisecond, diagnostics at 10 Hz), and what reading it back must give.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rig_core::sample::PerSensor;
use rigd::record::*;

pub const T0_NS: u64 = 1_700_000_000_000_000_000;

/// A campaign folder holding one real recording of format 2, written by `rigd run --sim` before
/// format 3 (tests/fixtures/recording-format-2/README.md says how), relative to the repository.
pub const FORMAT_2_CAMPAIGN: &str = "tests/fixtures/recording-format-2";
/// Its recording.
pub const FORMAT_2_RUN: &str =
    "tests/fixtures/recording-format-2/runs/original/step-short/run-01.mcap";

pub fn meta() -> RunMetadata {
    RunMetadata {
        rig: RigInfo {
            name: "3WPG-3000".into(),
            tire_stiffness_n_per_m: 650_000.0,
            static_tire_load_n: 28_153.5,
            sample_rate_hz: 1000.0,
            control_rate_hz: 1000.0,
            can_interface: "vcan0".into(),
            bitrate_bps: 1_000_000,
        },
        variant: VariantInfo {
            name: "original".into(),
            parameters: BTreeMap::from([
                ("sprung_mass_kg".into(), "1100".into()),
                ("accumulator_volume_m3".into(), "0.0005".into()),
            ]),
        },
        excitation: ExcitationInfo {
            kind: "iso8608".into(),
            seed: Some(42),
            start_s: 1.0,
            duration_s: 10.0,
            pre_roll_s: 1.0,
            step_start_s: None,
            parameters: BTreeMap::from([("class".into(), "D".into())]),
        },
        run: RunInfo {
            campaign: "paper".into(),
            run_id: "original/road/run-01".into(),
            repeat_index: 1,
            t0_unix_ns: T0_NS,
        },
        software: SoftwareInfo {
            rigd_version: "0.1.0".into(),
            git_revision: Some("abc1234".into()),
            git_dirty: Some(false),
            build_profile: Some("release".into()),
        },
    }
}

pub fn attachments() -> Vec<AttachmentFile> {
    vec![
        AttachmentFile {
            name: "rig.toml".into(),
            media_type: "application/toml".into(),
            data: b"[rig]\nname = \"3WPG-3000\"\n".to_vec(),
        },
        AttachmentFile {
            name: "rig.dbc".into(),
            media_type: "text/plain".into(),
            data: b"VERSION \"\"\nBO_ 256 ActuatorCmd: 8 rigd\n".to_vec(),
        },
    ]
}

/// Everything of the synthetic run at millisecond `ms`, in write order.
pub fn items_at(ms: u64) -> Vec<RecordItem> {
    let t_s = ms as f64 * 1e-3;
    let log = T0_NS + ms * 1_000_000;
    let phase = 2.0 * std::f64::consts::PI * 1.5 * t_s;
    let mut items = Vec::with_capacity(8);
    for k in 0..4u32 {
        let id = [0x100, 0x180, 0x200, 0x201][k as usize];
        let data = [
            (ms & 0xFF) as u8,
            (ms >> 8) as u8,
            k as u8,
            0xA5,
            0,
            0,
            0,
            ms as u8 ^ 0x5A,
        ];
        items.push(RecordItem::Frame(
            log + u64::from(k) * 1000,
            CanFrameMsg {
                t_s: t_s + f64::from(k) * 1e-6,
                id,
                extended: false,
                error: false,
                dlc: 8,
                data: CanData::from_slice(&data).unwrap(),
                direction: if k == 0 { Direction::Tx } else { Direction::Rx },
            },
        ));
    }
    items.push(RecordItem::Sensor(
        log,
        SensorSample {
            counter: ms,
            t_s,
            values: PerSensor([
                Some(0.02 * phase.sin()),
                Some(-0.02 * (2.0 * std::f64::consts::PI * 1.5).powi(2) * phase.sin()),
                (ms % 500 != 7).then(|| 0.005 * phase.cos()),
                Some(0.001 * phase.sin()),
            ]),
        },
    ));
    items.push(RecordItem::Command(
        log,
        ActuatorCommandMsg {
            t_s,
            setpoint_m: 0.05 * phase.sin(),
            enable: true,
            mode: 1,
            alive: (ms % 16) as u8,
            tick: Some(ms),
        },
    ));
    items.push(RecordItem::Status(
        log + 300_000,
        ActuatorStatusMsg {
            t_s: t_s + 3e-4,
            measured_m: 0.05 * phase.sin() - 1e-5,
            state: 2,
            fault_code: 0,
            alive: (ms % 16) as u8,
        },
    ));
    if ms.is_multiple_of(100) {
        items.push(RecordItem::Diagnostics(
            log,
            DiagnosticsMsg {
                t_s,
                window_s: 0.1,
                tick_jitter_mean_us: 10.0,
                tick_jitter_p99_us: 50.0,
                tick_jitter_max_us: 90.0,
                late_ticks: 0,
                bus_load_pct: 43.0,
                frames_rx: 3 * ms,
                frames_tx: ms,
                rx_dropped: 0,
                sample_gaps: 0,
                error_frames: 0,
                unknown_ids: 0,
                recorder_dropped: 0,
            },
        ));
    }
    // The oil temperature at 10 Hz, warming by 0.01 degC a reading; one reading invalid.
    if ms % 100 == 50 {
        let value = (ms != 1250).then_some(20.0 + 0.01 * (ms / 100) as f64);
        items.push(RecordItem::Oil(log, OilTemperatureMsg::new(t_s, value)));
    }
    if ms.is_multiple_of(1000) {
        let mut ev = EventMsg::new(t_s, EventKind::StateChange, Severity::Info, "phase");
        ev.state = Some(format!("second-{}", ms / 1000));
        items.push(RecordItem::Event(log, ev));
    }
    items
}

/// A recorder of the fixture's run at `path`, its attachments written.
pub fn recorder_with_attachments(path: &Path) -> RunRecorder {
    let mut rec = RunRecorder::create(path, &meta()).unwrap();
    for a in attachments() {
        rec.attach(&a).unwrap();
    }
    rec
}

/// A recorder at `path` with the attachments and the synthetic run's milliseconds `0..ms`
/// written, not finished.
pub fn unfinished_run_with_attachments(path: &Path, ms: u64) -> RunRecorder {
    let mut rec = recorder_with_attachments(path);
    write_run(&mut rec, ms);
    rec
}

/// A recorder at `path` with the synthetic run's milliseconds `0..ms` written (no attachments),
/// not finished.
pub fn unfinished_run(path: &Path, ms: u64) -> RunRecorder {
    let mut rec = RunRecorder::create(path, &meta()).unwrap();
    write_run(&mut rec, ms);
    rec
}

/// The finished recording of the synthetic run's milliseconds `0..ms` at `path`, without
/// attachments.
pub fn recorded_run(path: &Path, ms: u64) -> PathBuf {
    unfinished_run(path, ms).finish().unwrap()
}

/// Writes milliseconds `0..ms` of the synthetic run.
pub fn write_run(rec: &mut RunRecorder, ms: u64) {
    for i in 0..ms {
        for item in items_at(i) {
            item.write_to(rec).unwrap();
        }
    }
}

/// The messages of the synthetic run's milliseconds `0..ms` that the reader gives back, sorted
/// into the recording's per-topic vectors.
#[derive(Default, Debug, PartialEq)]
pub struct Expected {
    pub frames: Vec<Stamped<CanFrameMsg>>,
    pub sensors: Vec<Stamped<SensorSample>>,
    pub commands: Vec<Stamped<ActuatorCommandMsg>>,
    pub statuses: Vec<Stamped<ActuatorStatusMsg>>,
    pub events: Vec<Stamped<EventMsg>>,
    pub diagnostics: Vec<Stamped<DiagnosticsMsg>>,
    pub oil_temperatures: Vec<Stamped<OilTemperatureMsg>>,
}

pub fn expected(ms: u64) -> Expected {
    let mut e = Expected::default();
    for i in 0..ms {
        for item in items_at(i) {
            match item {
                RecordItem::Frame(t, msg) => e.frames.push(stamped(t, msg)),
                RecordItem::Sensor(t, msg) => e.sensors.push(stamped(t, msg)),
                RecordItem::Command(t, msg) => e.commands.push(stamped(t, msg)),
                RecordItem::Status(t, msg) => e.statuses.push(stamped(t, msg)),
                RecordItem::Event(t, msg) => e.events.push(stamped(t, msg)),
                RecordItem::Diagnostics(t, msg) => e.diagnostics.push(stamped(t, msg)),
                RecordItem::Oil(t, msg) => e.oil_temperatures.push(stamped(t, msg)),
            }
        }
    }
    e
}

/// A message as the reader gives it back, with its log time.
pub fn stamped<T>(log_time_ns: u64, msg: T) -> Stamped<T> {
    Stamped { log_time_ns, msg }
}

pub fn actual(rec: &Recording) -> Expected {
    Expected {
        frames: rec.frames.clone(),
        sensors: rec.sensors.clone(),
        commands: rec.commands.clone(),
        statuses: rec.statuses.clone(),
        events: rec.events.clone(),
        diagnostics: rec.diagnostics.clone(),
        oil_temperatures: rec.oil_temperatures.clone(),
    }
}

/// [`assert_same`] on every topic of `got` and `want`, each named `<what>.<topic>`.
#[track_caller]
pub fn assert_same_messages(got: &Expected, want: &Expected, what: &str) {
    assert_same(&got.sensors, &want.sensors, &format!("{what}.sensors"));
    assert_same(&got.frames, &want.frames, &format!("{what}.frames"));
    assert_same(&got.commands, &want.commands, &format!("{what}.commands"));
    assert_same(&got.statuses, &want.statuses, &format!("{what}.statuses"));
    assert_same(&got.events, &want.events, &format!("{what}.events"));
    assert_same(
        &got.diagnostics,
        &want.diagnostics,
        &format!("{what}.diagnostics"),
    );
    assert_same(
        &got.oil_temperatures,
        &want.oil_temperatures,
        &format!("{what}.oil_temperatures"),
    );
}

/// `assert_eq!` for long message vectors: reports the lengths and the first difference only.
#[track_caller]
pub fn assert_same<T: PartialEq + std::fmt::Debug>(got: &[T], want: &[T], what: &str) {
    if let Some(i) = got.iter().zip(want).position(|(g, w)| g != w) {
        panic!(
            "{what}: first difference at {i}:\n got {:?}\nwant {:?}",
            got[i], want[i]
        );
    }
    assert_eq!(got.len(), want.len(), "{what}: lengths differ");
}
