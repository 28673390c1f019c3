//! The in-process virtual CAN bus: any number of nodes in one tokio runtime, broadcast like a real
//! bus, with per-node bounded receive queues, optional wire-time modelling and fault injection.
//!
//! - Every frame gets one bus-wide sequence number and one delivery instant when it is sent, under
//!   the bus lock; every other node receives it in (delivery instant, sequence) order, so all nodes
//!   see one order, as arbitration gives on a real bus. A sender never receives its own frames.
//! - A node's queue is bounded: when it is full the newest frame is dropped and counted for that
//!   node; the sender and the other nodes never wait for a slow node.
//! - All times are `tokio::time`, so a whole campaign runs in virtual time under
//!   `tokio::time::pause()`.
//! - With `model_wire_time`, frames occupy the bus for their worst-case length at the bitrate, one
//!   after another in send order (not re-ordered by identifier priority, see [`VirtualBusConfig`]).

mod faults;
mod queue;

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tokio::sync::Notify;
use tokio::time::Instant;

use super::error::BusError;
use super::error_frame::ErrorFrame;
use super::event::{BusEvent, Received};
use super::filter::{IdFilter, passes};
use super::frame::{CanFrame, frame_bits_worst_case};
use super::stats::{BusStats, DEFAULT_BITRATE_BPS, DEFAULT_LOAD_WINDOW, LoadMeter};
use faults::{Fate, decide};
pub use faults::{FaultError, Faults};
use queue::{NodeQueue, Pending};

/// How the virtual bus behaves.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualBusConfig {
    /// For bus load and wire time.
    pub bitrate_bps: u32,
    /// Frames take their worst-case wire time at `bitrate_bps`, one after another, and arrive at
    /// the end of it. Frames go on the wire in send order, not by identifier priority: below
    /// saturation this differs from arbitration only when two frames are pending at once, by one
    /// frame time. Off by default: in real time, tokio's 1 ms timer resolution would add up to a
    /// millisecond to every frame; under `tokio::time::pause()` it is exact.
    pub model_wire_time: bool,
    /// With `model_wire_time`, a send waits once this many frames are queued for the wire ahead
    /// of it (like an interface's `txqueuelen`).
    pub tx_queue_frames: u32,
    /// Default receive-queue length of a node, in frames (delivered and unread).
    pub queue_capacity: usize,
    /// Window of the bus-load figure.
    pub load_window: Duration,
    /// Seed of the fault-injection generator.
    pub seed: u64,
}

impl Default for VirtualBusConfig {
    fn default() -> Self {
        Self {
            bitrate_bps: DEFAULT_BITRATE_BPS,
            model_wire_time: false,
            tx_queue_frames: 10,
            queue_capacity: 1024,
            load_window: DEFAULT_LOAD_WINDOW,
            seed: 0,
        }
    }
}

/// How one node connects.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NodeOptions {
    /// Receive-queue length in frames; `None` takes the bus default.
    pub queue_capacity: Option<usize>,
    /// Receive only data frames passing these filters (empty: all).
    pub filters: Vec<IdFilter>,
    /// Do not receive error frames.
    pub ignore_error_frames: bool,
}

/// Why a virtual-bus operation was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VirtualBusError {
    /// A node of this name is already connected; names are unique on a bus.
    #[error("a node named {0:?} is already connected to this virtual bus")]
    DuplicateNode(String),
    /// No node of that name is connected.
    #[error("no node named {name:?} is connected to this virtual bus (connected: {connected})")]
    UnknownNode {
        /// The name asked for.
        name: String,
        /// The connected nodes' names, comma-separated, to show in the message.
        connected: String,
    },
    /// A node was connected with an empty name.
    #[error("a virtual bus node needs a non-empty name")]
    EmptyName,
    /// A fault setting was refused.
    #[error("invalid faults for {target}: {source}")]
    BadFaults {
        /// What it was for: `the whole bus` or `node "name"`.
        target: String,
        /// Why.
        source: FaultError,
    },
}

/// Bus-wide counters and every connected node's own figures.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct VirtualBusStats {
    /// Data frames that went on the bus (after drop and silence faults), and their data bytes.
    pub frames: u64,
    /// Data bytes in those frames.
    pub bytes: u64,
    /// Error frames delivered by [`VirtualBus::inject_error`] (one per call, whatever the number of
    /// receivers).
    pub error_frames_injected: u64,
    /// Frames sent that a drop fault kept off the bus.
    pub dropped_by_fault: u64,
    /// Frames sent while a silence fault was set, delivered to no one.
    pub silenced: u64,
    /// Frames delivered with a bit flipped by a corruption fault.
    pub corrupted: u64,
    /// Sum of the nodes' receive-queue drops.
    pub drops_rx: u64,
    /// Fraction of the bitrate used over the last `load_window_s` (see [`BusStats::load`]).
    pub load: f64,
    /// Length of the bus-load window in s.
    pub load_window_s: f64,
    /// The bus's bitrate in bit/s ([`VirtualBusConfig::bitrate_bps`]).
    pub bitrate_bps: u32,
    /// In connection order.
    pub nodes: Vec<NodeStats>,
}

