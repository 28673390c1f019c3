//! One test per fault the emulated bench can show: each run ends with the actuator disabled at
//! a safe position, the right trip in `/events`, a closed and readable recording, and a failure
//! (exit code 1) whose reason says what happened.

mod support;

use rig_core::config::SensorRole;
use rig_core::protocol::FaultCode;
use rigd::record::{CanFrameMsg, Direction, EventKind, EventMsg, Recording, Stamped};
use rigd::run::{FailureKind, RunFailure};
use sim_rig::bench::{FaultKind, FaultPlan, Node};
use support::run::*;
use support::scratch;

/// When faults start, s (bench time is run time): 0.35 s preflight, 0.2 s enable, 1 s pre-roll
/// put the excitation's start at 1.55 s; 2.5 s is 0.95 s into it.
const FAULT_AT_S: f64 = 2.5;

/// What every fault test checks, given the trip kind expected; returns the recording.
fn check_failure(err: &RunFailure, trip_kind: &str, e_stop: bool) -> Recording {
    eprintln!("{err}");
    assert_eq!(err.kind, FailureKind::Trip, "{err}");
    assert_eq!(rigd::cli::exit::of_run_failure(err), 1);
    assert!(err.reason.contains(trip_kind), "{}", err.reason);
    let path = err.recording.as_ref().expect("a recording");
    let rec = Recording::open(path).unwrap();
    assert!(rec.is_complete(), "{}", rec.end);
    let trip = rec
        .events
        .iter()
        .find(|e| e.msg.kind == EventKind::Trip && e.msg.action.as_deref() != Some("indicate"))
        .unwrap_or_else(|| panic!("no stopping trip in /events: {:?}", rec.events));
    let expected_action = if e_stop { "e-stop" } else { "stop-run" };
    assert_eq!(
        trip.msg.action.as_deref(),
        Some(expected_action),
        "{:?}",
        trip.msg
    );
    let summary = err.summary.as_ref().unwrap();
    assert_eq!(
        summary
            .trips
            .iter()
            .find(|t| t.action >= rig_core::config::Action::StopRun)
            .unwrap()
            .kind
            .as_str(),
        trip_kind
    );
    // The last command disables.
    let last = rec.commands.last().unwrap();
    assert!(!last.msg.enable);
    if e_stop {
        // The EStop frame went out (id 1 is EStop in the DBC), unless rigd's own frames were
        // what failed.
        assert!(
            rec.events
                .iter()
                .any(|e| e.msg.state.as_deref() == Some("e-stop"))
        );
    } else {
        // A controlled stop: ramped home before disabling.
        assert!(last.msg.setpoint_m.abs() < 1e-9, "{:?}", last.msg);
    }
    rec
}

/// The actuator's last reported state and position, m.
fn last_status(rec: &Recording) -> (u8, f64) {
    let s = &rec.statuses.last().unwrap().msg;
    (s.state, s.measured_m)
}

const DISABLED: u8 = 0;
const FAULT: u8 = 2;

/// A road run with `faults`; its failure.
async fn failing_run(name: &str, faults: FaultPlan) -> RunFailure {
    let dir = scratch(name);
    let run = run_sim(request(&dir, "road", road_spec()), faults).await;
    run.result.unwrap_err()
}

/// How the actuator ends a faulted run, by its last status.
#[derive(Debug, Clone, Copy)]
enum Ends {
    /// Disabled back at home (within 1 mm).
    DisabledAtHome,
    /// Disabled, wherever it stopped.
    Disabled,
    /// Faulted and holding: the hydraulic lock keeps it where it stopped.
    Faulted,
    /// Not known: the actuator fell silent.
    Unknown,
}

/// One fault from [`FAULT_AT_S`] and what the run that meets it must show besides
/// [`check_failure`]'s common checks.
struct FaultCase {
    /// Scratch folder.
    name: &'static str,
    fault: FaultKind,
    /// The stopping trip's kind, and whether it e-stops.
    trip: &'static str,
    e_stop: bool,
    /// What the failure's reason names, if anything besides the trip.
    reason: Option<&'static str>,
    ends: Ends,
    /// This fault's own check, if it has one.
    check: Option<fn(&RunFailure, &Recording)>,
}

