//! The emulated actuator controller over the virtual bus, under paused time, commanded by the
//! test's own controller: enable and follow a ramp with the loop's lag, and fault on a command
//! silence (watchdog), on bad checksums, on stale alive counters, on an overtravel setpoint and on
//! EStop; faults latch until a reset with Enable = 0.

mod nodes_support;

use nodes_support::*;
use rig_core::protocol::{ActuatorMode, ActuatorState, EStop, EStopReason, FaultCode};
use sim_rig::bench::{BenchOptions, BenchReport, ServoParams};

#[tokio::test(start_paused = true)]
async fn starts_disabled_at_home_and_reports_at_the_control_rate() {
    let (mut h, mut ctl, mut seen) = started(BenchOptions::default());
    drive(&mut h, &mut ctl, &mut seen, 0.0, 0.5, |_| Send::Nothing).await;
    // One status per millisecond, t = 0 to 0.5 s inclusive.
    assert_eq!(seen.status.len(), 501);
    for (i, (t, s)) in seen.status.iter().enumerate() {
        assert!((t - i as f64 * 1e-3).abs() < 1e-9, "status {i} at {t} s");
        assert_eq!(s.state, ActuatorState::Disabled);
        assert_eq!(s.fault, FaultCode::None);
        assert_eq!(s.measured_position_mm, 0.0);
        assert_eq!(s.alive_counter, (i % 16) as u8);
    }
    let report = finish(h).await;
    assert_eq!(report.commands.accepted, 0);
    assert!(report.faults.is_empty());
}

#[tokio::test(start_paused = true)]
async fn enabled_it_follows_a_ramp_with_the_loops_lag() {
    let (mut h, mut ctl, mut seen, t_ramp) = enabled_at_home().await;
    // 0.2 m/s for 0.5 s: 100 mm, within the 1 m/s and 30 m/s^2 limits.
    let v_mm_per_s = 200.0;
    let setpoint = move |t: f64| (v_mm_per_s * (t - t_ramp)).clamp(0.0, 100.0);
    drive(&mut h, &mut ctl, &mut seen, t_ramp, t_ramp + 1.0, |t| {
        Send::Cmd(Cmd::enabled(setpoint(t)))
    })
    .await;

    let servo = ServoParams::default();
    let lag_mm = servo.ramp_lag_mm(v_mm_per_s * 1e-3); // 2 zeta v / omega = 1.485 mm
    assert!((lag_mm - 1.4854).abs() < 1e-3, "{lag_mm}");
    // Steady part of the ramp: from 0.15 s in (five loop time constants) to its end at 0.5 s.
    // The bench holds each setpoint over its tick: the lag is the loop's plus up to a tick's
    // travel (0.2 mm) either way, depending on whether the command of the same instant was
    // heard before the tick.
    let step_mm = v_mm_per_s * 1e-3;
    for (t, s) in seen
        .status
        .iter()
        .filter(|(t, _)| *t >= t_ramp + 0.15 && *t <= t_ramp + 0.5)
    {
        let lag = setpoint(*t) - s.measured_position_mm;
        assert!(
            lag > lag_mm - step_mm - 1e-3 && lag < lag_mm + step_mm + 1e-3,
            "at {t:.3} s the lag is {lag:.4} mm, the loop's is {lag_mm:.4} mm"
        );
        assert_eq!(s.state, ActuatorState::Enabled);
    }
    // And it settles on the final setpoint with the loop's small overshoot.
    let end = seen.status_at(t_ramp + 1.0);
    assert!((end.measured_position_mm - 100.0).abs() < 0.01, "{end:?}");
    let peak = seen
        .status
        .iter()
        .map(|(_, s)| s.measured_position_mm)
        .fold(f64::MIN, f64::max);
    assert!(peak < 100.0 + 0.1 * lag_mm, "overshoot to {peak} mm");

    let report = finish(h).await;
    assert!(report.faults.is_empty(), "{:?}", report.faults);
    assert_eq!(
        report.commands.refused_checksum + report.commands.refused_stale_alive,
        0
    );
    assert_eq!(report.commands.accepted, 1060);
}

#[tokio::test(start_paused = true)]
async fn the_watchdog_faults_20_ms_after_the_commands_stop_and_the_rod_holds() {
    let (mut h, mut ctl, mut seen, t1) = enabled_at_home().await;
    let setpoint = move |t: f64| 50.0 * (t - t1);
    drive(&mut h, &mut ctl, &mut seen, t1, t1 + 0.2, |t| {
        Send::Cmd(Cmd::enabled(setpoint(t)))
    })
    .await;
    let last_cmd_s = t1 + 0.199;
    drive(&mut h, &mut ctl, &mut seen, t1 + 0.2, t1 + 0.4, |_| {
        Send::Nothing
    })
    .await;

    let (t_fault, code) = seen.fault();
    assert_eq!(code, FaultCode::CommandWatchdog);
    let silent_ms = (t_fault - last_cmd_s) * 1e3;
    assert!(
        silent_ms > 20.0 && silent_ms <= 21.0 + 1e-6,
        "faulted {silent_ms} ms after the last command"
    );
    // Still enabled just before.
    assert_eq!(seen.status_at(t_fault - 1e-3).state, ActuatorState::Enabled);
    // Holds where it stopped, and keeps reporting.
    let held = seen.status_at(t_fault).measured_position_mm;
    for (_, s) in seen.status.iter().filter(|(t, _)| *t >= t_fault) {
        assert_eq!(s.state, ActuatorState::Fault);
        assert_eq!(s.fault, FaultCode::CommandWatchdog);
        assert_eq!(s.measured_position_mm, held);
    }
    assert!(seen.status.last().unwrap().0 >= t1 + 0.4 - 1e-9);
    let report = finish(h).await;
    assert_eq!(report.faults.len(), 1);
    assert_eq!(report.faults[0].code, "CommandWatchdog");
}

