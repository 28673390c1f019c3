//! rigd and cantools agree on the bench DBC, both ways: cantools encodes a set of values and
//! rigd must produce the same bytes; rigd encodes and cantools must decode the same values; both
//! decode arbitrary payloads to the same values; the typed messages' checksums match crccheck's
//! CRC-8 SAE J1850; both read the same cycle times and send types (`GenMsgCycleTime`,
//! `GenMsgSendType`), which are the bench config's rates. Needs `python3` with `cantools` (`pip install cantools`); it fails, not skips,
//! when they are missing, unless `RIGD_SKIP_CANTOOLS=1`.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use rig_core::can::CanFrame;
use rig_core::protocol::*;
use serde_json::{Value, json};

const DBC: &str = "../rig-configs/3wpg-3000.dbc";

fn skip() -> bool {
    std::env::var("RIGD_SKIP_CANTOOLS").is_ok_and(|v| v == "1")
}

fn cantools(request: &Value) -> Value {
    let mut child = Command::new("python3")
        .arg("tests/cantools_agree.py")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python3 is needed for the cantools agreement test (or set RIGD_SKIP_CANTOOLS=1)");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(request.to_string().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "cantools script failed (pip install cantools, or set RIGD_SKIP_CANTOOLS=1):\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn hex(data: &[u8]) -> String {
    data.iter().map(|b| format!("{b:02x}")).collect()
}

/// xorshift64*: a fixed, dependency-free sequence of test values.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn between(&mut self, lo: i64, hi: i64) -> i64 {
        let span = (hi as i128 - lo as i128 + 1) as u128;
        (lo as i128 + (u128::from(self.next()) % span) as i128) as i64
    }
}

fn allowed_raw(s: &SignalDef) -> (i64, i64) {
    let (mut lo, mut hi) = s.raw_range();
    if let (Some(min), Some(max)) = (s.min, s.max) {
        lo = lo.max(((min - s.offset) / s.factor).ceil() as i64);
        hi = hi.min(((max - s.offset) / s.factor).floor() as i64);
    }
    (lo, hi)
}

/// Value sets for every message: each signal at its lowest and highest allowed step, random
/// steps, random off-grid values, and exact half-step ties on integer signals (both sides must
/// round ties to even).
fn value_sets(p: &Protocol) -> Vec<(String, Vec<(String, f64)>)> {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut sets = Vec::new();
    for m in p.messages() {
        for case in 0..12 {
            let values = m
                .signals
                .iter()
                .map(|s| {
                    let (lo, hi) = allowed_raw(s);
                    let v = match case {
                        0 => s.physical(lo),
                        1 => s.physical(hi),
                        2..=6 => s.physical(rng.between(lo, hi)),
                        7..=9 => {
                            let frac = (rng.next() % 1000) as f64 / 1000.0 - 0.5;
                            if hi - lo >= 2 {
                                s.physical(rng.between(lo + 1, hi - 1)) + 0.98 * frac * s.factor
                            } else {
                                s.physical(lo) + 0.98 * frac.abs() * s.factor
                            }
                        }
                        _ if s.factor == 1.0 && hi - lo >= 2 => {
                            rng.between(lo, hi - 1) as f64 + 0.5
                        }
                        _ => s.physical(rng.between(lo, hi)),
                    };
                    (s.name.clone(), v)
                })
                .collect();
            sets.push((m.name.clone(), values));
        }
    }
    sets
}

fn typed_frames(p: &Protocol) -> Vec<CanFrame> {
    let mut frames = Vec::new();
    let mut alive = ActuatorCmd::alive_counter(p);
    for (i, mm) in [-300.0, -123.456, 0.0, 0.001, 299.999, 300.0]
        .into_iter()
        .enumerate()
    {
        let cmd = ActuatorCmd {
            position_setpoint_mm: mm,
            enable: i % 2 == 0,
            fault_reset: i == 3,
            mode: ActuatorMode::NAMES[i % 3].0,
            alive_counter: alive.next(),
        };
        frames.push(cmd.encode(p).unwrap());
        let status = ActuatorStatus {
            measured_position_mm: mm * 1.01,
            state: ActuatorState::NAMES[i % 3].0,
            fault: FaultCode::NAMES[i].0,
            alive_counter: (15 - i) as u8,
        };
        frames.push(status.encode(p).unwrap());
    }
    frames
}

