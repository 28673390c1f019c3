//! Property tests of the codec over every message and signal of the bench DBC: physical values
//! round-trip exactly through encode and decode, the typed messages round-trip, and the decoder
//! never panics whatever frame it is fed.

use std::path::Path;
use std::sync::OnceLock;

use proptest::prelude::*;
use rig_core::can::CanFrame;
use rig_core::protocol::*;

fn protocol() -> &'static Protocol {
    static P: OnceLock<Protocol> = OnceLock::new();
    P.get_or_init(|| Protocol::load(Path::new("../rig-configs/3wpg-3000.dbc")).unwrap())
}

/// Raw values a signal may take: its bits' range, narrowed to the DBC's [min|max].
fn allowed_raw(s: &SignalDef) -> (i64, i64) {
    let (mut lo, mut hi) = s.raw_range();
    let to_raw = |v: f64| (v - s.offset) / s.factor;
    if let (Some(min), Some(max)) = (s.min, s.max) {
        let (a, b) = (to_raw(min), to_raw(max));
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        lo = lo.max(a.ceil() as i64);
        hi = hi.min(b.floor() as i64);
    }
    (lo, hi)
}

fn raw_strategy(s: &SignalDef) -> BoxedStrategy<i64> {
    let (lo, hi) = allowed_raw(s);
    prop_oneof![Just(lo), Just(hi), Just(0i64.clamp(lo, hi)), lo..=hi].boxed()
}