/// 100 ms from `from_s` of enabled commands at home, but for the milliseconds (counted from
/// `from_s`) in `bad_ms`, where `bad` (a frame the actuator must refuse) carries `setpoint_mm`.
async fn at_home_but(
    (h, ctl, seen): (&mut Harness, &mut Controller, &mut Observed),
    from_s: f64,
    bad_ms: &[u64],
    bad: fn(Cmd) -> Send,
    setpoint_mm: f64,
) {
    drive(h, ctl, seen, from_s, from_s + 0.1, |t| {
        let k = ((t - from_s) * 1e3).round() as u64;
        if bad_ms.contains(&k) {
            bad(Cmd::enabled(setpoint_mm))
        } else {
            Send::Cmd(Cmd::enabled(0.0))
        }
    })
    .await;
}

/// A kind of command frame the actuator must refuse, and what it does about it.
struct Refused {
    /// The frame.
    bad: fn(Cmd) -> Send,
    /// Milliseconds after the enable of the lone refused frames (then three in a row at 150 ms),
    /// and the setpoint they carry.
    lone_ms: &'static [u64],
    lone_setpoint_mm: f64,
    /// The fault after three in a row.
    code: FaultCode,
    /// Frames the report counts as refused for it, and how many it should count.
    refused: fn(&BenchReport) -> u64,
    count: u64,
    /// What the fault's detail says, and whether it faults at the third frame exactly.
    detail: Option<&'static str>,
    at_the_third: bool,
}

#[tokio::test(start_paused = true)]
async fn refused_frames_are_not_followed_and_three_in_a_row_fault() {
    let cases = [
        // Two bad frames among good ones, then a far setpoint in a bad frame.
        Refused {
            bad: Send::BadChecksum,
            lone_ms: &[20, 40, 41],
            lone_setpoint_mm: 5.0,
            code: FaultCode::BadChecksum,
            refused: |r| r.commands.refused_checksum,
            count: 6,
            detail: Some("checksum"),
            at_the_third: true,
        },
        // A repeated frame carrying a new setpoint.
        Refused {
            bad: Send::StaleAlive,
            lone_ms: &[30],
            lone_setpoint_mm: 1.0,
            code: FaultCode::StaleAliveCounter,
            refused: |r| r.commands.refused_stale_alive,
            count: 4,
            detail: None,
            at_the_third: false,
        },
    ];
    for case in cases {
        let (mut h, mut ctl, mut seen, t1) = enabled_at_home().await;
        let bench = (&mut h, &mut ctl, &mut seen);
        at_home_but(bench, t1, case.lone_ms, case.bad, case.lone_setpoint_mm).await;
        // Refused, not followed: the rod stays.
        assert_eq!(seen.first(ActuatorState::Fault), None);
        assert!(seen.stayed_home());
        // Now three in a row.
        let three = [50, 51, 52]; // 150..153 ms after the enable
        at_home_but(
            (&mut h, &mut ctl, &mut seen),
            t1 + 0.1,
            &three,
            case.bad,
            0.0,
        )
        .await;
        let (t_fault, code) = seen.fault();
        assert_eq!(code, case.code);
        if case.at_the_third {
            assert!(
                (t_fault - (t1 + 0.152)).abs() < 1.5e-3,
                "faulted at {t_fault}"
            );
        }
        let report = finish(h).await;
        assert_eq!((case.refused)(&report), case.count, "{:?}", case.code);
        if let Some(words) = case.detail {
            assert_first_fault_says(&report, words);
        }
    }
}

#[tokio::test(start_paused = true)]
async fn an_overtravel_setpoint_faults_and_the_rod_holds() {
    let (mut h, mut ctl, mut seen, t1) = enabled_at_home().await;
    // The travel is -290 to 290 mm; 295 mm still fits the DBC signal (+-300 mm).
    drive(&mut h, &mut ctl, &mut seen, t1, t1 + 0.1, |t| {
        let k = ((t - t1) * 1e3).round() as u64;
        Send::Cmd(Cmd::enabled(if k < 50 { 0.0 } else { 295.0 }))
    })
    .await;
    let (t_fault, code) = seen.fault();
    assert_eq!(code, FaultCode::StrokeLimit);
    assert!((t_fault - (t1 + 0.05)).abs() < 1.5e-3);
    assert!(seen.stayed_home());
    let report = finish(h).await;
    assert_first_fault_says(&report, "295.000 mm");
}

