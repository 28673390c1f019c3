//! Benchmarks of the emulated bench task: the cost of one simulated second (1000 ticks: receive,
//! actuator loop, model step, four sensors sampled, two DAQ frames, the status frame, heartbeats)
//! on the virtual bus under paused time, with rigd's side reduced to a task that drains the bus
//! (`idle`), and with a controller that also enables the actuator and streams a 1 Hz, 20 mm sine
//! at 1 kHz (`following`), as a run does. The second includes the controller's own cost.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rig_core::can::{VirtualBus, VirtualBusConfig};
use rig_core::config::Rig;
use rig_core::protocol::{ActuatorCmd, ActuatorMode};
use sim_rig::bench::{self, BenchOptions};
use sim_rig::model::SuspensionParams;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One simulated second of the bench in paused time; returns frames rigd received.
async fn one_second(rig: &Rig, params: &SuspensionParams, follow: bool) -> u64 {
    let protocol = Arc::new(rig.protocol.clone());
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let mut rigd = vbus.connect("rigd").unwrap();
    let handle = bench::spawn(
        vbus.connect("bench").unwrap(),
        &rig.config,
        protocol.clone(),
        params.clone(),
        BenchOptions::default(),
    )
    .unwrap();
    let t0 = tokio::time::Instant::now();
    let mut alive = ActuatorCmd::alive_counter(&protocol);
    let mut received = 0u64;
    for k in 0..1000u64 {
        tokio::time::sleep_until(t0 + Duration::from_millis(k)).await;
        while let Ok(Some(_)) = rigd.try_recv() {
            received += 1;
        }
        if follow {
            let t = k as f64 * 1e-3;
            let cmd = ActuatorCmd {
                position_setpoint_mm: if k < 10 {
                    0.0
                } else {
                    20.0 * (2.0 * std::f64::consts::PI * (t - 0.01)).sin()
                },
                enable: true,
                fault_reset: false,
                mode: ActuatorMode::Position,
                alive_counter: alive.next(),
            };
            rigd.send(&cmd.encode(&protocol).unwrap()).await.unwrap();
        }
    }
    let report = handle.shutdown().await;
    assert!(report.faults.is_empty(), "{:?}", report.faults);
    received
}

fn bench_nodes(c: &mut Criterion) {
    let rig = Rig::load(&root().join("rig-configs/3wpg-3000.toml")).unwrap();
    let params =
        SuspensionParams::load(&root().join("rig-configs/suspensions/original.toml")).unwrap();
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_time()
        .start_paused(true)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("bench task, one simulated second");
    for (name, follow) in [("idle", false), ("following", true)] {
        group.bench_function(name, |b| {
            b.iter(|| runtime.block_on(one_second(&rig, &params, follow)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_nodes);
criterion_main!(benches);
