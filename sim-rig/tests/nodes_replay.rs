//! The bench replayed from its input trace gives the frames the live bench sent, bit for bit:
//! the property the two-process SocketCAN test (tests/vcan) rests on when it checks a real-time
//! run against the model whatever the timing was. Driven here on the virtual bus with commands
//! that exercise every input path: enable, a moving setpoint, refused commands (checksum, alive
//! counter), a silence the watchdog trips on, a fault reset, noise frames, and a sensor fault.

mod nodes_support;

use std::path::PathBuf;
use std::sync::Arc;

use nodes_support::*;
use rig_core::can::CanFrame;
use rig_core::config::SensorRole;
use sim_rig::bench::replay::replay;
use sim_rig::bench::trace::{TRACE_FORMAT, Trace, TraceStart, TraceWriter};
use sim_rig::bench::{BenchOptions, Fault, FaultKind, FaultPlan};
use sim_rig::model::Form;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sim-rig-replay-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("trace.jsonl")
}

fn options() -> BenchOptions {
    BenchOptions {
        noise_seed: 11,
        faults: FaultPlan::none().with(
            Fault::at(
                0.30,
                FaultKind::FrozenSensor {
                    sensor: SensorRole::BodyAcceleration,
                },
            )
            .until(0.35),
        ),
        ..BenchOptions::default()
    }
}

fn start_line() -> TraceStart {
    TraceStart {
        format: TRACE_FORMAT,
        sim_rig_version: "test".into(),
        rig_config: RIG.into(),
        suspension: ORIGINAL.into(),
        rig_config_sha256: String::new(),
        suspension_sha256: String::new(),
        sample_rate_hz: rig().config.timing.sample_rate_hz,
        form: Form::Physical,
        noise_seed: 11,
        faults: vec!["--freeze=body-acceleration@0.30..0.35".into()],
    }
}

#[tokio::test(start_paused = true)]
async fn a_replay_of_the_trace_sends_the_live_frames_bit_for_bit() {
    let path = scratch("live");
    let trace = TraceWriter::create(&path, start_line()).unwrap();
    let (mut h, mut ctl, mut seen) = started_traced(options(), Some(trace));
    let t = enable(&mut h, &mut ctl, &mut seen, 0.0).await;
    let noise = CanFrame::new_standard(0x5A5, &[1, 2, 3]).unwrap();
    drive(&mut h, &mut ctl, &mut seen, t, 0.4, |t_s| {
        let k = (t_s * 1000.0).round() as u64;
        let cmd = Cmd::enabled(20.0 * (2.0 * std::f64::consts::PI * 2.0 * t_s).sin());
        match k % 50 {
            7 => Send::BadChecksum(cmd),
            13 => Send::StaleAlive(cmd),
            21 => Send::Raw(noise),
            _ => Send::Cmd(cmd),
        }
    })
    .await;
    // A silence longer than the watchdog: the actuator faults, then a reset and a new enable.
    drive(&mut h, &mut ctl, &mut seen, 0.4, 0.45, |_| Send::Nothing).await;
    drive(&mut h, &mut ctl, &mut seen, 0.45, 0.5, |_| {
        Send::Cmd(Cmd::reset())
    })
    .await;
    hold(&mut h, &mut ctl, &mut seen, 0.5, 0.55, Cmd::disabled(0.0)).await;
    hold(&mut h, &mut ctl, &mut seen, 0.55, 0.7, Cmd::enabled(5.0)).await;
    let live = finish(h).await;
    assert_eq!(live.trace_error, None);
    assert!(live.commands.refused_checksum > 0 && live.commands.refused_stale_alive > 0);
    assert!(
        !live.faults.is_empty(),
        "the watchdog tripped: {:?}",
        live.faults
    );

    let trace = Trace::read(&path).unwrap();
    assert!(trace.frames.iter().any(|f| f.frame == noise));
    let rig = rig();
    let replayed = replay(
        &rig.config,
        Arc::new(rig.protocol.clone()),
        &original(),
        options(),
        &trace,
    )
    .unwrap();
    let frames: Vec<CanFrame> = replayed.frames.iter().map(|(_, f)| *f).collect();
    // The live bench's last tick may have sent frames that arrived after the test's last look.
    assert!(seen.frames.len() > 1000, "{} frames", seen.frames.len());
    assert!(
        frames.len() >= seen.frames.len(),
        "replay {} frames, live {}",
        frames.len(),
        seen.frames.len()
    );
    let first_difference = frames.iter().zip(&seen.frames).position(|(r, l)| r != l);
    assert_eq!(
        first_difference, None,
        "replay and live differ at that frame"
    );
    assert_eq!(replayed.report.commands, live.commands);
    assert_eq!(replayed.report.faults, live.faults);
    assert_eq!(replayed.report.samples, live.samples);
}

#[tokio::test(start_paused = true)]
async fn a_replay_with_another_noise_seed_differs() {
    // The comparison above is not vacuous: the replay depends on what the trace says.
    let path = scratch("seed");
    let trace = TraceWriter::create(&path, start_line()).unwrap();
    let (mut h, mut ctl, mut seen) = started_traced(options(), Some(trace));
    enable(&mut h, &mut ctl, &mut seen, 0.0).await;
    finish(h).await;
    let trace = Trace::read(&path).unwrap();
    let rig = rig();
    let other = BenchOptions {
        noise_seed: 12,
        ..options()
    };
    let replayed = replay(
        &rig.config,
        Arc::new(rig.protocol.clone()),
        &original(),
        other,
        &trace,
    )
    .unwrap();
    let frames: Vec<CanFrame> = replayed.frames.iter().map(|(_, f)| *f).collect();
    assert!(frames.iter().zip(&seen.frames).any(|(r, l)| r != l));
}
