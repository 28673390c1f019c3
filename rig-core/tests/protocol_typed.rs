//! The typed messages against the bench's DBC: known frames, checksums, and the errors a
//! live bus produces (unknown ids, wrong lengths, corrupted checksums).

use std::path::Path;

use rig_core::can::CanFrame;
use rig_core::protocol::*;

fn protocol() -> Protocol {
    Protocol::load(Path::new("../rig-configs/3wpg-3000.dbc")).expect("the bench DBC loads")
}

/// An enabling command, no fault reset.
fn enabled(position_setpoint_mm: f64, mode: ActuatorMode, alive_counter: u8) -> ActuatorCmd {
    ActuatorCmd {
        position_setpoint_mm,
        enable: true,
        fault_reset: false,
        mode,
        alive_counter,
    }
}

fn reading(channel: usize, value: Option<f64>) -> Reading {
    Reading { channel, value }
}

#[test]
fn the_bench_dbc_resolves_every_typed_message() {
    let p = protocol();
    assert_eq!(p.nodes(), ["Rigd", "Actuator", "Daq"]);
    assert_eq!(p.daq_frames().len(), 2);
    assert_eq!(p.daq_channels().len(), 4);
    assert_eq!(p.heartbeat_nodes(), vec![1, 2, 3]);
    assert_eq!(p.setpoint_range_mm(), (-300.0, 300.0));
    let estop = p.message_index(0x001, false).unwrap();
    assert_eq!(p.message_kind(estop), MessageKind::EStop);
    // The e-stop has the highest priority (lowest identifier) on the bus.
    assert!(p.messages().iter().all(|m| m.id >= 0x001));
}

#[test]
fn actuator_cmd_bytes_are_big_endian_with_the_crc_last() {
    let p = protocol();
    let cmd = enabled(-12.345, ActuatorMode::Position, 7);
    let f = cmd.encode(&p).unwrap();
    assert_eq!(f.id(), 0x100);
    // -12345 um as 24-bit two's complement, MSB first: FF CF C7.
    assert_eq!(&f.data()[..4], &[0xFF, 0xCF, 0xC7, 0x87]);
    assert_eq!(
        f.data()[4],
        crc8_sae_j1850(&[0x00, 0x01, 0xFF, 0xCF, 0xC7, 0x87])
    );
    assert_eq!(p.decode(&f).unwrap(), Decoded::ActuatorCmd(cmd));
}

#[test]
fn a_corrupted_command_fails_its_checksum() {
    let p = protocol();
    let cmd = enabled(100.0, ActuatorMode::Hold, 3);
    let f = cmd.encode(&p).unwrap();
    let mut data = f.data().to_vec();
    data[1] ^= 0x01;
    let bad = CanFrame::new_standard(f.id(), &data).unwrap();
    assert!(matches!(p.decode(&bad), Err(DecodeError::Checksum { .. })));
}

#[test]
fn setpoints_beyond_the_stroke_are_refused_not_clamped() {
    let p = protocol();
    let cmd = enabled(300.5, ActuatorMode::Position, 0);
    let err = cmd.encode(&p).unwrap_err();
    assert_eq!(
        err.to_string(),
        "message ActuatorCmd: signal PositionSetpoint = 300.5 is outside its range -300 to 300"
    );
    let nan = ActuatorCmd {
        position_setpoint_mm: f64::NAN,
        ..cmd
    };
    assert!(matches!(nan.encode(&p), Err(EncodeError::NotFinite { .. })));
    let counter = ActuatorCmd {
        position_setpoint_mm: 0.0,
        alive_counter: 16,
        ..cmd
    };
    assert!(matches!(
        counter.encode(&p),
        Err(EncodeError::OutOfRange { .. })
    ));
}

#[test]
fn actuator_status_round_trips() {
    let p = protocol();
    let s = ActuatorStatus {
        measured_position_mm: 299.999,
        state: ActuatorState::Fault,
        fault: FaultCode::CommandWatchdog,
        alive_counter: 15,
    };
    let f = s.encode(&p).unwrap();
    assert_eq!(f.id(), 0x110);
    assert_eq!(f.len(), 6);
    assert_eq!(p.decode(&f).unwrap(), Decoded::ActuatorStatus(s));
}