/// The oil temperatures the typed encoder sends (`None`: flagged invalid), with their frames.
fn oil_frames(p: &Protocol) -> Vec<(Option<f64>, CanFrame)> {
    [
        Some(-327.68),
        Some(-40.0),
        Some(20.0),
        Some(20.004),
        Some(20.005),
        Some(61.237),
        Some(327.67),
        None,
    ]
    .into_iter()
    .map(|t| {
        let f = OilTemperature { temperature_c: t }.encode(p).unwrap();
        (t, f)
    })
    .collect()
}

#[test]
fn cantools_and_rigd_agree_both_ways() {
    if skip() {
        eprintln!("RIGD_SKIP_CANTOOLS=1: cantools agreement not checked");
        return;
    }
    let p = Protocol::load(Path::new(DBC)).unwrap();
    let sets = value_sets(&p);

    // Arbitrary payloads of every message, for the decode direction.
    let mut rng = Rng(42);
    let mut random_frames = Vec::new();
    for m in p.messages() {
        for _ in 0..20 {
            let data: Vec<u8> = (0..m.dlc).map(|_| rng.next() as u8).collect();
            random_frames.push(CanFrame::new(m.id, m.extended, &data).unwrap());
        }
    }
    // rigd's encodings of the value sets, for cantools to decode.
    let rigd_frames: Vec<CanFrame> = sets
        .iter()
        .map(|(m, values)| {
            let v: Vec<(&str, f64)> = values.iter().map(|(s, v)| (s.as_str(), *v)).collect();
            p.encode_signals(m, &v).unwrap_or_else(|e| panic!("{e}"))
        })
        .collect();
    let typed = typed_frames(&p);
    let oil = oil_frames(&p);
    let decode_frames: Vec<&CanFrame> = rigd_frames
        .iter()
        .chain(&random_frames)
        .chain(&typed)
        .chain(oil.iter().map(|(_, f)| f))
        .collect();

    let request = json!({
        "dbc": DBC,
        "encode": sets.iter().map(|(m, values)| json!({
            "message": m,
            "values": values.iter().map(|(s, v)| (s.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
        "decode": decode_frames.iter().map(|f| json!({"id": f.id(), "data": hex(f.data())})).collect::<Vec<_>>(),
        "checksums": typed.iter().map(|f| {
            let m = &p.messages()[p.message_index(f.id(), false).unwrap()];
            json!({"id": f.id(), "data": hex(f.data()), "byte": m.signal("Checksum").unwrap().whole_byte_index().unwrap()})
        }).collect::<Vec<_>>(),
    });
    let reply = cantools(&request);

    // 1. cantools' bytes for each value set are rigd's bytes.
    let encoded = reply["encoded"].as_array().unwrap();
    assert_eq!(encoded.len(), sets.len());
    for ((m, values), (theirs, ours)) in sets.iter().zip(encoded.iter().zip(&rigd_frames)) {
        assert_eq!(theirs.as_str().unwrap(), hex(ours.data()), "{m} {values:?}");
    }

    // 2. Every frame decodes to the same values in both.
    let decoded = reply["decoded"].as_array().unwrap();
    assert_eq!(decoded.len(), decode_frames.len());
    for (frame, theirs) in decode_frames.iter().zip(decoded) {
        let ours = p.decode_signals(frame).unwrap();
        for (s, v) in ours.iter() {
            let t = f64::from_bits(theirs[&s.name].as_u64().unwrap());
            assert_eq!(
                t.to_bits(),
                v.to_bits(),
                "{}.{} of {frame}: cantools {t}, rigd {v}",
                ours.message.name,
                s.name
            );
        }
        assert_eq!(theirs.as_object().unwrap().len(), ours.values.len());
    }

    // 2b. The typed oil temperature: cantools reads the value rigd meant (to the signal's 0.01
    //     degC step, ties to even) with the valid bit set, or the valid bit clear; and rigd's
    //     typed decoder reads back what cantools does.
    let oil_decoded = &decoded[decoded.len() - oil.len()..];
    for ((t, frame), theirs) in oil.iter().zip(oil_decoded) {
        let value = f64::from_bits(theirs["OilTemperature"].as_u64().unwrap());
        let valid = f64::from_bits(theirs["OilTemperatureValid"].as_u64().unwrap());
        assert_eq!(valid, if t.is_some() { 1.0 } else { 0.0 }, "{frame}");
        if let Some(t) = t {
            assert!((value - t).abs() <= 0.005 + 1e-9, "{t} -> {value}");
        }
        let Decoded::OilTemperature(ours) = p.decode(frame).unwrap() else {
            panic!("{frame} is not typed as the oil temperature");
        };
        assert_eq!(
            ours.temperature_c.map(f64::to_bits),
            t.map(|_| value.to_bits()),
            "{frame}"
        );
    }

    // 3. The typed messages' checksums are CRC-8 SAE J1850 as crccheck computes it, and rigd's
    //    typed decoder accepts them.
    let checksums = reply["checksums"].as_array().unwrap();
    for (frame, crc) in typed.iter().zip(checksums) {
        let m = &p.messages()[p.message_index(frame.id(), false).unwrap()];
        let byte = m.signal("Checksum").unwrap().whole_byte_index().unwrap();
        assert_eq!(
            u64::from(frame.data()[byte]),
            crc.as_u64().unwrap(),
            "{frame}"
        );
        assert!(p.decode(frame).is_ok(), "{frame}");
    }

    // 4. cantools reads every message's cycle time and send type as rigd does, and they are the
    //    bench config's rates (checked on rigd's side by `cycle_time_mismatches`).
    let cycle_times = reply["cycle_times"].as_object().unwrap();
    assert_eq!(cycle_times.len(), p.messages().len());
    for m in p.messages() {
        let theirs = &cycle_times[&m.name];
        assert_eq!(
            theirs["cycle_time_ms"].as_u64(),
            m.cycle_time_ms.map(u64::from),
            "{}",
            m.name
        );
        assert_eq!(
            theirs["send_type"].as_str(),
            m.send_type.as_deref(),
            "{}",
            m.name
        );
    }
    let rig = rig_core::config::Rig::load(Path::new("../rig-configs/3wpg-3000.toml")).unwrap();
    assert_eq!(rig.dbc_path, Path::new(DBC));
    assert_eq!(
        rig_core::config::cycle_time_mismatches(&rig.config, &rig.protocol),
        Vec::<String>::new()
    );
    let cyclic = p
        .messages()
        .iter()
        .filter(|m| m.send_type.as_deref() == Some("Cyclic"))
        .count();
    assert_eq!(cyclic, p.messages().len() - 1, "all but EStop are cyclic");
}

#[test]
fn cantools_dumps_the_dbc() {
    if skip() {
        return;
    }
    let out = Command::new("python3")
        .args(["-m", "cantools", "dump", DBC])
        .output()
        .expect("python3 is needed (or set RIGD_SKIP_CANTOOLS=1)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    for m in [
        "EStop",
        "ActuatorCmd",
        "ActuatorStatus",
        "DaqSampleA",
        "DaqSampleB",
        "DaqStatus",
        "DaqOilTemperature",
        "DaqHeartbeat",
    ] {
        assert!(
            text.contains(&format!("Name:           {m}")),
            "{m} missing from the dump"
        );
    }
}
