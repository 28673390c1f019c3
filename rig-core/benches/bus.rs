//! Virtual-bus frame throughput, one sender and three receivers: frames per second through the
//! whole `Bus` interface (send, fan-out to every node's queue, receive).
//!
//! - `tasks_multi_thread`: sender and receivers as tasks on a 2-worker runtime, receivers woken
//!   as frames arrive (the daemon's `--sim` shape).
//! - `send_then_drain`: one thread sends a batch, then each receiver drains it with `try_recv`: the
//!   data path without wake-ups.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rig_core::can::{Bus, CanFrame, VirtualBus, VirtualBusConfig};

const FRAMES: u32 = 10_000;
const RECEIVERS: usize = 3;

fn bus_with_nodes() -> (VirtualBus, Bus, Vec<Bus>) {
    // Queues hold a whole batch, so nothing is dropped and every frame is counted at all three.
    let vbus = VirtualBus::new(VirtualBusConfig {
        queue_capacity: FRAMES as usize,
        ..Default::default()
    });
    let sender = vbus.connect("sender").unwrap();
    let receivers = (0..RECEIVERS)
        .map(|i| vbus.connect(&format!("rx{i}")).unwrap())
        .collect();
    (vbus, sender, receivers)
}

fn frame(n: u32) -> CanFrame {
    let mut data = [0u8; 8];
    data[..4].copy_from_slice(&n.to_le_bytes());
    CanFrame::new_standard(0x181, &data).unwrap()
}

fn throughput(c: &mut Criterion) {
    let mut group = c.benchmark_group("virtual_bus_1_sender_3_receivers");
    group.throughput(Throughput::Elements(u64::from(FRAMES)));
    group.sample_size(20);

    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    group.bench_function("tasks_multi_thread", |b| {
        b.iter(|| {
            rt.block_on(async {
                let (vbus, sender, receivers) = bus_with_nodes();
                let readers: Vec<_> = receivers
                    .into_iter()
                    .map(|mut rx| {
                        tokio::spawn(async move {
                            for _ in 0..FRAMES {
                                rx.recv().await.unwrap();
                            }
                        })
                    })
                    .collect();
                for n in 0..FRAMES {
                    sender.send(&frame(n)).await.unwrap();
                }
                for r in readers {
                    r.await.unwrap();
                }
                assert_eq!(vbus.stats().drops_rx, 0);
            })
        })
    });

    let rt1 = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    group.bench_function("send_then_drain", |b| {
        b.iter(|| {
            rt1.block_on(async {
                let (vbus, sender, mut receivers) = bus_with_nodes();
                for n in 0..FRAMES {
                    sender.send(&frame(n)).await.unwrap();
                }
                for rx in &mut receivers {
                    let mut got = 0;
                    while rx.try_recv().unwrap().is_some() {
                        got += 1;
                    }
                    assert_eq!(got, FRAMES);
                }
                assert_eq!(vbus.stats().drops_rx, 0);
            })
        })
    });
    group.finish();
}

criterion_group!(benches, throughput);
criterion_main!(benches);