#[test]
fn daq_samples_carry_validity_and_the_shared_counter() {
    let p = protocol();
    let a = p.daq_channel("DaqSampleA", "SprungDisplacement").unwrap();
    let b = p.daq_channel("DaqSampleA", "BodyAcceleration").unwrap();
    let sample = DaqSample {
        frame: 0,
        sample_counter: 0xABCDEF,
        readings: vec![reading(b, None), reading(a, Some(-10.0))],
    };
    let f = sample.encode(&p).unwrap();
    assert_eq!(f.id(), 0x200);
    // Intel: counter EF CD AB, displacement -1000 = 18 FC, acceleration 0, validity bit 0 only.
    assert_eq!(f.data(), &[0xEF, 0xCD, 0xAB, 0x18, 0xFC, 0x00, 0x00, 0x01]);
    let Decoded::DaqSample(d) = p.decode(&f).unwrap() else {
        panic!("not a DAQ sample")
    };
    assert_eq!(d.sample_counter, 0xABCDEF);
    assert_eq!(d.readings, vec![reading(a, Some(-10.0)), reading(b, None)]);
    let missing = DaqSample {
        readings: vec![reading(a, Some(1.0))],
        ..sample.clone()
    };
    assert!(matches!(
        missing.encode(&p),
        Err(EncodeError::Readings { .. })
    ));
    let foreign = DaqSample {
        readings: vec![reading(a, Some(1.0)), reading(3, Some(1.0))],
        ..sample
    };
    assert!(matches!(
        foreign.encode(&p),
        Err(EncodeError::Readings { .. })
    ));
}

#[test]
fn heartbeats_estop_and_daq_status_round_trip() {
    let p = protocol();
    for node in [1, 2, 3] {
        let h = Heartbeat {
            node,
            state: NodeState::Operational,
        };
        let f = h.encode(&p).unwrap();
        assert_eq!(f.id(), 0x700 + u32::from(node));
        assert_eq!(f.data(), &[5]);
        assert_eq!(p.decode(&f).unwrap(), Decoded::Heartbeat(h));
    }
    assert_eq!(
        Heartbeat {
            node: 9,
            state: NodeState::BootUp
        }
        .encode(&p),
        Err(EncodeError::UnknownNode { node: 9 })
    );
    let e = EStop {
        reason: EStopReason::LimitDetector,
        source_node: 1,
    };
    let f = e.encode(&p).unwrap();
    assert_eq!((f.id(), f.data()), (0x001, &[2u8, 1][..]));
    assert_eq!(p.decode(&f).unwrap(), Decoded::EStop(e));
    let s = DaqStatus {
        state: DaqState::Sampling,
        dropped_samples: 513,
    };
    let f = s.encode(&p).unwrap();
    assert_eq!(f.data(), &[1, 0x01, 0x02]);
    assert_eq!(p.decode(&f).unwrap(), Decoded::DaqStatus(s));
}

#[test]
fn the_oil_temperature_round_trips_and_is_optional() {
    let p = protocol();
    assert_eq!(p.oil_temperature_range_c(), Some((-327.68, 327.67)));
    let hot = OilTemperature {
        temperature_c: Some(61.25),
    };
    let f = hot.encode(&p).unwrap();
    // 6125 = 0x17ED little-endian, then the valid bit.
    assert_eq!((f.id(), f.data()), (0x281, &[0xED, 0x17, 0x01][..]));
    assert_eq!(p.decode(&f).unwrap(), Decoded::OilTemperature(hot));
    let invalid = OilTemperature {
        temperature_c: None,
    };
    let f = invalid.encode(&p).unwrap();
    assert_eq!(f.data(), &[0, 0, 0]);
    assert_eq!(p.decode(&f).unwrap(), Decoded::OilTemperature(invalid));
    // Beyond the signal: refused, not clamped.
    assert!(
        OilTemperature {
            temperature_c: Some(400.0)
        }
        .encode(&p)
        .is_err()
    );

    // A DBC without the message (a bench without the sensor) loads; the typed message is
    // refused by name.
    let text = std::fs::read_to_string("../rig-configs/3wpg-3000.dbc").unwrap();
    let start = text.find("BO_ 641 DaqOilTemperature").unwrap();
    let end = start + text[start..].find("\n\n").unwrap();
    let without: String = text[..start].to_string() + &text[end..];
    let without: String = without
        .lines()
        .filter(|l| !l.contains(" 641 "))
        .collect::<Vec<_>>()
        .join("\n");
    let old = Protocol::from_dbc_str("old.dbc", &without).unwrap();
    assert_eq!(old.oil_temperature_range_c(), None);
    assert_eq!(
        invalid.encode(&old).unwrap_err().to_string(),
        "the DBC has no message DaqOilTemperature"
    );
    // Present with the wrong unit: refused by name.
    let kelvin = text.replace("\"degC\" Rigd", "\"K\" Rigd");
    assert_eq!(
        Protocol::from_dbc_str("x.dbc", &kelvin)
            .unwrap_err()
            .to_string(),
        "x.dbc: signal DaqOilTemperature.OilTemperature is needed by rigd but its unit is \"K\", \
         the code expects \"degC\""
    );
}