/// One connected node's figures.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct NodeStats {
    /// The name the node connected with.
    pub name: String,
    /// Its own counters, as its [`Bus`](crate::can::Bus) would report them.
    pub stats: BusStats,
}

/// The in-process bus. Cheap to clone; every clone is the same bus.
#[derive(Clone)]
pub struct VirtualBus {
    shared: Arc<Shared>,
}

impl std::fmt::Debug for VirtualBus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VirtualBus")
            .field("nodes", &self.nodes())
            .finish()
    }
}

struct Shared {
    config: VirtualBusConfig,
    state: Mutex<BusState>,
}

struct BusState {
    /// Connected nodes, in connection order (a handful: a linear scan beats hashing).
    nodes: Vec<NodeEntry>,
    next_node_id: u64,
    seq: u64,
    rng: ChaCha8Rng,
    faults: Faults,
    bus_free_at: Instant,
    load: LoadMeter,
    totals: Totals,
}

#[derive(Default)]
struct Totals {
    frames: u64,
    bytes: u64,
    error_frames_injected: u64,
    dropped_by_fault: u64,
    silenced: u64,
    corrupted: u64,
}

struct NodeEntry {
    node: Arc<Node>,
    tx: SenderState,
}

#[derive(Default)]
struct SenderState {
    faults: Faults,
    /// Keeps a sender's frames in order when its latency changes.
    last_deliver_at: Option<Instant>,
    frames_tx: u64,
    bytes_tx: u64,
}

struct Node {
    id: u64,
    name: String,
    filters: Vec<IdFilter>,
    ignore_error_frames: bool,
    queue: Mutex<NodeQueue>,
    notify: Notify,
}

impl Node {
    fn queue(&self) -> MutexGuard<'_, NodeQueue> {
        lock(&self.queue)
    }

    fn wants(&self, event: &BusEvent) -> bool {
        match event {
            BusEvent::Frame(f) => passes(&self.filters, f),
            BusEvent::Error(_) => !self.ignore_error_frames,
        }
    }

    fn deliver(&self, now: Instant, p: Pending) {
        if self.wants(&p.event) {
            self.queue().push(now, p);
            self.notify.notify_one();
        }
    }
}

/// A poisoned lock here only means another task panicked mid-update of plain counters and queues,
/// which stay structurally valid: carry on rather than spread the panic to every node.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn wire_time(bits: u32, bitrate_bps: u32) -> Duration {
    Duration::from_nanos(u64::from(bits) * 1_000_000_000 / u64::from(bitrate_bps.max(1)))
}

impl VirtualBus {
    /// A new, empty bus. Call inside a tokio runtime when using paused time, so its clock is the
    /// runtime's.
    pub fn new(config: VirtualBusConfig) -> Self {
        let now = Instant::now();
        let state = BusState {
            nodes: Vec::new(),
            next_node_id: 0,
            seq: 0,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            faults: Faults::NONE,
            bus_free_at: now,
            load: LoadMeter::new(now, config.load_window, config.bitrate_bps),
            totals: Totals::default(),
        };
        Self {
            shared: Arc::new(Shared {
                config,
                state: Mutex::new(state),
            }),
        }
    }

