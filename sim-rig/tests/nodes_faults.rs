//! Injected faults, each seen on the virtual bus the way the hardware's would be: frame loss as
//! counter gaps, a frozen sensor as a repeated raw value while the counter advances, NaN as a
//! cleared validity bit, out-of-range as a plausible-range violation, a drive fault and a
//! watchdog trip in the actuator's status, a silent node as no frames at all.

mod nodes_support;

use nodes_support::*;
use rig_core::config::SensorRole;
use rig_core::protocol::{ActuatorState, FaultCode};
use sim_rig::bench::{BenchError, BenchOptions, Fault, FaultKind, FaultPlan, Node};

/// The bench's options with the one fault `fault` to inject.
fn one_fault(fault: Fault) -> BenchOptions {
    BenchOptions {
        faults: FaultPlan::none().with(fault),
        ..BenchOptions::default()
    }
}

/// The bench with `fault` injected, started.
fn started_with(fault: Fault) -> (Harness, Controller, Observed) {
    started(one_fault(fault))
}

#[tokio::test(start_paused = true)]
async fn frame_loss_shows_as_counter_gaps_on_that_node_only() {
    let p = 0.2;
    let (mut h, mut ctl, mut seen) = started_with(
        Fault::at(
            1.0,
            FaultKind::FrameLoss {
                node: Node::Daq,
                probability: p,
            },
        )
        .until(3.0),
    );
    drive(&mut h, &mut ctl, &mut seen, 0.0, 4.0, |_| Send::Nothing).await;
    let report = finish(h).await;
    for frame in 0..2 {
        let counters: Vec<u32> = seen
            .samples
            .iter()
            .filter(|(_, s)| s.frame == frame)
            .map(|(_, s)| s.sample_counter)
            .collect();
        // Strictly increasing, never repeated: lost frames leave gaps only.
        assert!(counters.windows(2).all(|w| w[1] > w[0]));
        let in_window = |lo: u32, hi: u32| counters.iter().filter(|&&c| c >= lo && c < hi).count();
        assert_eq!(in_window(0, 1000), 1000, "before the fault nothing is lost");
        assert_eq!(in_window(3000, 4001), 1001, "after it neither");
        // 2000 samples at p = 0.2: 1600 expected, SD sqrt(2000 p (1 - p)) = 17.9.
        let got = in_window(1000, 3000) as f64;
        assert!((got - 1600.0).abs() < 4.0 * 17.9, "{got} of 2000 arrived");
    }
    // The actuator's status is untouched: every alive counter in sequence.
    assert_eq!(seen.status.len(), 4001);
    assert!(
        seen.status
            .windows(2)
            .all(|w| (w[0].1.alive_counter + 1) % 16 == w[1].1.alive_counter)
    );
    // The DAQ does not know its frames were lost on the way: DroppedSamples stays 0.
    assert!(seen.daq_status.iter().all(|(_, s)| s.dropped_samples == 0));
    assert!(report.frames.lost_by_fault > 0);
}

#[tokio::test(start_paused = true)]
async fn a_frozen_sensor_repeats_its_raw_value_while_the_counter_advances() {
    let (mut h, mut ctl, mut seen) = started_with(
        Fault::at(
            0.5,
            FaultKind::FrozenSensor {
                sensor: SensorRole::BodyAcceleration,
            },
        )
        .until(1.5),
    );
    drive(&mut h, &mut ctl, &mut seen, 0.0, 2.0, |_| Send::Nothing).await;
    let acc = seen.channel(&h.protocol, channel_of(&h, SensorRole::BodyAcceleration));
    let sprung = seen.channel(&h.protocol, channel_of(&h, SensorRole::SprungDisplacement));
    let distinct = |lo: u32, hi: u32, v: &[(f64, u32, Option<f64>)]| {
        let mut x: Vec<i64> = v
            .iter()
            .filter(|(_, c, _)| *c >= lo && *c < hi)
            .map(|(_, _, v)| (v.unwrap() * 1e6).round() as i64)
            .collect();
        x.sort();
        x.dedup();
        x.len()
    };
    // Noise makes a live channel change; the frozen one holds one value for 1000 samples.
    assert!(distinct(0, 500, &acc) > 10);
    assert_eq!(distinct(500, 1500, &acc), 1);
    assert!(distinct(1500, 2001, &acc) > 10);
    assert!(
        distinct(500, 1500, &sprung) > 10,
        "the other channels live on"
    );
    let counters: Vec<u32> = acc.iter().map(|(_, c, _)| *c).collect();
    assert_eq!(counters, (0..=2000).collect::<Vec<_>>());
    finish(h).await;
}