#[test]
fn bus_errors_are_typed() {
    let p = protocol();
    let unknown = CanFrame::new_standard(0x555, &[1, 2]).unwrap();
    assert_eq!(
        p.decode(&unknown),
        Err(DecodeError::UnknownId {
            id: 0x555,
            extended: false
        })
    );
    let ext = CanFrame::new_extended(0x100, &[0; 5]).unwrap();
    assert!(matches!(
        p.decode(&ext),
        Err(DecodeError::UnknownId { extended: true, .. })
    ));
    let short = CanFrame::new_standard(0x110, &[0; 5]).unwrap();
    assert_eq!(
        p.decode(&short).unwrap_err().to_string(),
        "message ActuatorStatus: 5 data bytes, the DBC says 6"
    );
    let bad_mode = CanFrame::new_standard(0x280, &[3, 0, 0]).unwrap();
    assert!(matches!(
        p.decode(&bad_mode),
        Err(DecodeError::UnknownValue { raw: 3, .. })
    ));
}

#[test]
fn alive_counter_is_sized_by_the_dbc() {
    let p = protocol();
    let mut c = ActuatorCmd::alive_counter(&p);
    assert_eq!(c.modulus(), 16);
    let mut m = AliveMonitor::new(c.modulus());
    assert_eq!(m.check(c.next()), AliveCheck::First);
    assert_eq!(m.check(c.next()), AliveCheck::Fresh { lost: 0 });
}

#[test]
fn a_dbc_lacking_what_the_code_needs_is_refused_by_name() {
    let text = std::fs::read_to_string("../rig-configs/3wpg-3000.dbc").unwrap();
    let refused = |from: &str, to: &str| {
        let dbc = text.replace(from, to);
        assert_ne!(dbc, text, "{from:?} is not in the DBC");
        Protocol::from_dbc_str("x.dbc", &dbc)
            .unwrap_err()
            .to_string()
    };
    let cases = [
        (
            " SG_ Checksum : 39|8@0+ (1,0) [0|255] \"\" Actuator\n",
            "",
            "x.dbc: signal ActuatorCmd.Checksum is needed by rigd but the DBC has none",
        ),
        (
            "VAL_ 256 Mode 0 \"Position\" 1 \"Hold\" 2 \"Home\" ;",
            "VAL_ 256 Mode 0 \"Position\" 1 \"Hold\" ;",
            "x.dbc: value \"Home\" of signal ActuatorCmd.Mode is needed by rigd but the signal's VAL_ table has no such name",
        ),
        (
            "SG_ FaultReset : 30|1@0+",
            "SG_ FaultReset : 29|1@0+",
            "x.dbc: message ActuatorCmd, signal Mode: overlaps signal FaultReset",
        ),
        (
            "BO_ 1 EStop: 2 Rigd",
            "BO_ 1800 EStop: 2 Rigd",
            "x.dbc: message EStop is needed by rigd but it must have the bus's highest priority, and ActuatorCmd (id 0x100) outranks or ties it",
        ),
        (
            "BA_ \"GenMsgSendType\" BO_ 256 0;",
            "BA_ \"GenMsgSendType\" BO_ 256 2;",
            "x.dbc: message ActuatorCmd: GenMsgSendType value Uint(2) is not an index of its 2 choices",
        ),
        (
            "BA_ \"GenMsgCycleTime\" BO_ 256 1;",
            "BA_ \"GenMsgCycleTime\" BO_ 256 -1;",
            "x.dbc: message ActuatorCmd: GenMsgCycleTime is not a whole number of milliseconds from 0 to 4294967295",
        ),
    ];
    for (from, to, error) in cases {
        assert_eq!(refused(from, to), error);
    }
    let err = refused("BO_ 256 ActuatorCmd: 5 Rigd", "BO_ 256 ActuatorCmd 5 Rigd");
    assert!(
        err.starts_with("x.dbc: DBC syntax error at line 21, column"),
        "{err}"
    );
    let missing = Protocol::load(Path::new("nope.dbc")).unwrap_err();
    assert!(
        missing
            .to_string()
            .starts_with("nope.dbc: cannot read the DBC: "),
        "{missing}"
    );
}
