//! The SocketCAN backend against a real kernel: two sockets on a vcan interface, receive
//! timestamps, error frames, filters, drop counting under a flood, and reopening after the
//! interface went down and up.
//!
//! Needs a vcan interface named by `RIGD_VCAN_IFACE` (e.g. `vcan0`) and root for `ip link`; run it
//! in the VM with `tests/vcan/run-in-vm.sh`. Without `RIGD_VCAN_IFACE` every test fails, saying so,
//! unless `RIGD_SKIP_VCAN=1`, which makes them print that they skipped and pass.

use std::io::Write;
use std::process::Command;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, SystemTime};

use rig_core::can::raw::encode_error_frame;
use rig_core::can::{
    Bus, BusError, BusEvent, CanFrame, ErrorFrame, IdFilter, Received, SocketCanOptions,
};
use tokio::time::timeout;

const WAIT: Duration = Duration::from_secs(5);

/// The tests share one interface and one of them takes it down: run them one at a time.
static IFACE_LOCK: Mutex<()> = Mutex::new(());

/// The interface to test on, with the lock that serializes the tests; `None` when skipping.
fn vcan(test: &str) -> Option<(String, MutexGuard<'static, ()>)> {
    match std::env::var("RIGD_VCAN_IFACE") {
        Ok(iface) if !iface.is_empty() => {
            let guard = IFACE_LOCK.lock().unwrap_or_else(|e| e.into_inner());
            Some((iface, guard))
        }
        _ if std::env::var("RIGD_SKIP_VCAN").as_deref() == Ok("1") => {
            // Straight to the process's stderr: the test harness captures only print macros.
            let _ = writeln!(
                std::io::stderr(),
                "socketcan::{test}: skipped (RIGD_SKIP_VCAN=1; it needs a vcan interface, run it \
                 with tests/vcan/run-in-vm.sh)"
            );
            None
        }
        _ => panic!(
            "socketcan::{test} needs a vcan interface: set RIGD_VCAN_IFACE=vcan0 on a kernel with \
             SocketCAN (run it with tests/vcan/run-in-vm.sh, which boots a VM with vcan0), or set \
             RIGD_SKIP_VCAN=1 to skip it"
        ),
    }
}

/// Run `body` on the test interface in a fresh runtime, holding the interface lock (outside the
/// async body, so no lock is held across an await); returns at once when skipping.
fn on_vcan<F, Fut>(test: &str, body: F)
where
    F: FnOnce(String) -> Fut,
    Fut: Future<Output = ()>,
{
    let Some((iface, _lock)) = vcan(test) else {
        return;
    };
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("a tokio runtime")
        .block_on(body(iface));
}