    fn state(&self) -> MutexGuard<'_, BusState> {
        lock(&self.shared.state)
    }

    /// Connect a node with the bus defaults. The node leaves the bus when its [`super::Bus`] and
    /// every half split from it are dropped.
    pub fn connect(&self, name: &str) -> Result<super::Bus, VirtualBusError> {
        self.connect_with(name, NodeOptions::default())
    }

    /// Connect a node with its own queue length and filters.
    pub fn connect_with(
        &self,
        name: &str,
        options: NodeOptions,
    ) -> Result<super::Bus, VirtualBusError> {
        if name.is_empty() {
            return Err(VirtualBusError::EmptyName);
        }
        let mut state = self.state();
        if state.nodes.iter().any(|e| e.node.name == name) {
            return Err(VirtualBusError::DuplicateNode(name.to_string()));
        }
        let id = state.next_node_id;
        state.next_node_id += 1;
        let capacity = options
            .queue_capacity
            .unwrap_or(self.shared.config.queue_capacity);
        let node = Arc::new(Node {
            id,
            name: name.to_string(),
            filters: options.filters,
            ignore_error_frames: options.ignore_error_frames,
            queue: Mutex::new(NodeQueue::new(capacity)),
            notify: Notify::new(),
        });
        state.nodes.push(NodeEntry {
            node: Arc::clone(&node),
            tx: SenderState::default(),
        });
        drop(state);

        let handle = Arc::new(NodeHandle {
            shared: Arc::clone(&self.shared),
            node,
        });
        Ok(super::Bus::from_virtual(
            VirtualSender {
                handle: Arc::clone(&handle),
            },
            VirtualReceiver { handle },
        ))
    }

    /// Names of the connected nodes, in connection order.
    pub fn nodes(&self) -> Vec<String> {
        self.state()
            .nodes
            .iter()
            .map(|e| e.node.name.clone())
            .collect()
    }

    /// Faults on every frame sent on the bus (on top of each node's own).
    pub fn set_faults(&self, faults: Faults) -> Result<(), VirtualBusError> {
        faults
            .validate()
            .map_err(|source| VirtualBusError::BadFaults {
                target: "the whole bus".into(),
                source,
            })?;
        self.state().faults = faults;
        Ok(())
    }

    /// Faults on the frames node `name` sends.
    pub fn set_node_faults(&self, name: &str, faults: Faults) -> Result<(), VirtualBusError> {
        faults
            .validate()
            .map_err(|source| VirtualBusError::BadFaults {
                target: format!("node {name:?}"),
                source,
            })?;
        let mut state = self.state();
        let i = find_node(&state, name)?;
        state.nodes[i].tx.faults = faults;
        Ok(())
    }

    /// Remove every fault, bus-wide and per node.
    pub fn clear_faults(&self) {
        let mut state = self.state();
        state.faults = Faults::NONE;
        for e in &mut state.nodes {
            e.tx.faults = Faults::NONE;
        }
    }

    /// Deliver an error frame now, to node `to` or (with `None`) to every node, as a controller
    /// reports a bus problem to its host.
    pub fn inject_error(&self, to: Option<&str>, error: ErrorFrame) -> Result<(), VirtualBusError> {
        let mut state = self.state();
        let targets: Vec<Arc<Node>> = match to {
            Some(name) => vec![Arc::clone(&state.nodes[find_node(&state, name)?].node)],
            None => state.nodes.iter().map(|e| Arc::clone(&e.node)).collect(),
        };
        let now = Instant::now();
        state.seq += 1;
        let p = Pending {
            deliver_at: now,
            seq: state.seq,
            event: BusEvent::Error(error),
        };
        state.totals.error_frames_injected += 1;
        for node in targets {
            node.deliver(now, p);
        }
        Ok(())
    }

    /// Bus-wide counters and each node's figures.
    pub fn stats(&self) -> VirtualBusStats {
        let state = self.state();
        let now = Instant::now();
        let load = state.load.load(now);
        let nodes: Vec<NodeStats> = state
            .nodes
            .iter()
            .map(|e| NodeStats {
                name: e.node.name.clone(),
                stats: node_stats(&self.shared.config, &state, e, load),
            })
            .collect();
        let t = &state.totals;
        VirtualBusStats {
            frames: t.frames,
            bytes: t.bytes,
            error_frames_injected: t.error_frames_injected,
            dropped_by_fault: t.dropped_by_fault,
            silenced: t.silenced,
            corrupted: t.corrupted,
            drops_rx: nodes.iter().map(|n| n.stats.drops_rx).sum(),
            load,
            load_window_s: state.load.window().as_secs_f64(),
            bitrate_bps: self.shared.config.bitrate_bps,
            nodes,
        }
    }
}

