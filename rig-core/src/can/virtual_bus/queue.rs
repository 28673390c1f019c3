//! One virtual-bus node's receive queue: frames still in flight (due at a later instant) and frames
//! delivered but not yet read, bounded like a socket's receive buffer, with drops counted.
//!
//! Plain data with the time passed in. Every frame carries its delivery instant and the bus-wide
//! sequence number, and leaves in (delivery instant, sequence) order: since every node gets the
//! same pair for the same frame, all nodes see one order.

use std::cmp::{Ordering, Reverse};
use std::collections::{BinaryHeap, VecDeque};

use tokio::time::Instant;

use crate::can::event::{BusEvent, Received};

/// A frame on its way to a node.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pending {
    pub deliver_at: Instant,
    pub seq: u64,
    pub event: BusEvent,
}

impl PartialEq for Pending {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Pending {}
impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Pending {
    fn cmp(&self, other: &Self) -> Ordering {
        (self.deliver_at, self.seq).cmp(&(other.deliver_at, other.seq))
    }
}

/// Counters of what reached this node.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct RxCounters {
    pub frames: u64,
    pub bytes: u64,
    pub error_frames: u64,
    pub drops: u64,
}

#[derive(Debug)]
pub(crate) struct NodeQueue {
    capacity: usize,
    /// Delivered, waiting to be read, in delivery order.
    ready: VecDeque<(Instant, BusEvent)>,
    /// Not yet due (latency or wire time), earliest first.
    in_flight: BinaryHeap<Reverse<Pending>>,
    counters: RxCounters,
}

impl NodeQueue {
    /// A queue holding at most `capacity` delivered frames (and as many in flight); at least 1.
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            capacity,
            ready: VecDeque::with_capacity(capacity.min(4096)),
            in_flight: BinaryHeap::new(),
            counters: RxCounters::default(),
        }
    }

    /// Move every in-flight frame due by `now` into the ready queue. Doing this lazily (on each push
    /// and pop) gives the same drops as doing it at each delivery instant, since nothing was read in
    /// between.
    fn settle(&mut self, now: Instant) {
        while let Some(Reverse(top)) = self.in_flight.peek() {
            if top.deliver_at > now {
                break;
            }
            let Reverse(p) = self.in_flight.pop().expect("peeked");
            self.admit(p);
        }
    }

    fn admit(&mut self, p: Pending) {
        if self.ready.len() >= self.capacity {
            // A full receive buffer loses the newest frame, as a socket does; the bus never waits.
            self.counters.drops += 1;
        } else {
            self.ready.push_back((p.deliver_at, p.event));
        }
    }

    /// Hand a frame to this node at bus time `now`.
    pub fn push(&mut self, now: Instant, p: Pending) {
        self.settle(now);
        if p.deliver_at <= now {
            // Everything still in flight is due after `now`, so this one goes first.
            self.admit(p);
        } else if self.in_flight.len() >= self.capacity {
            self.counters.drops += 1;
        } else {
            self.in_flight.push(Reverse(p));
        }
    }

    /// The next delivered frame, if any is due by `now()`. The clock is read only when frames are
    /// in flight: reading it costs more than the rest of a pop.
    pub fn pop(&mut self, now: impl FnOnce() -> Instant) -> Option<Received> {
        if !self.in_flight.is_empty() {
            self.settle(now());
        }
        let (rx, event) = self.ready.pop_front()?;
        match &event {
            BusEvent::Frame(f) => {
                self.counters.frames += 1;
                self.counters.bytes += f.len() as u64;
            }
            BusEvent::Error(_) => self.counters.error_frames += 1,
        }
        Some(Received {
            event,
            rx,
            kernel_time: None,
        })
    }

    /// When the earliest in-flight frame is due.
    pub fn next_due(&self) -> Option<Instant> {
        self.in_flight.peek().map(|Reverse(p)| p.deliver_at)
    }

    pub fn counters(&self) -> RxCounters {
        self.counters
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;
    use crate::can::frame::CanFrame;

    fn pending(t: Instant, seq: u64) -> Pending {
        Pending {
            deliver_at: t,
            seq,
            event: BusEvent::Frame(CanFrame::new_standard(seq as u32 & 0x7FF, &[1]).unwrap()),
        }
    }

    fn seq_of(r: &Received) -> u32 {
        r.event.frame().unwrap().id()
    }

    #[test]
    fn full_queue_drops_the_newest_and_counts() {
        let t = Instant::now();
        let mut q = NodeQueue::new(3);
        for s in 0..5 {
            q.push(t, pending(t, s));
        }
        assert_eq!(q.counters().drops, 2);
        let got: Vec<u32> = std::iter::from_fn(|| q.pop(|| t))
            .map(|r| seq_of(&r))
            .collect();
        assert_eq!(got, vec![0, 1, 2]);
        assert_eq!(q.counters().frames, 3);
    }

    #[test]
    fn frames_leave_in_delivery_then_sequence_order() {
        let t = Instant::now();
        let ms = Duration::from_millis;
        let mut q = NodeQueue::new(10);
        q.push(t, pending(t + ms(5), 1));
        q.push(t, pending(t + ms(1), 2));
        q.push(t, pending(t + ms(5), 3));
        assert!(q.pop(|| t).is_none(), "nothing due yet");
        assert_eq!(q.next_due(), Some(t + ms(1)));
        let got: Vec<u32> = std::iter::from_fn(|| q.pop(|| t + ms(5)))
            .map(|r| seq_of(&r))
            .collect();
        assert_eq!(got, vec![2, 1, 3]);
    }

    #[test]
    fn a_frame_due_now_waits_behind_earlier_due_frames() {
        let t = Instant::now();
        let ms = Duration::from_millis;
        let mut q = NodeQueue::new(10);
        q.push(t, pending(t + ms(2), 1));
        // At t + 3 ms the first is due; a new frame due now must come after it.
        q.push(t + ms(3), pending(t + ms(3), 2));
        let got: Vec<u32> = std::iter::from_fn(|| q.pop(|| t + ms(3)))
            .map(|r| seq_of(&r))
            .collect();
        assert_eq!(got, vec![1, 2]);
    }

    #[test]
    fn receive_time_is_the_delivery_instant() {
        let t = Instant::now();
        let mut q = NodeQueue::new(4);
        q.push(t, pending(t + Duration::from_millis(7), 0));
        let r = q.pop(|| t + Duration::from_secs(1)).unwrap();
        assert_eq!(r.rx, t + Duration::from_millis(7));
        assert_eq!(r.kernel_time, None);
    }
}
