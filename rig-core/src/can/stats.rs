//! Bus statistics: frame, byte, error-frame and drop counters, and the bus load over a sliding
//! window computed from each frame's worst-case wire length at the bitrate.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use tokio::time::Instant;

use super::frame::{CanFrame, frame_bits_worst_case};

/// Default bitrate of the rig's bus (design: classic CAN at 1 Mbit/s).
pub const DEFAULT_BITRATE_BPS: u32 = 1_000_000;
/// Default window of the bus-load figure.
pub const DEFAULT_LOAD_WINDOW: Duration = Duration::from_secs(1);

/// A snapshot of one connection's counters (a SocketCAN socket or one virtual-bus node).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct BusStats {
    /// Data frames this connection sent.
    pub frames_tx: u64,
    /// Data bytes in them.
    pub bytes_tx: u64,
    /// Sends that failed (SocketCAN: interface down, transmit queue full...).
    pub tx_errors: u64,
    /// Data frames this connection received.
    pub frames_rx: u64,
    /// Data bytes in them.
    pub bytes_rx: u64,
    /// Error frames this connection received.
    pub error_frames_rx: u64,
    /// Frames lost before this connection read them: a full receive queue on the virtual bus, the
    /// kernel's `SO_RXQ_OVFL` counter on SocketCAN (the kernel reports it with the next frame that
    /// arrives after the drops).
    pub drops_rx: u64,
    /// Frames received that this bus does not hand on (SocketCAN remote frames), counted, not hidden.
    pub unsupported_rx: u64,
    /// Fraction of the bus's capacity used over the last `load_window_s` (0 to 1; above 1 only if
    /// frames were counted faster than the wire could carry them).
    pub load: f64,
    /// Length of the window `load` is taken over, in s.
    pub load_window_s: f64,
    /// The bitrate `load` is a fraction of, in bit/s.
    pub bitrate_bps: u32,
}

/// Bus load over a sliding window, from frame bit lengths.
///
/// The window is split into `SLOTS` buckets; the load is the bits in the buckets that overlap the
/// window, divided by the time those buckets span up to `now` (between (SLOTS-1)/SLOTS of the window
/// and the whole window), times the bitrate. Before a full window has passed it is taken over the
/// time since the meter started. Plain data: the caller passes the time.
#[derive(Debug, Clone)]
pub struct LoadMeter {
    origin: Instant,
    slot_width: Duration,
    bitrate_bps: u32,
    /// (absolute slot index, bits) per ring position.
    slots: [(u64, u64); Self::SLOTS],
}

impl LoadMeter {
    const SLOTS: usize = 20;

    /// A meter that starts at `origin`. A zero window or bitrate is raised to the smallest valid one.
    pub fn new(origin: Instant, window: Duration, bitrate_bps: u32) -> Self {
        let window = window.max(Duration::from_micros(Self::SLOTS as u64));
        Self {
            origin,
            slot_width: window / Self::SLOTS as u32,
            bitrate_bps: bitrate_bps.max(1),
            slots: [(u64::MAX, 0); Self::SLOTS],
        }
    }

    /// The window the load is taken over: `SLOTS` slots of equal width.
    pub fn window(&self) -> Duration {
        self.slot_width * Self::SLOTS as u32
    }

    /// The bitrate the load is a fraction of, in bit/s (at least 1).
    pub fn bitrate_bps(&self) -> u32 {
        self.bitrate_bps
    }

    fn slot_index(&self, t: Instant) -> u64 {
        // u64 nanoseconds last 584 years; u128 division would cost more than the rest of a send.
        let since_ns = t.saturating_duration_since(self.origin).as_nanos() as u64;
        since_ns / self.slot_width.as_nanos() as u64
    }

    /// Count `bits` on the wire at time `t`.
    pub fn record(&mut self, t: Instant, bits: u32) {
        let k = self.slot_index(t);
        let slot = &mut self.slots[(k % Self::SLOTS as u64) as usize];
        if slot.0 != k {
            *slot = (k, 0);
        }
        slot.1 += u64::from(bits);
    }