#[tokio::test(start_paused = true)]
async fn estop_faults_at_once_and_a_reset_needs_enable_off() {
    let (mut h, mut ctl, mut seen, t1) = enabled_at_home().await;
    let estop = EStop {
        reason: EStopReason::Operator,
        source_node: 1,
    }
    .encode(&h.protocol)
    .unwrap();
    drive(&mut h, &mut ctl, &mut seen, t1, t1 + 0.2, |t| {
        let k = ((t - t1) * 1e3).round() as u64;
        match k {
            100 => Send::Raw(estop),
            _ => Send::Cmd(Cmd::enabled((t - t1) * 50.0)),
        }
    })
    .await;
    let (t_fault, code) = seen.fault();
    assert_eq!(code, FaultCode::EStop);
    assert!((t_fault - (t1 + 0.1)).abs() < 1.5e-3);
    let held = seen.status_at(t_fault).measured_position_mm;
    assert!(held > 3.0, "it was moving: {held}");
    assert!(
        seen.status
            .iter()
            .filter(|(t, _)| *t >= t_fault)
            .all(|(_, s)| s.measured_position_mm == held)
    );

    // A reset with Enable still on is refused; with Enable off it clears the latch.
    let t2 = t1 + 0.2;
    drive(&mut h, &mut ctl, &mut seen, t2, t2 + 0.1, |t| {
        let k = ((t - t2) * 1e3).round() as u64;
        match k {
            10 => Send::Cmd(Cmd {
                fault_reset: true,
                ..Cmd::enabled(held)
            }),
            50 => Send::Cmd(Cmd {
                fault_reset: true,
                ..Cmd::disabled(held)
            }),
            _ => Send::Cmd(Cmd::disabled(held)),
        }
    })
    .await;
    assert_eq!(seen.status_at(t2 + 0.045).state, ActuatorState::Fault);
    let after = seen.status_at(t2 + 0.1);
    assert_eq!(
        (after.state, after.fault),
        (ActuatorState::Disabled, FaultCode::None)
    );
    // Enabled again where it stands.
    let t3 = t2 + 0.1;
    hold(
        &mut h,
        &mut ctl,
        &mut seen,
        t3,
        t3 + 0.05,
        Cmd::enabled(held),
    )
    .await;
    assert_eq!(seen.status_at(t3 + 0.05).state, ActuatorState::Enabled);
    let report = finish(h).await;
    assert_eq!(report.commands.estops, 1);
    assert_eq!(report.commands.resets, 1);
    assert_eq!(report.commands.resets_refused, 1);
}

#[tokio::test(start_paused = true)]
async fn an_enable_far_from_the_rod_is_refused_with_a_fault() {
    let (mut h, mut ctl, mut seen) = started(BenchOptions::default());
    hold(&mut h, &mut ctl, &mut seen, 0.0, 0.05, Cmd::disabled(0.0)).await;
    hold(&mut h, &mut ctl, &mut seen, 0.05, 0.1, Cmd::enabled(20.0)).await;
    let (_, code) = seen.fault();
    assert_eq!(code, FaultCode::FollowingError);
    assert_eq!(seen.first(ActuatorState::Enabled), None);
    let report = finish(h).await;
    assert_first_fault_says(&report, "enable refused");
}

#[tokio::test(start_paused = true)]
async fn hold_and_home_modes() {
    let (mut h, mut ctl, mut seen, t1) = enabled_at_home().await;
    drive(&mut h, &mut ctl, &mut seen, t1, t1 + 0.5, |t| {
        Send::Cmd(Cmd::enabled(((t - t1) * 100.0).min(20.0)))
    })
    .await;
    let at = seen.status_at(t1 + 0.5).measured_position_mm;
    assert!((at - 20.0).abs() < 0.01, "{at}");
    // Hold ignores the setpoint.
    let t2 = t1 + 0.5;
    drive(&mut h, &mut ctl, &mut seen, t2, t2 + 0.2, |_| {
        Send::Cmd(Cmd {
            mode: ActuatorMode::Hold,
            ..Cmd::enabled(-50.0)
        })
    })
    .await;
    assert!((seen.status_at(t2 + 0.2).measured_position_mm - at).abs() < 0.01);
    // Home ramps back at the rig's 0.02 m/s: 20 mm take 1 s.
    let t3 = t2 + 0.2;
    drive(&mut h, &mut ctl, &mut seen, t3, t3 + 1.5, |_| {
        Send::Cmd(Cmd {
            mode: ActuatorMode::Home,
            ..Cmd::enabled(0.0)
        })
    })
    .await;
    let half = seen.status_at(t3 + 0.5).measured_position_mm;
    assert!((half - 10.0).abs() < 0.2, "{half}");
    assert!(seen.status_at(t3 + 1.5).measured_position_mm.abs() < 0.01);
    let report = finish(h).await;
    assert!(report.faults.is_empty(), "{:?}", report.faults);
}