#[tokio::test(start_paused = true)]
async fn each_fault_stops_the_run_with_its_trip() {
    let cases = [
        FaultCase {
            name: "fault-loss",
            fault: FaultKind::FrameLoss {
                node: Node::Daq,
                probability: 0.05,
            },
            trip: "sample_loss",
            e_stop: false,
            reason: None,
            ends: Ends::DisabledAtHome,
            check: Some(|err, _| {
                assert!(err.summary.as_ref().unwrap().acquisition.gap_samples > 0);
            }),
        },
        FaultCase {
            name: "fault-frozen",
            fault: FaultKind::FrozenSensor {
                sensor: SensorRole::SuspensionDeflection,
            },
            trip: "sensor_frozen",
            e_stop: false,
            reason: Some("suspension_deflection"),
            ends: Ends::DisabledAtHome,
            check: None,
        },
        FaultCase {
            name: "fault-nan",
            fault: FaultKind::NanSensor {
                sensor: SensorRole::BodyAcceleration,
            },
            trip: "sensor_invalid",
            e_stop: false,
            reason: Some("body_acceleration"),
            ends: Ends::Disabled,
            check: None,
        },
        // A 150 mm compression of the tire spring: past its plausible +-100 mm, and past its
        // e-stop detector (below -80 mm), which must not fire on an implausible value.
        FaultCase {
            name: "fault-range",
            fault: FaultKind::OutOfRange {
                sensor: SensorRole::TireDeflection,
                value: -150.0,
            },
            trip: "sensor_out_of_range",
            e_stop: false,
            reason: Some("tire_deflection"),
            ends: Ends::Disabled,
            check: Some(|_, rec| {
                let e_stop = |e: &Stamped<EventMsg>| e.msg.action.as_deref() == Some("e-stop");
                assert!(!rec.events.iter().any(e_stop));
            }),
        },
        FaultCase {
            name: "fault-actuator",
            fault: FaultKind::ActuatorFault {
                code: FaultCode::HydraulicPressure,
            },
            trip: "actuator_fault",
            e_stop: true,
            reason: Some("HydraulicPressure"),
            ends: Ends::Faulted,
            // The EStop frame (id 1 in the DBC) went out.
            check: Some(|_, rec| {
                let sent = |f: &&Stamped<CanFrameMsg>| f.msg.direction == Direction::Tx;
                assert!(rec.frames.iter().filter(sent).any(|f| f.msg.id == 1));
            }),
        },
        FaultCase {
            name: "fault-silent-daq",
            fault: FaultKind::SilentNode { node: Node::Daq },
            trip: "sensor_timeout",
            e_stop: false,
            reason: None,
            ends: Ends::DisabledAtHome,
            check: None,
        },
        FaultCase {
            name: "fault-silent-actuator",
            fault: FaultKind::SilentNode {
                node: Node::Actuator,
            },
            trip: "actuator_status_missing",
            e_stop: true,
            reason: Some("never confirmed it is disabled"),
            ends: Ends::Unknown,
            check: None,
        },
        FaultCase {
            name: "fault-watchdog",
            fault: FaultKind::WatchdogTrip,
            trip: "actuator_fault",
            e_stop: true,
            reason: Some("CommandWatchdog"),
            ends: Ends::Faulted,
            check: None,
        },
    ];
    for case in cases {
        eprintln!("case {}: {:?}", case.name, case.fault);
        let err = failing_run(case.name, fault(FAULT_AT_S, case.fault)).await;
        let rec = check_failure(&err, case.trip, case.e_stop);
        if let Some(words) = case.reason {
            assert!(err.reason.contains(words), "{}", err.reason);
        }
        match case.ends {
            Ends::DisabledAtHome => {
                let (state, x) = last_status(&rec);
                assert_eq!(state, DISABLED);
                assert!(x.abs() < 0.001, "{x}");
            }
            Ends::Disabled => assert_eq!(last_status(&rec).0, DISABLED),
            Ends::Faulted => assert_eq!(last_status(&rec).0, FAULT),
            Ends::Unknown => {}
        }
        if let Some(check) = case.check {
            check(&err, &rec);
        }
    }
}

#[tokio::test(start_paused = true)]
async fn an_invalid_sensor_blocks_the_start() {
    // NaN from the bench's start: preflight sees it and the actuator is never enabled.
    let err = failing_run(
        "fault-preflight",
        fault(
            0.0,
            FaultKind::NanSensor {
                sensor: SensorRole::SprungDisplacement,
            },
        ),
    )
    .await;
    assert_eq!(err.kind, FailureKind::PreflightRefused, "{err}");
    assert_eq!(rigd::cli::exit::of_run_failure(&err), 1);
    assert!(
        err.reason.contains("sprung_displacement is invalid"),
        "{}",
        err.reason
    );
    let rec = Recording::open(err.recording.as_ref().unwrap()).unwrap();
    assert!(rec.is_complete());
    assert!(rec.commands.iter().all(|c| !c.msg.enable));
    assert!(
        rec.events
            .iter()
            .any(|e| e.msg.kind == EventKind::Error && e.msg.text.starts_with("preflight: sensor"))
    );
}