    /// Count one data frame, at its worst-case stuffed length.
    pub fn record_frame(&mut self, t: Instant, frame: &CanFrame) {
        self.record(t, frame.wire_bits());
    }

    /// The load at `now`, as a fraction of the bitrate.
    pub fn load(&self, now: Instant) -> f64 {
        let k_now = self.slot_index(now);
        let oldest = k_now.saturating_sub(Self::SLOTS as u64 - 1);
        let bits: u64 = self
            .slots
            .iter()
            .filter(|(k, _)| *k != u64::MAX && *k >= oldest && *k <= k_now)
            .map(|(_, b)| b)
            .sum();
        let slot_ns = self.slot_width.as_nanos() as u64;
        let span_start = self.origin + Duration::from_nanos(slot_ns.saturating_mul(oldest));
        let span = now.saturating_duration_since(span_start).as_secs_f64();
        if span <= 0.0 {
            return 0.0;
        }
        bits as f64 / (span * f64::from(self.bitrate_bps))
    }
}

/// A periodic message, for the load a configuration implies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicFrame {
    /// Data bytes per frame, 0 to 8.
    pub data_len: usize,
    /// True for a 29-bit identifier.
    pub extended: bool,
    /// Frames per second.
    pub rate_hz: f64,
}

/// Bus load (fraction of the bitrate) that periodic messages take at worst-case stuffing:
/// sum of bits x rate over the bitrate. `rigd check` refuses a configuration above 0.7.
pub fn offered_load(messages: &[PeriodicFrame], bitrate_bps: u32) -> f64 {
    let bits_per_s: f64 = messages
        .iter()
        .map(|m| f64::from(frame_bits_worst_case(m.data_len, m.extended)) * m.rate_hz)
        .sum();
    bits_per_s / f64::from(bitrate_bps.max(1))
}

/// The live counters behind [`BusStats`], shared by a connection's sending and receiving halves.
#[derive(Debug)]
pub(crate) struct StatsCell {
    frames_tx: AtomicU64,
    bytes_tx: AtomicU64,
    tx_errors: AtomicU64,
    frames_rx: AtomicU64,
    bytes_rx: AtomicU64,
    error_frames_rx: AtomicU64,
    drops_rx: AtomicU64,
    unsupported_rx: AtomicU64,
    load: Mutex<LoadMeter>,
}

impl StatsCell {
    pub(crate) fn new(now: Instant, window: Duration, bitrate_bps: u32) -> Self {
        Self {
            frames_tx: AtomicU64::new(0),
            bytes_tx: AtomicU64::new(0),
            tx_errors: AtomicU64::new(0),
            frames_rx: AtomicU64::new(0),
            bytes_rx: AtomicU64::new(0),
            error_frames_rx: AtomicU64::new(0),
            drops_rx: AtomicU64::new(0),
            unsupported_rx: AtomicU64::new(0),
            load: Mutex::new(LoadMeter::new(now, window, bitrate_bps)),
        }
    }

    fn meter(&self) -> std::sync::MutexGuard<'_, LoadMeter> {
        // A panic while holding this lock cannot leave the meter inconsistent: recover it.
        self.load.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A frame on the wire in either direction: counted with its bytes, and in the bus load.
    fn count_frame(&self, frames: &AtomicU64, bytes: &AtomicU64, now: Instant, frame: &CanFrame) {
        frames.fetch_add(1, Ordering::Relaxed);
        bytes.fetch_add(frame.len() as u64, Ordering::Relaxed);
        self.meter().record_frame(now, frame);
    }

    pub(crate) fn sent(&self, now: Instant, frame: &CanFrame) {
        self.count_frame(&self.frames_tx, &self.bytes_tx, now, frame);
    }

    pub(crate) fn send_failed(&self) {
        self.tx_errors.fetch_add(1, Ordering::Relaxed);
    }

    pub(crate) fn received(&self, now: Instant, frame: &CanFrame) {
        self.count_frame(&self.frames_rx, &self.bytes_rx, now, frame);
    }

    pub(crate) fn error_received(&self) {
        self.error_frames_rx.fetch_add(1, Ordering::Relaxed);
    }