#[tokio::test(start_paused = true)]
async fn a_nan_sensor_clears_its_validity_bit_and_reads_raw_zero() {
    let (mut h, mut ctl, mut seen) = started_with(Fault::at(
        0.3,
        FaultKind::NanSensor {
            sensor: SensorRole::TireDeflection,
        },
    ));
    drive(&mut h, &mut ctl, &mut seen, 0.0, 0.6, |_| Send::Nothing).await;
    let tire = seen.channel(&h.protocol, channel_of(&h, SensorRole::TireDeflection));
    for (_, c, v) in &tire {
        assert_eq!(v.is_none(), *c >= 300, "sample {c}: {v:?}");
    }
    // On the wire: TireDeflectionValid = 0 and the value field 0; its neighbour still valid.
    let (_, frame) = seen
        .sample_frames
        .iter()
        .rev()
        .find(|(_, f)| h.protocol.decode_signals(f).unwrap().message.name == "DaqSampleB")
        .unwrap();
    let signals = h.protocol.decode_signals(frame).unwrap();
    assert_eq!(signals.get("TireDeflectionValid"), Some(0.0));
    assert_eq!(signals.get("TireDeflection"), Some(0.0));
    assert_eq!(signals.get("SuspensionDeflectionValid"), Some(1.0));
    finish(h).await;
}

#[tokio::test(start_paused = true)]
async fn an_out_of_range_sensor_reads_beyond_its_plausible_range() {
    let (mut h, mut ctl, mut seen) = started_with(Fault::at(
        0.2,
        FaultKind::OutOfRange {
            sensor: SensorRole::SprungDisplacement,
            value: 325.0,
        },
    ));
    let plausible = h.rig.config.sensors[0].plausible_range;
    assert_eq!(h.rig.config.sensors[0].role, SensorRole::SprungDisplacement);
    drive(&mut h, &mut ctl, &mut seen, 0.0, 0.4, |_| Send::Nothing).await;
    let v = seen.channel(&h.protocol, channel_of(&h, SensorRole::SprungDisplacement));
    for (_, c, v) in &v {
        let v = v.expect("still flagged valid: the DAQ cannot know the sensor is misplaced");
        assert_eq!(!plausible.contains(v), *c >= 200, "sample {c}: {v}");
    }
    assert_eq!(v.last().unwrap().2, Some(325.0));
    finish(h).await;
}

#[tokio::test(start_paused = true)]
async fn an_out_of_range_value_the_dbc_cannot_carry_is_refused_at_start() {
    let rig = rig();
    let vbus = rig_core::can::VirtualBus::new(Default::default());
    let err = sim_rig::bench::spawn(
        vbus.connect("bench").unwrap(),
        &rig.config,
        std::sync::Arc::new(rig.protocol.clone()),
        original(),
        one_fault(Fault::at(
            0.0,
            FaultKind::OutOfRange {
                sensor: SensorRole::BodyAcceleration,
                value: 40.0,
            },
        )),
    )
    .unwrap_err();
    assert!(matches!(err, BenchError::Faults(_)), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("fault 0") && msg.contains("-32.768 to 32.767"),
        "{msg}"
    );
}

#[tokio::test(start_paused = true)]
async fn a_drive_fault_latches_in_the_status_and_the_rod_stops_following() {
    let (mut h, mut ctl, mut seen) = started_with(Fault::at(
        0.3,
        FaultKind::ActuatorFault {
            code: FaultCode::HydraulicPressure,
        },
    ));
    let t1 = enable(&mut h, &mut ctl, &mut seen, 0.0).await;
    drive(&mut h, &mut ctl, &mut seen, t1, 0.6, |t| {
        Send::Cmd(Cmd::enabled(40.0 * (t - t1)))
    })
    .await;
    let (t_fault, code) = seen.fault();
    assert_eq!(code, FaultCode::HydraulicPressure);
    assert!((t_fault - 0.3).abs() < 1e-9);
    let held = seen.status_at(0.3).measured_position_mm;
    assert!(held > 5.0);
    assert!(
        seen.status
            .iter()
            .filter(|(t, _)| *t >= 0.3)
            .all(|(_, s)| s.measured_position_mm == held)
    );
    // While the fault lasts a reset does not clear it.
    drive(&mut h, &mut ctl, &mut seen, 0.6, 0.7, |t| {
        let k = ((t - 0.6) * 1e3).round() as u64;
        Send::Cmd(if k == 10 {
            Cmd::reset()
        } else {
            Cmd::disabled(held)
        })
    })
    .await;
    assert_eq!(seen.status_at(0.7).state, ActuatorState::Fault);
    let report = finish(h).await;
    assert_eq!(report.faults[0].code, "HydraulicPressure");
    assert_eq!(
        report.commands.resets, 1,
        "reset, then raised again at once"
    );
}

