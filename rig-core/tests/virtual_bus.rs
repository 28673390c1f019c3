//! The in-process virtual bus through the public `Bus` interface: one global order, bounded queues,
//! every fault hook, and timestamps in (paused) virtual time.

use std::collections::HashSet;
use std::time::Duration;

use rig_core::can::{
    Bus, BusEvent, CanFrame, ErrorFrame, Faults, IdFilter, NodeOptions, Received, VirtualBus,
    VirtualBusConfig, VirtualBusError,
};
use tokio::time::{Instant, timeout};

fn frame(id: u32, payload: u32) -> CanFrame {
    CanFrame::new_standard(id, &payload.to_le_bytes()).unwrap()
}

fn payload(r: &Received) -> (u32, u32) {
    let f = r.event.frame().expect("a data frame");
    (
        f.id(),
        u32::from_le_bytes(f.data()[..4].try_into().unwrap()),
    )
}

/// Everything queued for `bus` right now.
fn drain(bus: &mut Bus) -> Vec<Received> {
    std::iter::from_fn(|| bus.try_recv().unwrap()).collect()
}

async fn nothing_arrives(bus: &mut Bus) -> bool {
    timeout(Duration::from_millis(50), bus.recv())
        .await
        .is_err()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn all_receivers_see_one_order_and_never_their_own_frames() {
    // Senders on two threads at once; whether they interleave is up to the scheduler.
    three_senders_one_order(false).await;
}

#[tokio::test(flavor = "current_thread")]
async fn all_receivers_see_one_order_when_the_senders_interleave() {
    // One thread: `yield_now` hands over round robin, so the senders interleave for certain.
    three_senders_one_order(true).await;
}

async fn three_senders_one_order(must_interleave: bool) {
    const PER_SENDER: u32 = 2000;
    let vbus = VirtualBus::new(VirtualBusConfig {
        queue_capacity: 10_000,
        ..Default::default()
    });
    let names = ["a", "b", "c"];
    // Every node is on the bus before anyone sends, so all of them can see every frame.
    let mut listener = vbus.connect("listener").unwrap();
    let (txs, receivers): (Vec<_>, Vec<_>) = names
        .iter()
        .map(|name| vbus.connect(name).unwrap().split())
        .unzip();
    let mut senders = Vec::new();
    for (i, tx) in txs.into_iter().enumerate() {
        let id = 0x100 + i as u32;
        senders.push(tokio::spawn(async move {
            for n in 0..PER_SENDER {
                tx.send(&frame(id, n)).await.unwrap();
                if n % 7 == 0 {
                    tokio::task::yield_now().await;
                }
            }
        }));
    }
    for s in senders {
        s.await.unwrap();
    }

    let all: Vec<(u32, u32)> = drain(&mut listener).iter().map(payload).collect();
    assert_eq!(all.len(), 3 * PER_SENDER as usize);
    // Each sender's frames keep their send order.
    for i in 0..3 {
        let mine: Vec<u32> = all
            .iter()
            .filter(|(id, _)| *id == 0x100 + i)
            .map(|(_, n)| *n)
            .collect();
        assert_eq!(mine, (0..PER_SENDER).collect::<Vec<_>>());
    }
    // The senders interleaved (else the order check proves little): certain on one thread.
    let switches = all.windows(2).filter(|w| w[0].0 != w[1].0).count();
    assert!(
        !must_interleave || switches > 10,
        "only {switches} switches between senders"
    );

    for (i, mut rx) in receivers.into_iter().enumerate() {
        let own = 0x100 + i as u32;
        let got: Vec<(u32, u32)> = std::iter::from_fn(|| rx.try_recv().unwrap())
            .map(|r| payload(&r))
            .collect();
        let expected: Vec<(u32, u32)> = all.iter().copied().filter(|(id, _)| *id != own).collect();
        assert_eq!(
            got, expected,
            "node {} sees the listener's order minus its own",
            names[i]
        );
    }
}

#[tokio::test(start_paused = true)]
async fn a_slow_node_loses_frames_counted_and_never_blocks_the_bus() {
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let sender = vbus.connect("daq").unwrap();
    let mut slow = vbus
        .connect_with(
            "slow",
            NodeOptions {
                queue_capacity: Some(8),
                ..Default::default()
            },
        )
        .unwrap();
    let mut fast = vbus.connect("fast").unwrap();

    let t0 = Instant::now();
    for n in 0..100 {
        sender.send(&frame(0x200, n)).await.unwrap();
        if n % 10 == 9 {
            // The fast node keeps up; the slow one never reads.
            assert_eq!(drain(&mut fast).len(), 10);
        }
    }
    assert_eq!(Instant::now(), t0, "sending never waited");

    let stats = slow.stats();
    assert_eq!(stats.drops_rx, 92);
    let kept: Vec<u32> = drain(&mut slow).iter().map(|r| payload(r).1).collect();
    assert_eq!(
        kept,
        (0..8).collect::<Vec<_>>(),
        "the oldest frames are kept"
    );
    assert_eq!(fast.stats().drops_rx, 0);
    assert_eq!(fast.stats().frames_rx, 100);
    assert_eq!(sender.stats().frames_tx, 100);
    assert_eq!(sender.stats().bytes_tx, 400);

    let bus = vbus.stats();
    assert_eq!(bus.frames, 100);
    assert_eq!(bus.drops_rx, 92);
    let slow_row = bus.nodes.iter().find(|n| n.name == "slow").unwrap();
    assert_eq!(slow_row.stats.drops_rx, 92);
    assert_eq!(slow_row.stats.frames_rx, 8);
}

#[tokio::test(start_paused = true)]
async fn timestamps_follow_virtual_time() {
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let a = vbus.connect("a").unwrap();
    let mut b = vbus.connect("b").unwrap();

    let t0 = Instant::now();
    a.send(&frame(0x10, 1)).await.unwrap();
    tokio::time::sleep(Duration::from_secs(60)).await;
    a.send(&frame(0x10, 2)).await.unwrap();

    let r1 = b.recv().await.unwrap();
    let r2 = b.recv().await.unwrap();
    assert_eq!(r1.rx, t0);
    assert_eq!(r2.rx - r1.rx, Duration::from_secs(60));
    assert_eq!(r1.kernel_time, None);

    // A receiver waiting for a frame is woken by a sender in another task.
    let (tx, _rx) = vbus.connect("late").unwrap().split();
    let sender = tokio::spawn(async move {
        tokio::time::sleep(Duration::from_millis(250)).await;
        tx.send(&frame(0x11, 3)).await.unwrap();
    });
    let r3 = b.recv().await.unwrap();
    assert_eq!(payload(&r3), (0x11, 3));
    assert_eq!(r3.rx - r2.rx, Duration::from_millis(250));
    sender.await.unwrap();
}

#[tokio::test(start_paused = true)]
async fn wire_time_is_modelled_at_the_bitrate() {
    let vbus = VirtualBus::new(VirtualBusConfig {
        model_wire_time: true,
        bitrate_bps: 1_000_000,
        ..Default::default()
    });
    let a = vbus.connect("a").unwrap();
    let mut b = vbus.connect("b").unwrap();
    let t0 = Instant::now();
    for n in 0..100 {
        a.send(&frame(0x10, n)).await.unwrap();
    }
    // The sender was held back once 10 worst-case frames (10 x 135 us) were queued for the wire.
    let sent_by = Instant::now() - t0;
    assert!(
        sent_by >= Duration::from_micros(99 * 95 - 1350),
        "{sent_by:?}"
    );
    assert!(sent_by <= Duration::from_micros(99 * 95), "{sent_by:?}");
    // 4-byte standard frames: 34 + 32 = 66 stuffed-region bits, 16 stuff bits, 13 tail = 95 bits,
    // 95 us each at 1 Mbit/s, back to back.
    let mut rx = Vec::new();
    for _ in 0..100 {
        rx.push(b.recv().await.unwrap().rx);
    }
    for (k, t) in rx.iter().enumerate() {
        assert_eq!(
            *t - t0,
            Duration::from_micros(95 * (k as u64 + 1)),
            "frame {k}"
        );
    }
}

#[tokio::test(start_paused = true)]
async fn bus_load_of_1khz_traffic() {
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let a = vbus.connect("a").unwrap();
    let _b = vbus.connect("b").unwrap();
    let t0 = Instant::now();
    let full = CanFrame::new_standard(0x100, &[0; 8]).unwrap();
    for k in 0..2000u32 {
        tokio::time::sleep_until(t0 + Duration::from_millis(u64::from(k))).await;
        a.send(&full).await.unwrap();
    }
    tokio::time::sleep_until(t0 + Duration::from_secs(2)).await;
    // 1000 frames/s x 135 bits (8 bytes, worst-case stuffing) of 1 Mbit/s.
    let load = vbus.stats().load;
    assert!((load - 0.135).abs() < 1e-9, "load {load}");
    assert!((a.stats().load - 0.135).abs() < 1e-9);
}

#[tokio::test(start_paused = true)]
async fn dropped_frames_are_reproducible_with_the_seed() {
    async fn run(seed: u64) -> (Vec<u32>, u64) {
        let vbus = VirtualBus::new(VirtualBusConfig {
            seed,
            queue_capacity: 4096,
            ..Default::default()
        });
        let a = vbus.connect("a").unwrap();
        let mut b = vbus.connect("b").unwrap();
        vbus.set_faults(Faults {
            drop_probability: 0.3,
            ..Faults::NONE
        })
        .unwrap();
        for n in 0..2000 {
            a.send(&frame(0x10, n)).await.unwrap();
        }
        let got = drain(&mut b).iter().map(|r| payload(r).1).collect();
        (got, vbus.stats().dropped_by_fault)
    }
    let (got, dropped) = run(11).await;
    assert_eq!(got.len() as u64 + dropped, 2000);
    // Binomial(2000, 0.3): mean 600, sd 20.5.
    assert!((dropped as i64 - 600).abs() < 82, "dropped {dropped}");
    assert_eq!(
        run(11).await,
        (got.clone(), dropped),
        "same seed, same drops"
    );
    assert_ne!(run(12).await.0, got);
}

#[tokio::test(start_paused = true)]
async fn latency_delays_only_the_faulty_sender() {
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let slow = vbus.connect("slow").unwrap();
    let quick = vbus.connect("quick").unwrap();
    let mut rx = vbus.connect("rx").unwrap();
    vbus.set_node_faults(
        "slow",
        Faults {
            latency: Duration::from_millis(5),
            ..Faults::NONE
        },
    )
    .unwrap();

    let t0 = Instant::now();
    slow.send(&frame(0x1, 1)).await.unwrap();
    quick.send(&frame(0x2, 2)).await.unwrap();
    let first = rx.recv().await.unwrap();
    assert_eq!((payload(&first), first.rx), ((0x2, 2), t0));
    let second = rx.recv().await.unwrap();
    assert_eq!(
        (payload(&second), second.rx),
        ((0x1, 1), t0 + Duration::from_millis(5))
    );
    assert!(Instant::now() >= t0 + Duration::from_millis(5));

    // Lowering the latency while frames are in flight does not reorder the sender's frames.
    slow.send(&frame(0x1, 3)).await.unwrap();
    vbus.clear_faults();
    slow.send(&frame(0x1, 4)).await.unwrap();
    let a = rx.recv().await.unwrap();
    let b = rx.recv().await.unwrap();
    assert_eq!((payload(&a).1, payload(&b).1), (3, 4));
    assert!(b.rx >= a.rx);
}

#[tokio::test(start_paused = true)]
async fn corruption_flips_one_bit_for_every_receiver() {
    let vbus = VirtualBus::new(VirtualBusConfig {
        seed: 3,
        ..Default::default()
    });
    let a = vbus.connect("a").unwrap();
    let mut b = vbus.connect("b").unwrap();
    let mut c = vbus.connect("c").unwrap();
    vbus.set_node_faults(
        "a",
        Faults {
            corrupt_probability: 1.0,
            ..Faults::NONE
        },
    )
    .unwrap();
    let sent = CanFrame::new_standard(0x321, &[0x55; 8]).unwrap();
    for _ in 0..50 {
        a.send(&sent).await.unwrap();
    }
    let at_b = drain(&mut b);
    let at_c = drain(&mut c);
    assert_eq!(at_b.len(), 50);
    assert_eq!(
        at_b, at_c,
        "one bus: every receiver gets the same corrupted frame"
    );
    let mut bits_seen = HashSet::new();
    for r in &at_b {
        let got = r.event.frame().unwrap();
        assert_eq!(got.id(), 0x321);
        let diff: Vec<u8> = got
            .data()
            .iter()
            .zip(sent.data())
            .map(|(x, y)| x ^ y)
            .collect();
        assert_eq!(diff.iter().map(|d| d.count_ones()).sum::<u32>(), 1);
        bits_seen.insert(diff);
    }
    assert!(bits_seen.len() > 20, "the flipped bit varies");
    assert_eq!(vbus.stats().corrupted, 50);

    // Only the faulty node's frames are corrupted.
    c.send(&sent).await.unwrap();
    assert_eq!(b.recv().await.unwrap().event, BusEvent::Frame(sent));
}

#[tokio::test(start_paused = true)]
async fn silence_delivers_nothing_until_cleared() {
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let a = vbus.connect("a").unwrap();
    let mut b = vbus.connect("b").unwrap();
    vbus.set_faults(Faults {
        silent: true,
        ..Faults::NONE
    })
    .unwrap();
    for n in 0..5 {
        a.send(&frame(0x10, n)).await.unwrap();
    }
    assert!(nothing_arrives(&mut b).await);
    assert_eq!(vbus.stats().silenced, 5);
    assert_eq!(vbus.stats().frames, 0);

    vbus.clear_faults();
    a.send(&frame(0x10, 99)).await.unwrap();
    assert_eq!(payload(&b.recv().await.unwrap()), (0x10, 99));

    // A silent node: its frames vanish, the others' do not.
    let c = vbus.connect("c").unwrap();
    vbus.set_node_faults(
        "a",
        Faults {
            silent: true,
            ..Faults::NONE
        },
    )
    .unwrap();
    a.send(&frame(0x10, 100)).await.unwrap();
    c.send(&frame(0x20, 101)).await.unwrap();
    assert_eq!(payload(&b.recv().await.unwrap()), (0x20, 101));
    assert!(nothing_arrives(&mut b).await);
}

#[tokio::test(start_paused = true)]
async fn injected_error_frames_reach_their_targets() {
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let mut a = vbus.connect("a").unwrap();
    let mut b = vbus.connect("b").unwrap();
    let mut deaf = vbus
        .connect_with(
            "deaf",
            NodeOptions {
                ignore_error_frames: true,
                ..Default::default()
            },
        )
        .unwrap();

    vbus.inject_error(Some("b"), ErrorFrame::bus_off()).unwrap();
    let got = b.recv().await.unwrap();
    assert_eq!(got.event, BusEvent::Error(ErrorFrame::bus_off()));
    assert!(got.event.error().unwrap().is_bus_off());
    assert!(a.try_recv().unwrap().is_none());

    vbus.inject_error(None, ErrorFrame::error_passive(128, 0))
        .unwrap();
    for node in [&mut a, &mut b] {
        let e = node.recv().await.unwrap();
        assert!(e.event.error().unwrap().is_error_passive());
    }
    assert!(deaf.try_recv().unwrap().is_none());
    assert_eq!(b.stats().error_frames_rx, 2);
    assert_eq!(vbus.stats().error_frames_injected, 2);

    let err = vbus
        .inject_error(Some("nobody"), ErrorFrame::bus_off())
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "no node named \"nobody\" is connected to this virtual bus (connected: a, b, deaf)"
    );
}