    pub(crate) fn unsupported_received(&self) {
        self.unsupported_rx.fetch_add(1, Ordering::Relaxed);
    }

    /// The kernel's cumulative drop counter: keep the largest value seen.
    pub(crate) fn kernel_drops(&self, total: u64) {
        self.drops_rx.fetch_max(total, Ordering::Relaxed);
    }

    pub(crate) fn snapshot(&self, now: Instant) -> BusStats {
        let meter = self.meter();
        BusStats {
            frames_tx: self.frames_tx.load(Ordering::Relaxed),
            bytes_tx: self.bytes_tx.load(Ordering::Relaxed),
            tx_errors: self.tx_errors.load(Ordering::Relaxed),
            frames_rx: self.frames_rx.load(Ordering::Relaxed),
            bytes_rx: self.bytes_rx.load(Ordering::Relaxed),
            error_frames_rx: self.error_frames_rx.load(Ordering::Relaxed),
            drops_rx: self.drops_rx.load(Ordering::Relaxed),
            unsupported_rx: self.unsupported_rx.load(Ordering::Relaxed),
            load: meter.load(now),
            load_window_s: meter.window().as_secs_f64(),
            bitrate_bps: meter.bitrate_bps(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn steady_1khz_8_byte_frames_load_13_5_percent() {
        // 1000 frames/s x 135 bits = 135 kbit/s of a 1 Mbit/s bus.
        let t0 = Instant::now();
        let mut m = LoadMeter::new(t0, Duration::from_secs(1), 1_000_000);
        let frame = CanFrame::new_standard(0x100, &[0; 8]).unwrap();
        for i in 0..5000u64 {
            m.record_frame(t0 + Duration::from_micros(i * 1000), &frame);
        }
        let now = t0 + Duration::from_millis(5000);
        let load = m.load(now);
        assert!(close(load, 0.135, 1e-9), "load {load}");
    }

    #[test]
    fn load_before_a_full_window_uses_the_elapsed_time() {
        let t0 = Instant::now();
        let mut m = LoadMeter::new(t0, Duration::from_secs(1), 500_000);
        // 100 frames of 55 bits in the first 100 ms: 5500 bits / 0.1 s / 500 kbit/s = 0.11.
        let frame = CanFrame::new_standard(0x1, &[]).unwrap();
        for i in 0..100u64 {
            m.record_frame(t0 + Duration::from_millis(i), &frame);
        }
        let load = m.load(t0 + Duration::from_millis(100));
        assert!(close(load, 0.11, 1e-9), "load {load}");
    }

    #[test]
    fn old_traffic_leaves_the_window() {
        let t0 = Instant::now();
        let mut m = LoadMeter::new(t0, Duration::from_secs(1), 1_000_000);
        m.record(t0, 1_000_000);
        assert!(m.load(t0 + Duration::from_millis(500)) > 1.0);
        assert_eq!(m.load(t0 + Duration::from_secs(3)), 0.0);
        // A slot reused after wrapping does not keep its old bits.
        m.record(t0 + Duration::from_secs(3), 1000);
        let load = m.load(t0 + Duration::from_millis(3950));
        assert!(close(load, 1000.0 / 0.95e6, 1e-9), "load {load}");
    }

    #[test]
    fn offered_load_of_the_rig_message_set() {
        // ActuatorCmd + ActuatorStatus + DaqSample (8 bytes each) at 1 kHz, two 10 Hz heartbeats.
        let msgs = [
            PeriodicFrame {
                data_len: 8,
                extended: false,
                rate_hz: 1000.0,
            },
            PeriodicFrame {
                data_len: 8,
                extended: false,
                rate_hz: 1000.0,
            },
            PeriodicFrame {
                data_len: 8,
                extended: false,
                rate_hz: 1000.0,
            },
            PeriodicFrame {
                data_len: 1,
                extended: false,
                rate_hz: 20.0,
            },
        ];
        // 3 x 135 x 1000 + 20 x (34 + 8 + 10 + 13 = 65) = 406300 bit/s.
        let load = offered_load(&msgs, 1_000_000);
        assert!(close(load, 0.4063, 1e-12), "load {load}");
    }
}