#[tokio::test(start_paused = true)]
async fn a_silent_daq_sends_nothing_and_comes_back_with_a_counter_gap() {
    let (mut h, mut ctl, mut seen) =
        started_with(Fault::at(0.5, FaultKind::SilentNode { node: Node::Daq }).until(1.0));
    let daq_id = h.rig.config.nodes.daq;
    let act_id = h.rig.config.nodes.actuator;
    drive(&mut h, &mut ctl, &mut seen, 0.0, 1.5, |_| Send::Nothing).await;
    let silent = |t: f64| (0.5..1.0).contains(&t);
    assert!(!seen.samples.iter().any(|(t, _)| silent(*t)));
    assert!(!seen.daq_status.iter().any(|(t, _)| silent(*t)));
    assert!(
        !seen
            .heartbeats
            .iter()
            .any(|(t, b)| silent(*t) && b.node == daq_id)
    );
    // The actuator is not affected.
    assert!(
        seen.heartbeats
            .iter()
            .any(|(t, b)| silent(*t) && b.node == act_id)
    );
    assert_eq!(seen.status.len(), 1501);
    // The DAQ sampled on while silent: its counter resumes at 1000.
    let after = seen.samples.iter().find(|(t, _)| *t >= 1.0).unwrap();
    assert_eq!(after.1.sample_counter, 1000);
    let before = seen.samples.iter().rev().find(|(t, _)| *t < 0.5).unwrap();
    assert_eq!(before.1.sample_counter, 499);
    finish(h).await;
}

#[tokio::test(start_paused = true)]
async fn a_silent_actuator_sends_nothing_but_still_obeys() {
    let (mut h, mut ctl, mut seen) = started_with(Fault::at(
        0.2,
        FaultKind::SilentNode {
            node: Node::Actuator,
        },
    ));
    let act_id = h.rig.config.nodes.actuator;
    let t1 = enable(&mut h, &mut ctl, &mut seen, 0.0).await;
    drive(&mut h, &mut ctl, &mut seen, t1, 1.0, |t| {
        Send::Cmd(Cmd::enabled((20.0 * (t - t1)).min(10.0)))
    })
    .await;
    assert!(seen.status.iter().all(|(t, _)| *t < 0.2));
    assert!(
        !seen
            .heartbeats
            .iter()
            .any(|(t, b)| *t >= 0.2 && b.node == act_id)
    );
    // It moved the rod anyway: the sensors show the bench 10 mm up... on its way there.
    let sprung = seen.channel(&h.protocol, channel_of(&h, SensorRole::SprungDisplacement));
    assert!(sprung.last().unwrap().2.unwrap() > 5.0);
    let report = finish(h).await;
    assert!(report.faults.is_empty());
    assert!(report.frames.silenced > 0);
}

#[tokio::test(start_paused = true)]
async fn a_watchdog_trip_faults_the_enabled_actuator_20_ms_later() {
    let (mut h, mut ctl, mut seen) =
        started_with(Fault::at(0.3, FaultKind::WatchdogTrip).until(0.35));
    let t1 = enable(&mut h, &mut ctl, &mut seen, 0.0).await;
    hold(&mut h, &mut ctl, &mut seen, t1, 0.5, Cmd::enabled(0.0)).await;
    let (t_fault, code) = seen.fault();
    assert_eq!(code, FaultCode::CommandWatchdog);
    // The last command heard was at 0.299 s.
    let ms = (t_fault - 0.299) * 1e3;
    assert!(ms > 20.0 && ms <= 21.0 + 1e-6, "{ms} ms");
    // Latched after the receive path recovered.
    assert_eq!(seen.status_at(0.5).state, ActuatorState::Fault);
    let report = finish(h).await;
    assert_eq!(report.commands.unheard, 50);
}