#[tokio::test(start_paused = true)]
async fn filters_and_split_halves() {
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let a = vbus.connect("a").unwrap();
    let b = vbus
        .connect_with(
            "b",
            NodeOptions {
                filters: vec![
                    IdFilter::standard(0x181).unwrap(),
                    IdFilter::masked(0x700, 0x780, false).unwrap(),
                ],
                ..Default::default()
            },
        )
        .unwrap();
    let (b_tx, mut b_rx) = b.split();
    let consumer = tokio::spawn(async move {
        let mut ids = Vec::new();
        for _ in 0..3 {
            ids.push(b_rx.recv().await.unwrap().event.frame().unwrap().id());
        }
        ids
    });
    for id in [0x180, 0x181, 0x701, 0x600, 0x77F] {
        a.send(&frame(id, 0)).await.unwrap();
    }
    assert_eq!(consumer.await.unwrap(), vec![0x181, 0x701, 0x77F]);
    // The sending half still works after the receiver went away with its task.
    b_tx.send(&frame(0x55, 1)).await.unwrap();
}

#[tokio::test(start_paused = true)]
async fn node_names_are_unique_and_nodes_leave_when_dropped() {
    let vbus = VirtualBus::new(VirtualBusConfig::default());
    let a = vbus.connect("rigd").unwrap();
    assert_eq!(
        vbus.connect("rigd").err().unwrap(),
        VirtualBusError::DuplicateNode("rigd".into())
    );
    assert_eq!(vbus.connect("").err().unwrap(), VirtualBusError::EmptyName);
    let sender = a.sender();
    drop(a);
    assert_eq!(vbus.nodes(), vec!["rigd"], "a sender half keeps the node");
    drop(sender);
    assert!(vbus.nodes().is_empty());
    assert!(vbus.connect("rigd").is_ok());

    let bad = Faults {
        drop_probability: -0.1,
        ..Faults::NONE
    };
    let err = vbus.set_faults(bad).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid faults for the whole bus: drop_probability = -0.1 is not a probability: \
         it must be between 0 and 1"
    );
}