#[tokio::test(start_paused = true)]
async fn an_operator_stop_ramps_home() {
    let dir = scratch("fault-operator");
    let run = run_sim_stopped_at(request(&dir, "road", road_spec()), FAULT_AT_S).await;
    let err = run.result.unwrap_err();
    assert_eq!(err.kind, FailureKind::Cancelled, "{err}");
    assert!(err.reason.contains("operator"), "{}", err.reason);
    let rec = Recording::open(err.recording.as_ref().unwrap()).unwrap();
    assert!(rec.events.iter().any(|e| e.msg.kind == EventKind::Operator));
    let last = rec.commands.last().unwrap();
    assert!(!last.msg.enable && last.msg.setpoint_m == 0.0);
    let (state, x) = last_status(&rec);
    assert_eq!(state, DISABLED);
    assert!(x.abs() < 0.001, "{x}");
}

#[tokio::test(start_paused = true)]
async fn too_little_disk_space_blocks_the_start() {
    let dir = scratch("fault-disk");
    let mut req = request(&dir, "road", road_spec());
    let mut rig = (*req.rig).clone();
    rig.preflight.min_free_disk_mb = u64::MAX / 2;
    req.rig = std::sync::Arc::new(rig);
    let err = run_sim(req, FaultPlan::none()).await.result.unwrap_err();
    assert_eq!(err.kind, FailureKind::PreflightRefused, "{err}");
    assert!(
        err.reason.contains("disk:") && err.reason.contains("MB needed"),
        "{}",
        err.reason
    );
}

/// A 0.12 m sine at 1.2 Hz: 0.90 m/s and 6.8 m/s^2 at its peaks, within the rig's 1 m/s and
/// 30 m/s^2, and slow enough for the tire to stay within its limits.
fn fast_sine() -> rig_core::excitation::ExcitationSpec {
    toml::from_str(
        "kind = \"sine\"\namplitude_m = 0.12\nfrequency_hz = 1.2\nduration_s = 6.0\n\
         fade_in_s = 1.0\nfade_out_s = 1.0\n",
    )
    .unwrap()
}

/// A stop-run while the actuator moves at full speed: the stop decelerates the setpoint within
/// the actuator's acceleration limit before ramping home, so that the stop itself cannot trip
/// the following-error limit (which would escalate it to an e-stop) or overshoot.
#[tokio::test(start_paused = true)]
async fn an_operator_stop_at_full_speed_decelerates_then_ramps_home() {
    let dir = scratch("fault-operator-fast");
    // The excitation starts at 1.55 s; 3 half periods later (1.25 s, past the fade-in) the sine
    // crosses zero at its full velocity.
    let stop_at_s = 1.55 + 3.0 / (2.0 * 1.2);
    let run = run_sim_stopped_at(request(&dir, "sine", fast_sine()), stop_at_s).await;
    let err = run.result.unwrap_err();
    assert_eq!(err.kind, FailureKind::Cancelled, "{err}");
    let rec = Recording::open(err.recording.as_ref().unwrap()).unwrap();
    let trips: Vec<_> = rec
        .events
        .iter()
        .filter(|e| e.msg.kind == EventKind::Trip && e.msg.action.as_deref() != Some("indicate"))
        .map(|e| e.msg.text.clone())
        .collect();
    assert!(trips.is_empty(), "the stop tripped: {trips:?}");
    // The setpoint's velocity was near full speed when the stop came, and its acceleration never
    // exceeded the actuator's limit (a 1 ms difference quotient of a 1 kHz stream).
    let cmds: Vec<_> = rec.commands.iter().map(|c| &c.msg).collect();
    let mut peak_accel = 0.0f64;
    let mut speed_at_stop = 0.0f64;
    for w in cmds.windows(3) {
        let (dt1, dt2) = (w[1].t_s - w[0].t_s, w[2].t_s - w[1].t_s);
        if !(dt1 > 0.0 && dt2 > 0.0 && w.iter().all(|c| c.enable)) {
            continue;
        }
        let v1 = (w[1].setpoint_m - w[0].setpoint_m) / dt1;
        let v2 = (w[2].setpoint_m - w[1].setpoint_m) / dt2;
        if (w[1].t_s - stop_at_s).abs() < 0.002 {
            speed_at_stop = speed_at_stop.max(v1.abs());
        }
        if w[1].t_s > stop_at_s - 0.01 {
            peak_accel = peak_accel.max(((v2 - v1) / (0.5 * (dt1 + dt2))).abs());
        }
    }
    eprintln!(
        "speed at the stop {speed_at_stop:.3} m/s, peak acceleration after it {peak_accel:.1} m/s^2"
    );
    assert!(speed_at_stop > 0.8, "{speed_at_stop}");
    assert!(peak_accel <= 30.0 * 1.05, "{peak_accel}");
    let (state, x) = last_status(&rec);
    assert_eq!(state, DISABLED);
    assert!(x.abs() < 0.001, "{x}");
}
