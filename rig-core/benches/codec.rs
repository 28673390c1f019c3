//! Encode + decode throughput of the typed messages of the bench DBC, in frames per second
//! (criterion's "elements/s"): one element is one frame encoded and decoded back.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rig_core::protocol::*;

fn codec(c: &mut Criterion) {
    let p = Protocol::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../rig-configs/3wpg-3000.dbc"
    )))
    .unwrap();
    let mut group = c.benchmark_group("encode+decode");
    group.throughput(Throughput::Elements(1));

    let cmd = ActuatorCmd {
        position_setpoint_mm: -123.456,
        enable: true,
        fault_reset: false,
        mode: ActuatorMode::Position,
        alive_counter: 5,
    };
    group.bench_function("ActuatorCmd", |b| {
        b.iter(|| p.decode(&black_box(&cmd).encode(&p).unwrap()).unwrap())
    });

    let status = ActuatorStatus {
        measured_position_mm: 42.0,
        state: ActuatorState::Enabled,
        fault: FaultCode::None,
        alive_counter: 9,
    };
    group.bench_function("ActuatorStatus", |b| {
        b.iter(|| p.decode(&black_box(&status).encode(&p).unwrap()).unwrap())
    });

    let channels = &p.daq_frames()[0].channels;
    let sample = DaqSample {
        frame: 0,
        sample_counter: 123_456,
        readings: vec![
            Reading {
                channel: channels[0],
                value: Some(12.34),
            },
            Reading {
                channel: channels[1],
                value: Some(-0.981),
            },
        ],
    };
    group.bench_function("DaqSample", |b| {
        b.iter(|| p.decode(&black_box(&sample).encode(&p).unwrap()).unwrap())
    });

    let hb = Heartbeat {
        node: 2,
        state: NodeState::Operational,
    };
    group.bench_function("Heartbeat", |b| {
        b.iter(|| p.decode(&black_box(&hb).encode(&p).unwrap()).unwrap())
    });

    // One control tick's traffic at the design rates: command, status and both DAQ frames.
    let sample_b = DaqSample {
        frame: 1,
        sample_counter: 123_456,
        readings: p.daq_frames()[1]
            .channels
            .iter()
            .map(|&c| Reading {
                channel: c,
                value: Some(1.5),
            })
            .collect(),
    };
    group.throughput(Throughput::Elements(4));
    group.bench_function("control tick (4 frames)", |b| {
        b.iter(|| {
            black_box(p.decode(&cmd.encode(&p).unwrap()).unwrap());
            black_box(p.decode(&status.encode(&p).unwrap()).unwrap());
            black_box(p.decode(&sample.encode(&p).unwrap()).unwrap());
            black_box(p.decode(&sample_b.encode(&p).unwrap()).unwrap());
        })
    });
    group.finish();

    let mut generic = c.benchmark_group("generic by name");
    generic.throughput(Throughput::Elements(1));
    let values = [
        ("PositionSetpoint", -123.456),
        ("Enable", 1.0),
        ("FaultReset", 0.0),
        ("Mode", 0.0),
        ("AliveCounter", 5.0),
        ("Checksum", 0.0),
    ];
    generic.bench_function("ActuatorCmd encode_signals+decode_signals", |b| {
        b.iter(|| {
            p.decode_signals(&p.encode_signals("ActuatorCmd", black_box(&values)).unwrap())
                .unwrap()
                .values
                .len()
        })
    });
    generic.finish();
}

criterion_group!(benches, codec);
criterion_main!(benches);