fn open(iface: &str) -> Bus {
    Bus::open(iface, &SocketCanOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn open_with(iface: &str, options: SocketCanOptions) -> Bus {
    Bus::open(iface, &options).unwrap_or_else(|e| panic!("{e}"))
}

async fn recv(bus: &mut Bus) -> Received {
    timeout(WAIT, bus.recv())
        .await
        .expect("a frame within 5 s")
        .unwrap_or_else(|e| panic!("{e}"))
}

async fn quiet(bus: &mut Bus) -> bool {
    timeout(Duration::from_millis(200), bus.recv())
        .await
        .is_err()
}

fn ip_link_set(iface: &str, state: &str) {
    let out = Command::new("ip")
        .args(["link", "set", iface, state])
        .output()
        .unwrap_or_else(|e| panic!("running `ip link set {iface} {state}`: {e}"));
    assert!(
        out.status.success(),
        "`ip link set {iface} {state}` failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn frames_pass_between_two_sockets_with_kernel_timestamps() {
    on_vcan(
        "frames_pass_between_two_sockets_with_kernel_timestamps",
        |iface| async move {
            let mut a = open(&iface);
            let mut b = open(&iface);
            let sent = [
                CanFrame::new_standard(0x123, &[1, 2, 3]).unwrap(),
                CanFrame::new_standard(0x7FF, &[]).unwrap(),
                CanFrame::new_extended(0x1ABC_DEF0, &[0xFF; 8]).unwrap(),
                CanFrame::new_standard(0x000, &[0; 8]).unwrap(),
            ];
            let before = SystemTime::now();
            for f in &sent {
                a.send(f).await.unwrap();
            }
            let mut got = Vec::new();
            for _ in &sent {
                got.push(recv(&mut b).await);
            }
            let after = SystemTime::now();

            let frames: Vec<CanFrame> = got.iter().map(|r| *r.event.frame().unwrap()).collect();
            assert_eq!(frames, sent);
            let mut last_kernel = before - Duration::from_millis(1);
            for (k, r) in got.iter().enumerate() {
                let t = r.kernel_time.expect("SO_TIMESTAMPNS on every frame");
                assert!(
                    t >= last_kernel,
                    "kernel timestamps never go back (frame {k})"
                );
                assert!(
                    t >= before - Duration::from_secs(1) && t <= after + Duration::from_secs(1),
                    "kernel timestamp {t:?} of frame {k} is not near now"
                );
                last_kernel = t;
            }
            assert!(
                got.windows(2).all(|w| w[1].rx >= w[0].rx),
                "rx is monotonic"
            );

            assert!(
                quiet(&mut a).await,
                "a sender does not receive its own frames"
            );
            assert_eq!(a.stats().frames_tx, 4);
            assert_eq!(a.stats().bytes_tx, 19);
            assert_eq!(b.stats().frames_rx, 4);
            assert!(b.stats().load > 0.0);

            // Split halves work from two tasks.
            let (b_tx, mut b_rx) = b.split();
            let reader =
                tokio::spawn(async move { timeout(WAIT, b_rx.recv()).await.unwrap().unwrap() });
            a.send(&CanFrame::new_standard(0x42, &[0x42]).unwrap())
                .await
                .unwrap();
            assert_eq!(reader.await.unwrap().event.frame().unwrap().id(), 0x42);
            b_tx.send(&CanFrame::new_standard(0x43, &[]).unwrap())
                .await
                .unwrap();
            assert_eq!(recv(&mut a).await.event.frame().unwrap().id(), 0x43);
        },
    );
}

#[test]
fn error_frames_are_surfaced_only_when_enabled() {
    on_vcan(
        "error_frames_are_surfaced_only_when_enabled",
        |iface| async move {
            let mut with_errors = open(&iface);
            let mut without = open_with(
                &iface,
                SocketCanOptions {
                    error_frames: false,
                    ..Default::default()
                },
            );
            // A vcan passes an error frame written by a process on to sockets whose error mask matches,
            // which stands in for a controller reporting a bus problem.
            let mut raw = <socketcan::CanSocket as socketcan::Socket>::open(&iface).unwrap();
            let error = ErrorFrame::error_passive(136, 7);
            raw.write_all(&encode_error_frame(&error)).unwrap();
            let marker = CanFrame::new_standard(0x55, &[0x55]).unwrap();
            with_errors.send(&marker).await.unwrap();

            let got = recv(&mut with_errors).await;
            assert_eq!(got.event, BusEvent::Error(error));
            let described = got.event.error().unwrap().to_string();
            assert!(described.contains("error-passive"), "{described}");
            assert_eq!(with_errors.stats().error_frames_rx, 1);

            assert_eq!(recv(&mut without).await.event, BusEvent::Frame(marker));
            assert_eq!(without.stats().error_frames_rx, 0);
        },
    );
}

#[test]
fn kernel_filters_pass_only_the_chosen_ids() {
    on_vcan(
        "kernel_filters_pass_only_the_chosen_ids",
        |iface| async move {
            let tx = open(&iface);
            let mut rx = open_with(
                &iface,
                SocketCanOptions {
                    filters: vec![
                        IdFilter::standard(0x123).unwrap(),
                        IdFilter::extended(0x1ABCDE).unwrap(),
                        IdFilter::masked(0x700, 0x780, false).unwrap(),
                    ],
                    ..Default::default()
                },
            );
            let frames = [
                CanFrame::new_standard(0x122, &[]).unwrap(),
                CanFrame::new_standard(0x123, &[1]).unwrap(),
                CanFrame::new_extended(0x123, &[2]).unwrap(),
                CanFrame::new_extended(0x1ABCDE, &[3]).unwrap(),
                CanFrame::new_standard(0x1DE, &[]).unwrap(),
                CanFrame::new_standard(0x705, &[4]).unwrap(),
                CanFrame::new_standard(0x685, &[]).unwrap(),
            ];
            for f in &frames {
                tx.send(f).await.unwrap();
            }
            let mut got = Vec::new();
            for _ in 0..3 {
                got.push(*recv(&mut rx).await.event.frame().unwrap());
            }
            assert_eq!(got, vec![frames[1], frames[3], frames[5]]);
            assert!(quiet(&mut rx).await, "nothing else passes");
        },
    );
}

#[test]
fn a_flooded_slow_reader_counts_the_kernel_drops() {
    on_vcan(
        "a_flooded_slow_reader_counts_the_kernel_drops",
        |iface| async move {
            const FLOOD: u64 = 500;
            let tx = open(&iface);
            // The smallest receive buffer the kernel allows holds only a few frames.
            let mut slow = open_with(
                &iface,
                SocketCanOptions {
                    receive_buffer_bytes: Some(1),
                    ..Default::default()
                },
            );
            for n in 0..FLOOD {
                let f = CanFrame::new_standard(0x300, &n.to_le_bytes()).unwrap();
                loop {
                    match tx.send(&f).await {
                        Ok(()) => break,
                        Err(BusError::TxQueueFull { .. }) => {
                            tokio::time::sleep(Duration::from_millis(1)).await
                        }
                        Err(e) => panic!("{e}"),
                    }
                }
            }
            let mut kept = 0u64;
            while let Some(r) = slow.try_recv().unwrap() {
                assert_eq!(r.event.frame().unwrap().id(), 0x300);
                kept += 1;
            }
            // The kernel reports its drop counter with the next frame queued after the drops.
            let marker = CanFrame::new_standard(0x301, &[]).unwrap();
            tx.send(&marker).await.unwrap();
            assert_eq!(recv(&mut slow).await.event, BusEvent::Frame(marker));
            let drops = slow.stats().drops_rx;
            assert!(kept > 0 && kept < FLOOD, "kept {kept} of {FLOOD}");
            assert_eq!(kept + drops, FLOOD, "kept {kept}, dropped {drops}");
        },
    );
}

#[test]
fn the_bus_reopens_after_the_interface_goes_down_and_up() {
    on_vcan(
        "the_bus_reopens_after_the_interface_goes_down_and_up",
        |iface| async move {
            let mut rx = open(&iface);
            let tx = open(&iface);
            let frame = CanFrame::new_standard(0x10, &[1]).unwrap();

            ip_link_set(&iface, "down");
            let err = timeout(WAIT, rx.recv())
                .await
                .expect("the receive loop ends when the interface goes down")
                .expect_err("an error, not a frame");
            assert!(err.needs_reopen(), "{err:?}");
            assert!(matches!(err, BusError::InterfaceDown { .. }), "{err:?}");
            assert!(err.to_string().contains("ip link set up"), "{err}");
            let send_err = tx.send(&frame).await.expect_err("no send while down");
            assert!(send_err.needs_reopen(), "{send_err:?}");
            assert_eq!(tx.stats().tx_errors, 1);

            ip_link_set(&iface, "up");
            let mut rx = open(&iface);
            let tx = open(&iface);
            tx.send(&frame).await.unwrap();
            assert_eq!(recv(&mut rx).await.event, BusEvent::Frame(frame));
        },
    );
}

#[test]
fn a_missing_interface_says_how_to_create_one() {
    on_vcan(
        "a_missing_interface_says_how_to_create_one",
        |_iface| async move {
            let err = Bus::open("rigdnosuch0", &SocketCanOptions::default())
                .expect_err("no interface of that name");
            assert!(matches!(err, BusError::InterfaceNotFound { .. }), "{err:?}");
            assert!(err.to_string().contains("type vcan"), "{err}");
        },
    );
}