/// The index of node `name` in `state.nodes`.
fn find_node(state: &BusState, name: &str) -> Result<usize, VirtualBusError> {
    state
        .nodes
        .iter()
        .position(|e| e.node.name == name)
        .ok_or_else(|| VirtualBusError::UnknownNode {
            name: name.to_string(),
            connected: state
                .nodes
                .iter()
                .map(|e| e.node.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

fn node_stats(
    config: &VirtualBusConfig,
    state: &BusState,
    entry: &NodeEntry,
    load: f64,
) -> BusStats {
    let rx = entry.node.queue().counters();
    BusStats {
        frames_tx: entry.tx.frames_tx,
        bytes_tx: entry.tx.bytes_tx,
        tx_errors: 0,
        frames_rx: rx.frames,
        bytes_rx: rx.bytes,
        error_frames_rx: rx.error_frames,
        drops_rx: rx.drops,
        unsupported_rx: 0,
        load,
        load_window_s: state.load.window().as_secs_f64(),
        bitrate_bps: config.bitrate_bps,
    }
}

/// Held by both halves of a node's connection; the node leaves the bus when the last one drops.
struct NodeHandle {
    shared: Arc<Shared>,
    node: Arc<Node>,
}

impl Drop for NodeHandle {
    fn drop(&mut self) {
        let mut state = lock(&self.shared.state);
        state.nodes.retain(|e| e.node.id != self.node.id);
    }
}

impl NodeHandle {
    fn stats(&self) -> BusStats {
        let state = lock(&self.shared.state);
        let load = state.load.load(Instant::now());
        let entry = state
            .nodes
            .iter()
            .find(|e| e.node.id == self.node.id)
            .expect("a node stays on the bus while a handle on it exists");
        node_stats(&self.shared.config, &state, entry, load)
    }
}

/// The sending half of a virtual-bus node.
#[derive(Clone)]
pub(crate) struct VirtualSender {
    handle: Arc<NodeHandle>,
}

impl VirtualSender {
    pub(crate) fn name(&self) -> &str {
        &self.handle.node.name
    }

    pub(crate) fn stats(&self) -> BusStats {
        self.handle.stats()
    }

    /// Put `frame` on the bus. Returns at once unless wire time is modelled and the bus is backed
    /// up by more than `tx_queue_frames`; faults never show to the sender, as on a real bus.
    pub(crate) async fn send(&self, frame: &CanFrame) -> Result<(), BusError> {
        let config = &self.handle.shared.config;
        let wait_until = {
            let mut state = lock(&self.handle.shared.state);
            // Read under the lock, so bus time never goes back as the sequence number goes up.
            let now = Instant::now();
            let state = &mut *state;
            let me = self.handle.node.id;
            let my_index = state
                .nodes
                .iter()
                .position(|e| e.node.id == me)
                .expect("a node stays on the bus while a handle on it exists");
            let sender = &mut state.nodes[my_index].tx;
            sender.frames_tx += 1;
            sender.bytes_tx += frame.len() as u64;
            let faults = state.faults.combine(&sender.faults);
            let (frame, corrupted) = match decide(&faults, *frame, &mut state.rng) {
                Fate::Silenced => {
                    state.totals.silenced += 1;
                    return Ok(());
                }
                Fate::Dropped => {
                    state.totals.dropped_by_fault += 1;
                    return Ok(());
                }
                Fate::Delivered { frame, corrupted } => (frame, corrupted),
            };

            let bits = frame.wire_bits();
            let (start, end) = if config.model_wire_time {
                let start = now.max(state.bus_free_at);
                let end = start + wire_time(bits, config.bitrate_bps);
                state.bus_free_at = end;
                (start, end)
            } else {
                (now, now)
            };
            let sender = &mut state.nodes[my_index].tx;
            let mut deliver_at = end + faults.latency;
            if let Some(last) = sender.last_deliver_at {
                deliver_at = deliver_at.max(last);
            }
            sender.last_deliver_at = Some(deliver_at);

            state.load.record(start, bits);
            state.totals.frames += 1;
            state.totals.bytes += frame.len() as u64;
            state.totals.corrupted += u64::from(corrupted);
            state.seq += 1;
            let p = Pending {
                deliver_at,
                seq: state.seq,
                event: BusEvent::Frame(frame),
            };
            for e in state.nodes.iter().filter(|e| e.node.id != me) {
                e.node.deliver(now, p);
            }
            // Queue depth counted in worst-case 8-byte frames, the rig's usual frame.
            let backlog = wire_time(
                frame_bits_worst_case(8, false) * config.tx_queue_frames,
                config.bitrate_bps,
            );
            start.checked_sub(backlog).filter(|t| *t > now)
        };
        if let Some(t) = wait_until {
            tokio::time::sleep_until(t).await;
        }
        Ok(())
    }
}

/// The receiving half of a virtual-bus node.
pub(crate) struct VirtualReceiver {
    handle: Arc<NodeHandle>,
}

impl VirtualReceiver {
    pub(crate) fn name(&self) -> &str {
        &self.handle.node.name
    }

    pub(crate) fn stats(&self) -> BusStats {
        self.handle.stats()
    }

    /// The next frame or error frame for this node, waiting for it. Cancel-safe.
    pub(crate) async fn recv(&mut self) -> Result<Received, BusError> {
        let node = &self.handle.node;
        loop {
            let next_due = {
                let mut queue = node.queue();
                if let Some(r) = queue.pop(Instant::now) {
                    return Ok(r);
                }
                queue.next_due()
            };
            // A push after the check above leaves a permit in `notify`, so no wake-up is lost.
            match next_due {
                Some(t) => {
                    tokio::select! {
                        _ = tokio::time::sleep_until(t) => {}
                        _ = node.notify.notified() => {}
                    }
                }
                None => node.notify.notified().await,
            }
        }
    }

    /// The next frame if one has arrived, without waiting.
    pub(crate) fn try_recv(&mut self) -> Result<Option<Received>, BusError> {
        Ok(self.handle.node.queue().pop(Instant::now))
    }
}