/// A message index and raw values for all its signals.
fn message_values() -> impl Strategy<Value = (usize, Vec<i64>)> {
    let p = protocol();
    (0..p.messages().len()).prop_flat_map(|i| {
        let raws: Vec<BoxedStrategy<i64>> = protocol().messages()[i]
            .signals
            .iter()
            .map(raw_strategy)
            .collect();
        (Just(i), raws)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn every_signal_of_every_message_round_trips((index, raws) in message_values()) {
        let p = protocol();
        let m = &p.messages()[index];
        let values: Vec<(&str, f64)> = m.signals.iter().zip(&raws).map(|(s, &r)| (s.name.as_str(), s.physical(r))).collect();
        let frame = p.encode_signals(&m.name, &values).unwrap();
        prop_assert_eq!(frame.id(), m.id);
        prop_assert_eq!(frame.len(), m.dlc);
        let decoded = p.decode_signals(&frame).unwrap();
        prop_assert_eq!(&decoded.message.name, &m.name);
        for ((name, sent), got) in values.iter().zip(&decoded.values) {
            prop_assert_eq!(sent.to_bits(), got.to_bits(), "{}.{}", m.name, name);
        }
        // Decoding then encoding again gives the same bytes.
        let again: Vec<(&str, f64)> = decoded.iter().map(|(s, v)| (s.name.as_str(), v)).collect();
        prop_assert_eq!(p.encode_signals(&m.name, &again).unwrap(), frame);
    }

    #[test]
    fn values_between_steps_round_to_the_nearest_step(index in 0..protocol().messages().len(), frac in -0.49f64..0.49) {
        let p = protocol();
        let m = &p.messages()[index];
        let values: Vec<(&str, f64)> = m.signals.iter().map(|s| {
            let (lo, hi) = allowed_raw(s);
            // Off-grid on both sides of an inner step, or above the lowest one for a flag.
            let (raw, frac) = if hi - lo >= 2 { (lo + (hi - lo) / 2, frac) } else { (lo, frac.abs()) };
            (s.name.as_str(), s.physical(raw) + frac * s.factor)
        }).collect();
        let frame = p.encode_signals(&m.name, &values).unwrap();
        let decoded = p.decode_signals(&frame).unwrap();
        for ((_, sent), (s, got)) in values.iter().zip(decoded.iter()) {
            prop_assert!((sent - got).abs() <= 0.5 * s.factor.abs() * (1.0 + 1e-9));
        }
    }

    #[test]
    fn values_outside_a_signal_range_are_refused(index in 0..protocol().messages().len(), which in any::<prop::sample::Index>(), above in any::<bool>()) {
        let p = protocol();
        let m = &p.messages()[index];
        let k = which.index(m.signals.len());
        let (lo, hi) = m.signals[k].physical_range();
        let values: Vec<(&str, f64)> = m.signals.iter().enumerate().map(|(j, s)| {
            let v = if j != k { s.physical(allowed_raw(s).0) }
                else if above { hi + s.factor.abs() } else { lo - s.factor.abs() };
            (s.name.as_str(), v)
        }).collect();
        let is_out_of_range = matches!(p.encode_signals(&m.name, &values), Err(EncodeError::OutOfRange { .. }));
        prop_assert!(is_out_of_range);
    }

    #[test]
    fn the_decoder_never_panics(id in prop_oneof![0u32..0x800, Just(0x100u32), Just(0x110), Just(0x200), Just(0x701)], extended in any::<bool>(), data in prop::collection::vec(any::<u8>(), 0..=8)) {
        let p = protocol();
        let frame = CanFrame::new(id, extended, &data).unwrap();
        let _ = p.decode(&frame);
        let _ = p.decode_signals(&frame);
    }

    #[test]
    fn frames_of_known_ids_and_right_length_decode_or_fail_cleanly(index in 0..protocol().messages().len(), data in prop::collection::vec(any::<u8>(), 8)) {
        let p = protocol();
        let m = &p.messages()[index];
        let frame = CanFrame::new(m.id, m.extended, &data[..m.dlc]).unwrap();
        prop_assert!(p.decode_signals(&frame).is_ok());
        match p.decode(&frame) {
            Ok(_) => {}
            Err(DecodeError::Checksum { .. } | DecodeError::UnknownValue { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }

    #[test]
    fn actuator_cmd_round_trips(um in -300_000i64..=300_000, enable in any::<bool>(), reset in any::<bool>(), mode in prop::sample::select(ActuatorMode::NAMES.iter().map(|(m, _)| *m).collect::<Vec<_>>()), alive in 0u8..16) {
        let p = protocol();
        let cmd = ActuatorCmd { position_setpoint_mm: um as f64 * 0.001, enable, fault_reset: reset, mode, alive_counter: alive };
        let frame = cmd.encode(p).unwrap();
        prop_assert_eq!(p.decode(&frame).unwrap(), Decoded::ActuatorCmd(cmd));
    }

    #[test]
    fn actuator_status_round_trips(um in -8_388_608i64..=8_388_607, state in prop::sample::select(ActuatorState::NAMES.iter().map(|(m, _)| *m).collect::<Vec<_>>()), fault in prop::sample::select(FaultCode::NAMES.iter().map(|(m, _)| *m).collect::<Vec<_>>()), alive in 0u8..16) {
        let p = protocol();
        let s = ActuatorStatus { measured_position_mm: um as f64 * 0.001, state, fault, alive_counter: alive };
        let frame = s.encode(p).unwrap();
        prop_assert_eq!(p.decode(&frame).unwrap(), Decoded::ActuatorStatus(s));
    }

    #[test]
    fn daq_samples_round_trip(frame in 0usize..2, counter in 0u32..(1 << 24), raws in prop::collection::vec(prop::option::of(-32768i64..=32767), 2)) {
        let p = protocol();
        let channels = &p.daq_frames()[frame].channels;
        let readings: Vec<Reading> = channels.iter().zip(&raws).map(|(&c, r)| {
            let ch = &p.daq_channels()[c];
            let sig = p.message(&ch.message).unwrap().signal(&ch.signal).unwrap();
            Reading { channel: c, value: r.map(|r| sig.physical(r)) }
        }).collect();
        let sample = DaqSample { frame, sample_counter: counter, readings };
        let encoded = sample.encode(p).unwrap();
        prop_assert_eq!(p.decode(&encoded).unwrap(), Decoded::DaqSample(sample));
    }

    #[test]
    fn heartbeats_estops_and_daq_status_round_trip(node in prop::sample::select(vec![1u8, 2, 3]), state in prop::sample::select(NodeState::NAMES.iter().map(|(m, _)| *m).collect::<Vec<_>>()), reason in prop::sample::select(EStopReason::NAMES.iter().map(|(m, _)| *m).collect::<Vec<_>>()), daq in prop::sample::select(DaqState::NAMES.iter().map(|(m, _)| *m).collect::<Vec<_>>()), dropped in any::<u16>(), source in 1u8..=127) {
        let p = protocol();
        let h = Heartbeat { node, state };
        prop_assert_eq!(p.decode(&h.encode(p).unwrap()).unwrap(), Decoded::Heartbeat(h));
        let e = EStop { reason, source_node: source };
        prop_assert_eq!(p.decode(&e.encode(p).unwrap()).unwrap(), Decoded::EStop(e));
        let s = DaqStatus { state: daq, dropped_samples: dropped };
        prop_assert_eq!(p.decode(&s.encode(p).unwrap()).unwrap(), Decoded::DaqStatus(s));
    }

    #[test]
    fn any_single_bit_flip_of_a_command_is_caught(um in -300_000i64..=300_000, alive in 0u8..16, bit in 0usize..40) {
        let p = protocol();
        let cmd = ActuatorCmd { position_setpoint_mm: um as f64 * 0.001, enable: true, fault_reset: false, mode: ActuatorMode::Position, alive_counter: alive };
        let frame = cmd.encode(p).unwrap();
        let mut data = frame.data().to_vec();
        data[bit / 8] ^= 1 << (bit % 8);
        let flipped = CanFrame::new_standard(frame.id(), &data).unwrap();
        let is_checksum_error = matches!(p.decode(&flipped), Err(DecodeError::Checksum { .. }));
        prop_assert!(is_checksum_error);
    }
}
